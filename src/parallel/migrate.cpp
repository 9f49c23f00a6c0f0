// Migration of owned particles to the owners of their cells.
#include <gfdmix/core/log_events.hpp>
#include <gfdmix/parallel/exchange.hpp>
#include <gfdmix/parallel/migrate.hpp>
#include <algorithm>
#include <numeric>

namespace gfdmix {

template <int Dim>
static void SortOwnedByGid(ParticleSet<Dim> &ps)
{
  const PetscInt        n = ps.numOwned();
  std::vector<PetscInt> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](PetscInt a, PetscInt b) { return ps.gid[a] < ps.gid[b]; });
  const int           rec = ps.packedSize();
  std::vector<double> buf(static_cast<size_t>(n) * rec);
  for (PetscInt k = 0; k < n; ++k) ps.pack(order[k], &buf[k * rec]);
  for (PetscInt k = 0; k < n; ++k) ps.unpack(k, &buf[k * rec]);
}

template <int Dim>
PetscErrorCode Migrate(const Decomposition<Dim> &decomp, ParticleSet<Dim> &ps)
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->migrate, 0, 0, 0, 0));
  ps.clearGhosts();
  const int                        rec = ps.packedSize(), me = decomp.rank();
  std::vector<std::vector<double>> send(decomp.size());
  PetscInt                         keep = 0;
  std::vector<double>              tmp(rec);
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    const int dest = decomp.rankOf(ps.x[i]);
    ps.pack(i, tmp.data());
    if (dest == me) ps.unpack(keep++, tmp.data());
    else send[dest].insert(send[dest].end(), tmp.begin(), tmp.end());
  }
  std::vector<double> recv;
  std::vector<int>    recvCount;
  PetscCall(ExchangeRecords(decomp.comm(), send, recv, recvCount));
  const PetscInt arrivals = static_cast<PetscInt>(recv.size() / rec);
  ps.resize(keep + arrivals, 0);
  for (PetscInt k = 0; k < arrivals; ++k) ps.unpack(keep + k, &recv[k * rec]);
  SortOwnedByGid(ps);
  PetscCall(PetscLogEventEnd(ev->migrate, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template PetscErrorCode Migrate<2>(const Decomposition<2> &, ParticleSet<2> &);
template PetscErrorCode Migrate<3>(const Decomposition<3> &, ParticleSet<3> &);

} // namespace gfdmix
