// Halo: ghost copies of other ranks' particles within the kernel support, and a PetscSF plan
// (roots = owned particles, leaves = ghosts) to refresh chosen fields of those copies.
#pragma once
#include <gfdmix/parallel/decomposition.hpp>
#include <petscsf.h>
#include <map>

namespace gfdmix {

template <int Dim>
class Halo {
public:
  // Replaces the ghosts of ps by copies of every particle of another rank lying within `radius`
  // of a cell this rank owns, with all their fields. Collective.
  PetscErrorCode build(const Decomposition<Dim> &decomp, ParticleSet<Dim> &ps, PetscReal radius);
  // Copies the owners' current values of the named fields into the ghosts. Collective.
  PetscErrorCode refresh(ParticleSet<Dim> &ps, const std::vector<int> &fields);
  // Same for a caller-owned array of nOwned + nGhost entries of ncomp values each.
  PetscErrorCode refreshReals(double *data, int ncomp);
  PetscErrorCode refreshInts(PetscInt *data);
  PetscErrorCode refreshPositions(ParticleSet<Dim> &ps);
  // Contiguous global numbering: owned particle i of this rank gets (rank offset + i), and every
  // ghost its owner's number (the rows of a distributed operator). Collective.
  PetscErrorCode globalIndices(MPI_Comm comm, std::vector<PetscInt> *index);
  PetscErrorCode destroy();

  PetscInt numGhost() const { return nGhost_; }

private:
  PetscErrorCode unitType(int ncomp, MPI_Datatype *type);
  PetscSF                 sf_ = nullptr;
  PetscInt                nOwned_ = 0, nGhost_ = 0;
  std::map<int, MPI_Datatype> types_;
};

} // namespace gfdmix
