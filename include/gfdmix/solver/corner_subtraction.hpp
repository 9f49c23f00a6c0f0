// Subtraction of the singular corner flow. Next to a lid end the velocity jumps and the pressure
// grows like 1/r; GFD stencils across that jump read a spurious divergence and Laplacian, and the
// projection, whose Laplacian (eq. 13) is not the product of its divergence and gradient, leaves a
// first-order mass source there (docs/walls.md). Botella & Peyret (1998) remove the same singularity
// analytically. Here u = w + chi u_s and p = q + chi p_s, with (u_s, p_s) the scene's Stokes corner
// flow (div u_s = 0, nu lap u_s = grad p_s) and chi(rho) a C2 cut-off in the distance rho to the
// corner: 1 below -singular_radius, 0 beyond -singular_taper. The operators then act on the smooth
// part only:
//   du/dt = nu L(u - r) + F - grad q,  F = nu u_s lap(chi) - p_s grad(chi)     (since u_s = u_s(theta))
//   L q = (D(u*) - D(r) + chi' u_s . e_rho) / dt,
// where r is chi u_s sampled on fluid and wall particles and, on dummies, what the wall mirror makes
// of it, so that u - r carries the mirrored smooth part. The shifting corrects u - r with its fit and
// takes r at the particle's new position. r does not depend on u: the step's linear
// map, and so its frozen-particle spectrum, is unchanged; only its forcing is.
// The solver's "pressure" field then holds q, the regular part. Constant viscosity (one phase); in the
// -eulerian diagnostic frame the central convective term is not split; the remeshed one is (the fit
// re-samples w, and chi u_s is taken at the departure point).
#pragma once
#include <gfdmix/gfd/operators.hpp>
#include <gfdmix/solver/wall_mirror.hpp>

namespace gfdmix {

template <int Dim>
class CornerSubtraction {
public:
  PetscErrorCode setFromOptions(MPI_Comm comm);
  bool           active() const { return on_; }
  // Checks that the scene has a singular flow and that the PPE divergence sees mirrored dummies.
  PetscErrorCode setUp(MPI_Comm comm, const Scene<Dim> &scene, const WallMirror<Dim> &mirror, PetscReal nu);
  // Samples r (owned and ghost particles), the forcing F and the divergence share tau at the
  // current positions, with the step's stencils. Collective (the wall mirror reduces over ranks).
  PetscErrorCode sample(ParticleSet<Dim> &ps, Halo<Dim> &halo, const Scene<Dim> &scene, const WallMirror<Dim> &mirror, const GfdOperators<Dim> &op);
  // acc += -nu L(r) + F on fluid particles.
  void addViscous(const ParticleSet<Dim> &ps, const GfdOperators<Dim> &op, double *acc) const;
  // tau = D(r) - chi' u_s . e_rho on fluid particles (0 elsewhere: the wall rows keep their own
  // right-hand side), per owned particle: the part of D(u) that belongs to the corner flow, so that
  // D(u) - tau is the scheme's divergence.
  const std::vector<double> &divergence() const { return tau_; }
  // chi u_s at each dummy's wall point (Dim per particle, zero elsewhere): the wall value of r.
  const std::vector<double> &wallShare() const { return uw_; }

  // Around the shifting's Taylor correction: removeFrom subtracts chi u_s (at the current positions;
  // r on dummies) from u on owned and ghost particles, restoreTo adds chi u_s back at the fluid
  // particles' new positions (their positions plus offset, if given: the remeshed step's departure
  // points) and the removed values elsewhere.
  void removeFrom(const ParticleSet<Dim> &ps, const Scene<Dim> &scene, double *u);
  void restoreTo(const ParticleSet<Dim> &ps, const Scene<Dim> &scene, double *u, const double *offset = nullptr) const;

private:
  // chi and its first two derivatives in rho.
  void cutoff(double rho, double *c, double *c1, double *c2) const;
  // chi u_s at x.
  Point<Dim> value(const Scene<Dim> &scene, const Point<Dim> &x) const;

  PetscBool           on_ = PETSC_FALSE;
  PetscReal           r0_ = 0.1, r1_ = 0.4, nu_ = 0;
  std::vector<double> r_, uw_, force_, g_, tau_, removed_;
  mutable std::vector<double> lap_;
};

} // namespace gfdmix
