// GFD stencil construction (paper eqs. 8, 10, 12, 13).
#include <gfdmix/core/log_events.hpp>
#include <gfdmix/gfd/kernel.hpp>
#include <gfdmix/gfd/stencil.hpp>
#include <limits>

namespace gfdmix {

// Second-order fit at particle i: f_j - f_i = sum_m a_m P_m((x_j - x_i)/h) with P the Dim linear
// and Dim(Dim+1)/2 quadratic monomials, weighted by W_ij. The weights of each neighbour in the fitted
// coefficients follow from the normal equations.
template <int Dim>
static PetscErrorCode QuadraticRow(const ParticleSet<Dim> &ps, const NeighborList &nl, PetscInt i, PetscReal h, Stencils<Dim> *st)
{
  constexpr int NB = Stencils<Dim>::kQuadTerms;
  using Vec        = Eigen::Matrix<double, NB, 1>;
  Eigen::Matrix<double, NB, NB> M = Eigen::Matrix<double, NB, NB>::Zero();
  PetscFunctionBeginUser;
  for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
    const Vec P = QuadraticBasis<Dim>((ps.x[nl.index[k]] - ps.x[i]) / h);
    M += st->w[k] * P * P.transpose();
  }
  Eigen::LDLT<Eigen::Matrix<double, NB, NB>> ldlt(M);
  const auto      D   = ldlt.vectorD();
  const PetscReal rel = D.minCoeff() / std::max(D.maxCoeff(), 1e-300);
  PetscCheck(ldlt.info() == Eigen::Success && rel > 1e-10, PETSC_COMM_SELF, PETSC_ERR_MAT_LU_ZRPVT,
             "Singular quadratic least-squares fit (used by -gfd_order 2, the fit gradient, the fit Laplacian, the shifting correction and the remeshed step) at particle gid %" PetscInt_FMT " (kind %d) with %" PetscInt_FMT
             " neighbours: relative pivot %g; it needs neighbours that span a quadratic within 3h",
             ps.gid[i], ps.kind[i], nl.rowSize(i), (double)rel);
  for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
    const Vec a = ldlt.solve(st->w[k] * QuadraticBasis<Dim>((ps.x[nl.index[k]] - ps.x[i]) / h));
    for (int m = 0; m < NB; ++m) st->fit[k * NB + m] = a[m];
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode BuildStencils(const ParticleSet<Dim> &ps, const NeighborList &nl, PetscReal hMax, Stencils<Dim> *st, int order, bool quadratic, const double *hField)
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->stencils, 0, 0, 0, 0));
  const PetscInt n = ps.numOwned();
  st->nl           = &nl;
  st->h            = hMax;
  if (hField) st->hi.assign(hField, hField + n);
  else st->hi.clear();
  st->w.resize(nl.index.size());
  st->B.resize(n);
  st->o.resize(n);
  st->L.resize(n);
  st->order           = order;
  st->gradientFromFit = order == 2;
  st->laplacianFromFit = order == 2;
  quadratic = quadratic || order == 2;
  st->fit.resize(quadratic ? nl.index.size() * Stencils<Dim>::kQuadTerms : 0);
  for (PetscInt i = 0; i < n; ++i) {
    const PetscReal h = st->hOf(i);
    Tensor<Dim> M   = Tensor<Dim>::Zero();
    Point<Dim>  sum = Point<Dim>::Zero();
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const Point<Dim> r = ps.x[i] - ps.x[nl.index[k]];
      const PetscReal  W = QuinticKernel(r.norm() / h);
      st->w[k]           = W;
      M += W * r * r.transpose();
      sum += W * r;
    }
    // Relative determinant: 1 for an isotropic neighbourhood, 0 for a collinear one.
    const PetscReal scale = M.trace() / Dim;
    const PetscReal rel   = scale > 0 ? M.determinant() / std::pow(scale, Dim) : 0;
    PetscCheck(rel > 1e-8, PETSC_COMM_SELF, PETSC_ERR_MAT_LU_ZRPVT,
               "Singular GFD moment matrix (eq. 10) at particle gid %" PetscInt_FMT " (kind %d) with %" PetscInt_FMT
               " neighbours: relative determinant %g; it needs at least %d non-collinear neighbours within 3h",
               ps.gid[i], ps.kind[i], nl.rowSize(i), (double)rel, Dim + 1);
    st->B[i] = M.inverse();
    st->o[i] = st->B[i] * sum;
    PetscReal Linv = 0;
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const Point<Dim> r = ps.x[i] - ps.x[nl.index[k]];
      Linv += r.squaredNorm() * st->w[k] * (1 - r.dot(st->o[i]));
    }
    // On a one-sided stencil (a corner of a free cloud, the outer dummy layer) eq. 13 can be <= 0:
    // the Laplacian does not exist there. Mark it; any use of it is then loud (NaN, or an error
    // from the caller that requires it).
    st->L[i] = Linv > 1e-12 * M.trace() * h * h ? 1.0 / Linv : std::numeric_limits<PetscReal>::quiet_NaN();
    if (quadratic) PetscCall(QuadraticRow(ps, nl, i, h, st));
  }
  PetscCall(PetscLogEventEnd(ev->stencils, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template PetscErrorCode BuildStencils<2>(const ParticleSet<2> &, const NeighborList &, PetscReal, Stencils<2> *, int, bool, const double *);
template PetscErrorCode BuildStencils<3>(const ParticleSet<3> &, const NeighborList &, PetscReal, Stencils<3> *, int, bool, const double *);

} // namespace gfdmix
