// Field values at shifted positions from a weighted least-squares polynomial fitted about each
// particle at the particles' current positions. The stored quadratic fit (Stencils::fit) was built
// where the particles stood at the last stencil build; after an advection step the neighbours have
// moved by dt (u_j - u_i), which in a boundary layer is a sizeable part of the spacing. This refit
// uses where they are now, and can go to degree 3, whose error at an offset s is O(s h^3) instead
// of O(s h^2): less smoothing of resolved flow by each shift.
#pragma once
#include <gfdmix/gfd/stencil.hpp>

namespace gfdmix {

// out_i = f_i + sum_m a_m P_m(dr_i / h) for every owned fluid particle with a nonzero shift
// (others: out_i = f_i), where a fits f_j - f_i = sum_m a_m P_m((x_j - x_i)/h) over the neighbours j with
// quintic-kernel weights, P the monomials of degree 1..degree. f has ncomp components per owned and
// ghost particle (ghost values current), at most 3; dr has Dim entries per owned particle. Where the
// neighbours do not determine a cubic (the corner of a free cloud) the quadratic is fitted; where
// they do not determine that either, it is an error naming the particle.
template <int Dim>
PetscErrorCode RefitShift(const ParticleSet<Dim> &ps, const NeighborList &nl, PetscReal h, int degree, const double *f, int ncomp, const double *dr,
                          double *out);

// out_i = the value at x_i + dr_i of the polynomial of degree `degree` (constant included) fitted to
// f over i and its neighbours with weights W(|x_j - x_i - dr_i| / h): moving least squares centred
// at the shifted point, so the fit leans on the neighbours around it rather than around x_i. Only
// owned fluid particles; others keep f_i. Where the neighbours do not determine that degree, the
// highest lower one they determine is fitted.
template <int Dim>
PetscErrorCode MlsAtShiftedPoints(const ParticleSet<Dim> &ps, const NeighborList &nl, PetscReal h, int degree, const double *f, int ncomp, const double *dr, double *out);

} // namespace gfdmix
