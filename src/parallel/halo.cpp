// Halo construction by an all-to-all of packed particles; refreshes through PetscSF broadcasts.
#include <gfdmix/core/log_events.hpp>
#include <gfdmix/parallel/exchange.hpp>
#include <gfdmix/parallel/halo.hpp>

namespace gfdmix {

template <int Dim>
PetscErrorCode Halo<Dim>::build(const Decomposition<Dim> &decomp, ParticleSet<Dim> &ps, PetscReal radius)
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->halo, 0, 0, 0, 0));
  PetscCall(PetscSFDestroy(&sf_));
  ps.clearGhosts();
  const int                        rec = ps.packedSize();
  std::vector<std::vector<double>> send(decomp.size());
  std::vector<double>              tmp(rec);
  std::vector<int>                 ranks;
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    decomp.ranksNear(ps.x[i], radius, ranks);
    if (ranks.empty()) continue;
    ps.pack(i, tmp.data());
    for (int r : ranks) {
      send[r].insert(send[r].end(), tmp.begin(), tmp.end());
      send[r].push_back(static_cast<double>(i)); // owner's local index, for the SF
    }
  }
  std::vector<double> recv;
  std::vector<int>    recvCount;
  PetscCall(ExchangeRecords(decomp.comm(), send, recv, recvCount));
  nOwned_ = ps.numOwned();
  nGhost_ = static_cast<PetscInt>(recv.size() / (rec + 1));
  ps.resize(nOwned_, nGhost_);
  std::vector<PetscSFNode> owner(nGhost_); // (rank, local index) of each ghost's owner
  PetscInt g = 0;
  for (int r = 0; r < decomp.size(); ++r)
    for (int k = 0; k < recvCount[r] / (rec + 1); ++k, ++g) {
      const double *p = &recv[static_cast<size_t>(g) * (rec + 1)];
      ps.unpack(nOwned_ + g, p);
      owner[g].rank  = r;
      owner[g].index = static_cast<PetscInt>(p[rec]);
    }
  PetscCall(PetscSFCreate(decomp.comm(), &sf_));
  PetscCall(PetscSFSetGraph(sf_, nOwned_, nGhost_, nullptr, PETSC_COPY_VALUES, owner.data(), PETSC_COPY_VALUES));
  PetscCall(PetscSFSetUp(sf_));
  PetscCall(PetscLogEventEnd(ev->halo, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Halo<Dim>::unitType(int ncomp, MPI_Datatype *type)
{
  PetscFunctionBeginUser;
  if (ncomp == 1) {
    *type = MPI_DOUBLE;
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  auto it = types_.find(ncomp);
  if (it == types_.end()) {
    MPI_Datatype t;
    PetscCallMPI(MPI_Type_contiguous(ncomp, MPI_DOUBLE, &t));
    PetscCallMPI(MPI_Type_commit(&t));
    it = types_.emplace(ncomp, t).first;
  }
  *type = it->second;
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Halo<Dim>::refreshReals(double *data, int ncomp)
{
  const LogEvents *ev;
  MPI_Datatype     unit;
  PetscFunctionBeginUser;
  PetscCheck(sf_, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Halo::build() must precede a refresh");
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->halo, 0, 0, 0, 0));
  PetscCall(unitType(ncomp, &unit));
  double *leaves = data + static_cast<size_t>(nOwned_) * ncomp;
  PetscCall(PetscSFBcastBegin(sf_, unit, data, leaves, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(sf_, unit, data, leaves, MPI_REPLACE));
  PetscCall(PetscLogEventEnd(ev->halo, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Halo<Dim>::refreshInts(PetscInt *data)
{
  PetscFunctionBeginUser;
  PetscCheck(sf_, PETSC_COMM_SELF, PETSC_ERR_ORDER, "Halo::build() must precede a refresh");
  PetscCall(PetscSFBcastBegin(sf_, MPIU_INT, data, data + nOwned_, MPI_REPLACE));
  PetscCall(PetscSFBcastEnd(sf_, MPIU_INT, data, data + nOwned_, MPI_REPLACE));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Halo<Dim>::refresh(ParticleSet<Dim> &ps, const std::vector<int> &fields)
{
  PetscFunctionBeginUser;
  for (int f : fields) PetscCall(refreshReals(ps.data(f), ps.field(f).ncomp));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Halo<Dim>::refreshPositions(ParticleSet<Dim> &ps)
{
  PetscFunctionBeginUser;
  static_assert(sizeof(Point<Dim>) == Dim * sizeof(double), "positions must be densely packed");
  PetscCall(refreshReals(ps.x.empty() ? nullptr : ps.x[0].data(), Dim));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Halo<Dim>::globalIndices(MPI_Comm comm, std::vector<PetscInt> *index)
{
  PetscMPIInt rank;
  PetscInt    start = 0;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCallMPI(MPI_Exscan(&nOwned_, &start, 1, MPIU_INT, MPI_SUM, comm));
  if (rank == 0) start = 0; // MPI_Exscan leaves rank 0's result undefined
  index->resize(nOwned_ + nGhost_);
  for (PetscInt i = 0; i < nOwned_; ++i) (*index)[i] = start + i;
  PetscCall(refreshInts(index->data()));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Halo<Dim>::destroy()
{
  PetscFunctionBeginUser;
  PetscCall(PetscSFDestroy(&sf_));
  for (auto &kv : types_) PetscCallMPI(MPI_Type_free(&kv.second));
  types_.clear();
  PetscFunctionReturn(PETSC_SUCCESS);
}

template class Halo<2>;
template class Halo<3>;

} // namespace gfdmix
