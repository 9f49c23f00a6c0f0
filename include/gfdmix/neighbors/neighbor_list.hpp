// Neighbour lists: a cell-list search over owned + ghost particles into compressed rows (CSR),
// one row per owned particle, sorted by global id so sums do not depend on the decomposition.
#pragma once
#include <gfdmix/particles/particle_set.hpp>

namespace gfdmix {

struct NeighborList {
  std::vector<PetscInt> offset; // numOwned + 1 row starts
  std::vector<PetscInt> index;  // local indices (owned < numOwned <= ghost)
  PetscReal             radius = 0;
  PetscInt rowSize(PetscInt i) const { return offset[i + 1] - offset[i]; }
  // Per-row counts of owned and ghost neighbours: exactly the off-diagonal structure of an operator
  // matrix with one row per particle (add 1 to diag for the particle itself).
  void countOwnedGhost(PetscInt nOwned, std::vector<PetscInt> &nDiag, std::vector<PetscInt> &nOff) const;
};

// All j != i with |x_i - x_j| < radius, for every owned i. O(N) expected.
template <int Dim>
PetscErrorCode BuildNeighborList(const ParticleSet<Dim> &ps, PetscReal radius, NeighborList *nl);

// On a graded cloud: keeps in row i only the j with |x_i - x_j| < radius * h_i / hMax (hField: the
// per-particle smoothing lengths, owned and ghosts). The rows are then no longer symmetric: a
// coarse particle sees a fine one that does not see it.
template <int Dim>
void PruneNeighborList(const ParticleSet<Dim> &ps, const double *hField, PetscReal hMax, NeighborList *nl);

} // namespace gfdmix
