// Test clouds: lattices and jittered lattices generated from global ids, so every rank count
// builds the same particles; and a helper that distributes them with halos.
#pragma once
#include <gfdmix/gfd/kernel.hpp>
#include <gfdmix/neighbors/neighbor_list.hpp>
#include <gfdmix/parallel/halo.hpp>
#include <gfdmix/parallel/migrate.hpp>
#include <cmath>
#include <cstdint>

namespace gfdmix::test {

// Deterministic uniform number in [0, 1) from (id, salt): splitmix64.
inline double Hash01(std::uint64_t id, std::uint64_t salt)
{
  std::uint64_t z = id * 0x9E3779B97F4A7C15ULL + salt * 0xBF58476D1CE4E5B9ULL + 0x94D049BB133111EBULL;
  z               = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z               = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  z               = z ^ (z >> 31);
  return static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);
}

// Lattice of n^Dim points with spacing 1/n at (i + 0.5)/n, jittered by +-jitter*dx per axis.
// Only every size-th point is created on each rank; Migrate() sorts them out.
template <int Dim>
void AddLattice(ParticleSet<Dim> &ps, int n, double jitter, int rank, int size)
{
  const double dx    = 1.0 / n;
  long         total = 1;
  for (int d = 0; d < Dim; ++d) total *= n;
  for (long g = rank; g < total; g += size) {
    Point<Dim> x;
    long       c = g;
    for (int d = 0; d < Dim; ++d, c /= n) x[d] = ((c % n) + 0.5 + jitter * (2 * Hash01(g, d) - 1)) * dx;
    ps.addOwned(x, static_cast<PetscInt>(g), Kind::Fluid);
  }
}

// Balances, migrates and builds the halo for a support radius `radius`.
template <int Dim>
PetscErrorCode Distribute(MPI_Comm comm, ParticleSet<Dim> &ps, PetscReal radius, Decomposition<Dim> &decomp, Halo<Dim> &halo)
{
  PetscFunctionBeginUser;
  Box<Dim> box;
  box.lo = Point<Dim>::Constant(-0.1);
  box.hi = Point<Dim>::Constant(1.1);
  PetscCall(decomp.setUp(comm, box, radius));
  PetscCall(decomp.balance(ps));
  PetscCall(Migrate(decomp, ps));
  PetscCall(halo.build(decomp, ps, radius));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace gfdmix::test
