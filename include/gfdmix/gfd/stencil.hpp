// Per-particle GFD stencil data: kernel weights W_ij, the renormalisation tensor B_i (eq. 10),
// the offset vector o_i (eq. 12) and the Laplacian normalisation L_i (eq. 13).
#pragma once
#include <gfdmix/neighbors/neighbor_list.hpp>

namespace gfdmix {

template <int Dim>
struct Stencils {
  const NeighborList     *nl = nullptr;
  PetscReal               h  = 0; // the largest smoothing length (the uniform one without refinement)
  // Per-particle smoothing lengths of owned particles on a graded cloud; empty when h is uniform.
  // Particle i's kernel and the scaling of its fit use its own h_i (a gather stencil).
  std::vector<PetscReal>  hi;
  PetscReal hOf(PetscInt i) const { return hi.empty() ? h : hi[i]; }
  std::vector<PetscReal>  w;   // W_ij, aligned with nl->index
  std::vector<Tensor<Dim>> B;  // per owned particle
  std::vector<Point<Dim>>  o;
  std::vector<PetscReal>   L;   // NaN where eq. 13 is not positive (one-sided stencils)
  // Weighted least-squares fit of a full quadratic about each particle (the GFD method of Benito et
  // al.), consistent to second order on disordered clouds; built for order 2 or on request. fit
  // holds, per neighbour entry k, the kQuadTerms weights alpha_k of the fitted coefficients
  // a = sum_k alpha_k (f_j - f_i) of f_j - f_i = sum_m a_m P_m((x_j - x_i)/h), P = QuadraticBasis.
  // With order 2 the operators take their gradient and Laplacian from it.
  static constexpr int     kQuadTerms = Dim + Dim * (Dim + 1) / 2;
  int                      order = 1;
  // Gradient rows (and so the divergence) from the fit: set for order 2, or by a caller that wants
  // the fit's gradient with the renormalised Laplacian.
  bool                     gradientFromFit = false;
  // The explicit Laplacian (the viscous term) from the fit: set for order 2, or by a caller that
  // keeps eq. 13 in the PPE (-viscous_laplacian fit).
  bool                     laplacianFromFit = false;
  std::vector<PetscReal>   fit;
  bool hasFit() const { return !fit.empty(); }
  bool hasLaplacian(PetscInt i) const { return L[i] == L[i]; }
};

// The monomials of the quadratic fit at offset s (in units of h): s_a, then s_a s_b for a <= b.
template <int Dim>
inline Eigen::Matrix<double, Stencils<Dim>::kQuadTerms, 1> QuadraticBasis(const Point<Dim> &s)
{
  Eigen::Matrix<double, Stencils<Dim>::kQuadTerms, 1> P;
  int                                                 m = Dim;
  for (int a = 0; a < Dim; ++a) P[a] = s[a];
  for (int a = 0; a < Dim; ++a)
    for (int b = a; b < Dim; ++b) P[m++] = s[a] * s[b];
  return P;
}

// Index in QuadraticBasis of the monomial s_a s_a.
template <int Dim>
constexpr int QuadraticDiagonal(int a)
{
  return Dim + a * Dim - a * (a - 1) / 2;
}

// Builds the stencils of every owned particle. A particle whose moment matrix is singular (fewer
// than Dim+1 non-collinear neighbours; with the fit, a singular quadratic fit) is an error naming
// it. With order 2 or `quadratic` the least-squares quadratic fit is built too. Positions of ghosts
// must be current. hField, when given, holds every particle's own smoothing length (owned and
// ghosts), each at most h.
template <int Dim>
PetscErrorCode BuildStencils(const ParticleSet<Dim> &ps, const NeighborList &nl, PetscReal h, Stencils<Dim> *st, int order = 1, bool quadratic = false, const double *hField = nullptr);

} // namespace gfdmix
