// The cavity scene's initial particles, distributed with halos, neighbour lists and stencils, for
// tests of the pieces that act on them (PPE, shifting). Options are read from the database.
#pragma once
#include "test_clouds.hpp"
#include <gfdmix/gfd/stencil.hpp>
#include <gfdmix/scenes/cavity.hpp>
#include <type_traits>

namespace gfdmix::test {

struct CavityCloud {
  CavityScene      scene;
  ParticleSet<2>   ps;
  Decomposition<2> decomp;
  Halo<2>          halo;
  NeighborList     nl;
  Stencils<2>      st;

  // extraFields registers fields of other units (called before the particles are created).
  template <typename Register = std::nullptr_t>
  PetscErrorCode build(MPI_Comm comm, Register extraFields = nullptr)
  {
    int rank, size;
    PetscFunctionBeginUser;
    PetscCallMPI(MPI_Comm_rank(comm, &rank));
    PetscCallMPI(MPI_Comm_size(comm, &size));
    PetscCall(scene.setFromOptions(comm));
    PetscCall(scene.registerFields(ps));
    if constexpr (!std::is_same_v<Register, std::nullptr_t>) PetscCall(extraFields(ps));
    PetscCall(scene.createParticles(ps, rank, size));
    const double radius = kKernelSupport * scene.smoothingLength();
    PetscCall(decomp.setUp(comm, scene.domain(), radius));
    PetscCall(decomp.balance(ps));
    PetscCall(Migrate(decomp, ps));
    PetscCall(halo.build(decomp, ps, radius));
    PetscCall(BuildNeighborList(ps, radius, &nl));
    const int hf = ps.fieldIndex("smoothing_length"); // a graded cloud (-refine_levels)
    if (hf >= 0) PruneNeighborList(ps, ps.data(hf), scene.smoothingLength(), &nl);
    PetscCall(BuildStencils(ps, nl, scene.smoothingLength(), &st, 1, false, hField()));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  const double *hField() const
  {
    const int hf = ps.fieldIndex("smoothing_length");
    return hf >= 0 ? ps.data(hf) : nullptr;
  }
  ~CavityCloud() { (void)halo.destroy(); }
};

} // namespace gfdmix::test
