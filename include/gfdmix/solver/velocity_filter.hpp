// Fourth-order velocity filter applied after every projection: u <- u - eps h^4 L(L u) on fluid
// particles, L the viscous term's GFD Laplacian (with mirrored dummies), h the smoothing length.
// Why: the approximate projection P = I - G A^-1 D is not a contraction next to walls, where eq. 13
// is not D G (alternating wall-normal velocities in the first fluid row grow by 2e-3 per projection
// on the lattice), nor on disordered clouds (interior modes, 5e-4 at jitter 0.2 dx); see
// docs/walls.md, "A fourth-order filter after the projection". The filter damps exactly those
// grid-scale modes (h^4 L^2 is O(1) on them) and is consistent on smooth fields: L L annihilates
// quadratics, so in the interior its change per step is eps h^4 lap^2 u, third order per unit time
// at a fixed CFL number. Next to a wall it inherits the first fluid row's O(1) Laplacian error and
// is second order per step (VelocityFilter tests). L u is extended to walls and dummies evenly (zero
// normal derivative), since it is not prescribed there. On by default (eps = 1e-3);
// -projection_filter 0 gives the paper's projection.
// -projection_filter_wall_band W: within W h of a wall only the wall-normal velocity is filtered.
// The growing wall modes are wall-normal velocities, while the tangential velocity there carries
// the boundary layer, on which the filter's second-order wall error acts. Measured, it is not more
// accurate and is a contraction only on the lattice (docs/walls.md, "The filter's wall band").
#pragma once
#include <gfdmix/gfd/operators.hpp>
#include <gfdmix/solver/wall_mirror.hpp>

namespace gfdmix {

template <int Dim>
class VelocityFilter {
public:
  PetscErrorCode setFromOptions(MPI_Comm comm);
  // The walls the band is measured from: the faces of the fluid region.
  void           setWalls(const Box<Dim> &fluid) { walls_ = fluid; }
  bool           active() const { return eps_ > 0; }
  PetscReal      strength() const { return eps_; }
  PetscReal      wallBand() const { return band_; }
  // u (owned and ghost entries, Dim per particle) filtered on owned fluid particles, then its ghosts
  // refreshed. h: the smoothing length, or hField[i] per particle on a graded cloud (null: h).
  // uw: the wall velocity the dummies mirror about (Dim per particle; null: walls at rest). Collective.
  PetscErrorCode apply(ParticleSet<Dim> &ps, Halo<Dim> &halo, const WallMirror<Dim> &mirror, const Stencils<Dim> &st, const double *uw, PetscReal h, const double *hField, double *u);

private:
  // Whether component d of particle x is filtered: not if d is tangential to a wall within band_ h.
  bool filtered(const Point<Dim> &x, int d, double h) const;

  Box<Dim>            walls_;
  PetscReal           band_ = 0;
  PetscReal           eps_ = 1e-3; // twice the smallest that makes P a contraction on the test's clouds; short on a jittered cloud at dx = 0.025 (docs/walls.md)
  std::vector<double> ext_, lap_;
};

} // namespace gfdmix
