// Remeshed convection on fixed particles (-eulerian_convection remesh): after the Lagrangian step
// the fluid particles would sit at x + dt u; shifting them back to the fixed nodes with the quadratic
// correction re-samples the velocity at the departure point, u(x_i) = u_i + grad u . dr + dr^T H dr / 2
// with dr = -dt u_i, from the fit about x_i. It is a semi-Lagrangian step: the second-order term is
// what keeps it stable where forward Euler with the central convection term is not.
#pragma once
#include <gfdmix/gfd/operators.hpp>

namespace gfdmix {

// Re-samples the fluid entries of u (Dim per particle, owned and ghosts, ghosts current) in place,
// each particle with its own h (st.hOf). With limitReach > 0, each component is clipped to the
// range of the particle and its neighbours within limitReach h_i of the departure point
// (quasi-monotone: the fit overshoots next to the lid-end velocity jumps). The departure points x - dt a take the advecting
// velocity a (u itself if null); dr returns their offsets -dt a, work is scratch. The fit: about the
// particle (Taylor, anchored at u_i; degree 2 is the stored fit, 3 and 4 are refitted, RefitShift) or,
// with aboutDeparture, moving least squares centred at the departure point (MlsAtShiftedPoints,
// degree 1-4), which smooths u_i itself as well. Anything but the stored quadratic needs a uniform h.
// limited (one flag per owned particle, all if null) says which particles the limiter clips.
template <int Dim>
PetscErrorCode RemeshVelocity(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, PetscReal dt, double limitReach, int degree, bool aboutDeparture, double *u, const double *a, std::vector<double> &dr,
                              std::vector<double> &work, const char *limited = nullptr);

// -remesh_departure midpoint: out = the velocity at the midpoint x - dt/2 a(x) of each fluid
// particle's trajectory (a the advecting velocity, u itself if null): u re-sampled by the stored
// quadratic fit over half the step, with the same limiter; u elsewhere (out holds owned and ghost
// entries). Passed as the advecting velocity of RemeshVelocity it makes the departure point
// x - dt u_mid second order: x - dt u(x) is off by dt^2/2 (u . grad) u. half returns the offsets
// -dt/2 a, work is scratch.
template <int Dim>
PetscErrorCode MidpointVelocity(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, PetscReal dt, double limitReach, const double *u, const double *a, std::vector<double> &half, std::vector<double> &work,
                                std::vector<double> &out, const char *limited = nullptr);

} // namespace gfdmix
