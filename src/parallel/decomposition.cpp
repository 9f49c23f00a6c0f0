// Background cell grid and its METIS partition across ranks.
#include <gfdmix/parallel/decomposition.hpp>
#include <metis.h>
#include <algorithm>
#include <cmath>

namespace gfdmix {

template <int Dim>
PetscErrorCode Decomposition<Dim>::setUp(MPI_Comm comm, const Box<Dim> &box, PetscReal support)
{
  PetscFunctionBeginUser;
  PetscCheck(support > 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "Kernel support radius %g must be positive", (double)support);
  comm_ = comm;
  box_  = box;
  PetscCallMPI(MPI_Comm_rank(comm, &rank_));
  PetscCallMPI(MPI_Comm_size(comm, &size_));
  ncellTotal_ = 1;
  for (int d = 0; d < Dim; ++d) {
    const double len = box.hi[d] - box.lo[d];
    PetscCheck(len > 0, comm, PETSC_ERR_ARG_WRONG, "Domain box has non-positive extent %g in direction %d", len, d);
    ncell_[d] = std::max(1, static_cast<int>(std::floor(len / support)));
    width_[d] = len / ncell_[d];
    ncellTotal_ *= ncell_[d];
  }
  cellRank_.assign(ncellTotal_, 0);
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
std::array<int, Dim> Decomposition<Dim>::cellCoord(int c) const
{
  std::array<int, Dim> ic;
  for (int d = 0; d < Dim; ++d) {
    ic[d] = c % ncell_[d];
    c /= ncell_[d];
  }
  return ic;
}

template <int Dim>
int Decomposition<Dim>::cellIndex(const std::array<int, Dim> &ic) const
{
  int c = 0;
  for (int d = Dim - 1; d >= 0; --d) c = c * ncell_[d] + ic[d];
  return c;
}

template <int Dim>
int Decomposition<Dim>::cellOf(const Point<Dim> &x) const
{
  std::array<int, Dim> ic;
  for (int d = 0; d < Dim; ++d) {
    const int i = static_cast<int>(std::floor((x[d] - box_.lo[d]) / width_[d]));
    ic[d]       = std::clamp(i, 0, ncell_[d] - 1);
  }
  return cellIndex(ic);
}

template <int Dim>
void Decomposition<Dim>::ranksNear(const Point<Dim> &x, PetscReal radius, std::vector<int> &ranks) const
{
  ranks.clear();
  const auto center = cellCoord(cellOf(x));
  const int  nblock = static_cast<int>(std::pow(3, Dim));
  for (int b = 0; b < nblock; ++b) {
    std::array<int, Dim> ic;
    bool                 valid = true;
    int                  bb    = b;
    for (int d = 0; d < Dim; ++d, bb /= 3) {
      ic[d] = center[d] + bb % 3 - 1;
      valid = valid && ic[d] >= 0 && ic[d] < ncell_[d];
    }
    if (!valid) continue;
    const int r = cellRank_[cellIndex(ic)];
    if (r == rank_ || std::find(ranks.begin(), ranks.end(), r) != ranks.end()) continue;
    // Distance from x to the cell's box decides whether any point of that cell can be a neighbour.
    double dist2 = 0;
    for (int d = 0; d < Dim; ++d) {
      const double lo = box_.lo[d] + ic[d] * width_[d], hi = lo + width_[d];
      const double e  = x[d] < lo ? lo - x[d] : (x[d] > hi ? x[d] - hi : 0.0);
      dist2 += e * e;
    }
    if (dist2 <= radius * radius) ranks.push_back(r);
  }
}

template <int Dim>
PetscErrorCode Decomposition<Dim>::balance(const ParticleSet<Dim> &ps)
{
  PetscFunctionBeginUser;
  std::vector<int> local(ncellTotal_, 0), counts(ncellTotal_, 0);
  for (PetscInt i = 0; i < ps.numOwned(); ++i) local[cellOf(ps.x[i])]++;
  PetscCallMPI(MPI_Allreduce(local.data(), counts.data(), ncellTotal_, MPI_INT, MPI_SUM, comm_));
  PetscCall(partition(counts));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Rank 0 partitions the cell graph and broadcasts, so every rank holds the same map.
template <int Dim>
PetscErrorCode Decomposition<Dim>::partition(const std::vector<int> &counts)
{
  PetscFunctionBeginUser;
  if (size_ == 1) {
    std::fill(cellRank_.begin(), cellRank_.end(), 0);
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  if (rank_ == 0) {
    std::vector<idx_t> xadj(1, 0), adjncy, vwgt(ncellTotal_);
    const int          nblock = static_cast<int>(std::pow(3, Dim));
    for (int c = 0; c < ncellTotal_; ++c) {
      const auto center = cellCoord(c);
      for (int b = 0; b < nblock; ++b) {
        std::array<int, Dim> ic;
        bool                 valid = true, self = true;
        int                  bb    = b;
        for (int d = 0; d < Dim; ++d, bb /= 3) {
          ic[d] = center[d] + bb % 3 - 1;
          valid = valid && ic[d] >= 0 && ic[d] < ncell_[d];
          self  = self && ic[d] == center[d];
        }
        if (valid && !self) adjncy.push_back(cellIndex(ic));
      }
      xadj.push_back(static_cast<idx_t>(adjncy.size()));
      vwgt[c] = counts[c];
    }
    idx_t              nv = ncellTotal_, ncon = 1, nparts = size_, objval = 0;
    std::vector<idx_t> part(ncellTotal_, 0);
    idx_t              opts[METIS_NOPTIONS];
    METIS_SetDefaultOptions(opts);
    opts[METIS_OPTION_SEED]    = 7;
    opts[METIS_OPTION_UFACTOR] = 20;
    int status = METIS_ERROR;
    if (nv >= nparts) status = METIS_PartGraphKway(&nv, &ncon, xadj.data(), adjncy.data(), vwgt.data(), nullptr, nullptr, &nparts, nullptr, nullptr, opts, &objval, part.data());
    if (status != METIS_OK) // too few cells for the ranks, or METIS failed: fall back to slabs of cells
      for (int c = 0; c < ncellTotal_; ++c) part[c] = static_cast<idx_t>((static_cast<long>(c) * size_) / ncellTotal_);
    for (int c = 0; c < ncellTotal_; ++c) cellRank_[c] = static_cast<int>(part[c]);
  }
  PetscCallMPI(MPI_Bcast(cellRank_.data(), ncellTotal_, MPI_INT, 0, comm_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode ParticleImbalance(MPI_Comm comm, const ParticleSet<Dim> &ps, PetscReal *imbalance)
{
  PetscFunctionBeginUser;
  PetscInt    n = ps.numOwned(), nmax = 0, nsum = 0;
  PetscMPIInt size;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  PetscCallMPI(MPI_Allreduce(&n, &nmax, 1, MPIU_INT, MPI_MAX, comm));
  PetscCallMPI(MPI_Allreduce(&n, &nsum, 1, MPIU_INT, MPI_SUM, comm));
  *imbalance = nsum > 0 ? static_cast<PetscReal>(nmax) * size / nsum - 1.0 : 0.0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

template class Decomposition<2>;
template class Decomposition<3>;
template PetscErrorCode ParticleImbalance<2>(MPI_Comm, const ParticleSet<2> &, PetscReal *);
template PetscErrorCode ParticleImbalance<3>(MPI_Comm, const ParticleSet<3> &, PetscReal *);

} // namespace gfdmix
