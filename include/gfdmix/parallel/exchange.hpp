// Variable-size all-to-all of packed particle records, used by migration and halo building.
#pragma once
#include <gfdmix/core/petsc_compat.hpp>
#include <vector>

namespace gfdmix {

// send[r] holds the doubles for rank r. On return recv holds all received doubles ordered by
// source rank, and recvCount[r] the number received from rank r. Collective.
PetscErrorCode ExchangeRecords(MPI_Comm comm, const std::vector<std::vector<double>> &send, std::vector<double> &recv, std::vector<int> &recvCount);

} // namespace gfdmix
