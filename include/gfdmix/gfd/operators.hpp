// GFD differential operators on owned particles (paper eqs. 9, 11, 14, 19, 22). Inputs are
// particle-major arrays over owned + ghost particles with current ghost values; outputs cover
// owned particles only. The Laplacians use (f_j - f_i), so they return +laplacian(f).
#pragma once
#include <gfdmix/gfd/stencil.hpp>

namespace gfdmix {

template <int Dim>
class GfdOperators {
public:
  GfdOperators(const ParticleSet<Dim> &ps, const Stencils<Dim> &st) : ps_(ps), st_(st) {}
  const Stencils<Dim> &stencils() const { return st_; }

  // grad f (eq. 9): out has Dim entries per owned particle.
  void gradient(const double *f, double *out) const;
  // Velocity-gradient tensor (grad u)_ab = d u_b / d x_a of a Dim-component field: Dim*Dim entries.
  void gradientTensor(const double *u, double *out) const;
  // div u: the trace of eq. 9 applied to u; with u = alpha u0 this is eq. 19.
  // With fluidOnly, only fluid neighbours enter the sum (used on wall rows: see docs/walls.md).
  void divergence(const double *u, double *out, bool fluidOnly = false) const;
  // Laplacian of an ncomp-component field, component-wise: eqs. 11-13, or the quadratic fit's when
  // st.laplacianFromFit (exact for every quadratic on any cloud). The PPE rows (laplacianRow) keep
  // eq. 13 unless the order is 2.
  void laplacian(const double *f, int ncomp, double *out) const;
  // gamma-weighted gradient with harmonic-mean density smoothing (eq. 14).
  void weightedGradient(const double *p, const double *gamma, double *out) const;
  // div(gamma grad p) with harmonic-mean weights (eq. 22, sign fixed).
  void weightedLaplacian(const double *p, const double *gamma, double *out) const;

  // Value at x_i + dr_i of the quadratic fit about i (needs st.hasFit()): f_i + grad f . dr +
  // dr^T H dr / 2, component-wise for an ncomp-component field; dr has Dim entries per owned particle.
  void quadraticShift(const double *f, int ncomp, const double *dr, double *out) const;

  // Row coefficients c_k of the (weighted) Laplacian at particle i (with order-2 stencils the weights
  // scale the fitted coefficients, which is not a consistent div(gamma grad) form), so that
  // lap(f)_i = sum_k c_k (f_j(k) - f_i); gamma may be null for weight 1.
  void laplacianRow(PetscInt i, const double *gamma, std::vector<double> &c) const;
  // Row coefficients g_k (vectors) of the gradient at i: grad(f)_i = sum_k g_k (f_i - f_j(k)).
  void gradientRow(PetscInt i, const double *gamma, std::vector<Point<Dim>> &g) const;

private:
  const ParticleSet<Dim> &ps_;
  const Stencils<Dim>    &st_;
};

// Clamps value (nc components) to the range of f over particle i and its neighbours within `reach`
// of `centre`: a fitted value taken away from x_i (a shift, a departure point) then creates no new
// extrema, which the fit's weights, not all positive, would allow.
template <int Dim>
void ClampToLocalRange(const ParticleSet<Dim> &ps, const NeighborList &nl, PetscInt i, const Point<Dim> &centre, double reach, const double *f, int nc, double *value);

} // namespace gfdmix
