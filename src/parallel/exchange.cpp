// MPI_Alltoall of counts then MPI_Alltoallv of the records.
#include <gfdmix/parallel/exchange.hpp>

namespace gfdmix {

PetscErrorCode ExchangeRecords(MPI_Comm comm, const std::vector<std::vector<double>> &send, std::vector<double> &recv, std::vector<int> &recvCount)
{
  PetscMPIInt size;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_size(comm, &size));
  std::vector<int> sendCount(size), sdispl(size + 1, 0), rdispl(size + 1, 0);
  std::vector<double> sbuf;
  for (int r = 0; r < size; ++r) {
    sendCount[r]  = static_cast<int>(send[r].size());
    sdispl[r + 1] = sdispl[r] + sendCount[r];
    sbuf.insert(sbuf.end(), send[r].begin(), send[r].end());
  }
  recvCount.assign(size, 0);
  PetscCallMPI(MPI_Alltoall(sendCount.data(), 1, MPI_INT, recvCount.data(), 1, MPI_INT, comm));
  for (int r = 0; r < size; ++r) rdispl[r + 1] = rdispl[r] + recvCount[r];
  recv.resize(rdispl[size]);
  PetscCallMPI(MPI_Alltoallv(sbuf.data(), sendCount.data(), sdispl.data(), MPI_DOUBLE, recv.data(), recvCount.data(), rdispl.data(), MPI_DOUBLE, comm));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace gfdmix
