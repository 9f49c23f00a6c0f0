// Cell-list neighbour search (counting sort into cells of width >= radius).
#include <gfdmix/core/log_events.hpp>
#include <gfdmix/neighbors/neighbor_list.hpp>
#include <algorithm>
#include <array>
#include <cmath>

namespace gfdmix {

void NeighborList::countOwnedGhost(PetscInt nOwned, std::vector<PetscInt> &nDiag, std::vector<PetscInt> &nOff) const
{
  nDiag.assign(nOwned, 0);
  nOff.assign(nOwned, 0);
  for (PetscInt i = 0; i < nOwned; ++i)
    for (PetscInt k = offset[i]; k < offset[i + 1]; ++k) (index[k] < nOwned ? nDiag[i] : nOff[i])++;
}

template <int Dim>
PetscErrorCode BuildNeighborList(const ParticleSet<Dim> &ps, PetscReal radius, NeighborList *nl)
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  PetscCheck(radius > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Neighbour radius %g must be positive", (double)radius);
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->neighbors, 0, 0, 0, 0));
  const PetscInt n = ps.numTotal(), nOwned = ps.numOwned();
  nl->radius       = radius;
  nl->offset.assign(nOwned + 1, 0);
  nl->index.clear();
  if (n == 0) {
    PetscCall(PetscLogEventEnd(ev->neighbors, 0, 0, 0, 0));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  Point<Dim> lo = ps.x[0], hi = ps.x[0];
  for (const auto &p : ps.x) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  std::array<long, Dim> nc;
  long                  ncell = 1;
  for (int d = 0; d < Dim; ++d) {
    nc[d] = std::max(1L, static_cast<long>(std::floor((hi[d] - lo[d]) / radius)) + 1);
    ncell *= nc[d];
  }
  auto coord = [&](const Point<Dim> &p, int d) { return std::min(nc[d] - 1, static_cast<long>((p[d] - lo[d]) / radius)); };
  auto cellOf = [&](const Point<Dim> &p) {
    long c = 0;
    for (int d = Dim - 1; d >= 0; --d) c = c * nc[d] + coord(p, d);
    return c;
  };
  // Counting sort of all particles into cells.
  std::vector<PetscInt> start(ncell + 1, 0), members(n);
  std::vector<long>     cellOfParticle(n);
  for (PetscInt j = 0; j < n; ++j) start[(cellOfParticle[j] = cellOf(ps.x[j])) + 1]++;
  for (long c = 0; c < ncell; ++c) start[c + 1] += start[c];
  std::vector<PetscInt> fill(start.begin(), start.end() - 1);
  for (PetscInt j = 0; j < n; ++j) members[fill[cellOfParticle[j]]++] = j;

  const double r2     = radius * radius;
  const int    nblock = static_cast<int>(std::pow(3, Dim));
  for (PetscInt i = 0; i < nOwned; ++i) {
    const size_t rowStart = nl->index.size();
    for (int b = 0; b < nblock; ++b) {
      long c = 0;
      bool valid = true;
      int  bb    = b;
      std::array<long, Dim> ic;
      for (int d = 0; d < Dim; ++d, bb /= 3) {
        ic[d] = coord(ps.x[i], d) + bb % 3 - 1;
        valid = valid && ic[d] >= 0 && ic[d] < nc[d];
      }
      if (!valid) continue;
      for (int d = Dim - 1; d >= 0; --d) c = c * nc[d] + ic[d];
      for (PetscInt k = start[c]; k < start[c + 1]; ++k) {
        const PetscInt j = members[k];
        if (j != i && (ps.x[i] - ps.x[j]).squaredNorm() < r2) nl->index.push_back(j);
      }
    }
    std::sort(nl->index.begin() + rowStart, nl->index.end(), [&](PetscInt a, PetscInt b) { return ps.gid[a] < ps.gid[b]; });
    nl->offset[i + 1] = static_cast<PetscInt>(nl->index.size());
  }
  PetscCall(PetscLogEventEnd(ev->neighbors, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
void PruneNeighborList(const ParticleSet<Dim> &ps, const double *hField, PetscReal hMax, NeighborList *nl)
{
  size_t         out = 0;
  PetscInt       begin = 0;
  const PetscInt n     = static_cast<PetscInt>(nl->offset.size()) - 1;
  for (PetscInt i = 0; i < n; ++i) {
    const double r = nl->radius * hField[i] / hMax;
    for (PetscInt k = begin; k < nl->offset[i + 1]; ++k)
      if ((ps.x[i] - ps.x[nl->index[k]]).squaredNorm() < r * r) nl->index[out++] = nl->index[k];
    begin             = nl->offset[i + 1];
    nl->offset[i + 1] = static_cast<PetscInt>(out);
  }
  nl->index.resize(out);
}

template void PruneNeighborList<2>(const ParticleSet<2> &, const double *, PetscReal, NeighborList *);
template void PruneNeighborList<3>(const ParticleSet<3> &, const double *, PetscReal, NeighborList *);
template PetscErrorCode BuildNeighborList<2>(const ParticleSet<2> &, PetscReal, NeighborList *);
template PetscErrorCode BuildNeighborList<3>(const ParticleSet<3> &, PetscReal, NeighborList *);

} // namespace gfdmix
