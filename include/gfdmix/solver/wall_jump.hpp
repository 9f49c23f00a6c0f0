// Where the prescribed wall velocity jumps (the ends of a moving lid): the GFD divergence reads such
// a jump as a source of order 1/dx, so the PPE treats the rows that see one apart (exact rows,
// -ppe_wall_rhs hybrid).
#pragma once
#include <gfdmix/gfd/kernel.hpp>
#include <gfdmix/neighbors/neighbor_list.hpp>
#include <gfdmix/particles/particle_set.hpp>
#include <algorithm>
#include <vector>

namespace gfdmix {

// Whether the kernel support of particle i (itself included) holds two wall particles next to each
// other (closer than 1.5 h) whose prescribed velocities uw differ by more than round-off. The skin
// of the lists does not count, so the answer does not depend on when the lists were built.
template <int Dim>
bool SupportHoldsWallJump(const ParticleSet<Dim> &ps, const NeighborList &nl, PetscInt i, double h, const double *uw)
{
  std::vector<PetscInt> walls;
  if (ps.kind[i] == static_cast<int>(Kind::Wall)) walls.push_back(i);
  for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
    const PetscInt j = nl.index[k];
    if (ps.kind[j] == static_cast<int>(Kind::Wall) && (ps.x[j] - ps.x[i]).norm() < kKernelSupport * h) walls.push_back(j);
  }
  for (size_t a = 0; a < walls.size(); ++a)
    for (size_t b = a + 1; b < walls.size(); ++b) {
      const Point<Dim> ua(uw + walls[a] * Dim), ub(uw + walls[b] * Dim);
      const double     scale = std::max(1.0, std::max(ua.norm(), ub.norm()));
      if ((ps.x[walls[a]] - ps.x[walls[b]]).norm() < 1.5 * h && (ua - ub).norm() > 1e-12 * scale) return true;
    }
  return false;
}

} // namespace gfdmix
