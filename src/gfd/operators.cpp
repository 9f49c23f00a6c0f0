// GFD operators as explicit neighbour sums over the precomputed stencils.
#include <gfdmix/gfd/operators.hpp>
#include <algorithm>

namespace gfdmix {

static inline double HarmonicMean(const double *gamma, PetscInt i, PetscInt j)
{
  return gamma ? 2 * gamma[i] * gamma[j] / (gamma[i] + gamma[j]) : 1.0;
}

// Gradient and Laplacian weights of neighbour entry k from the quadratic fit (the
// operators' gradient uses (f_i - f_j), hence the sign).
template <int Dim>
static Point<Dim> FitGradient(const Stencils<Dim> &st, PetscInt i, PetscInt k)
{
  Point<Dim> g;
  for (int d = 0; d < Dim; ++d) g[d] = -st.fit[k * Stencils<Dim>::kQuadTerms + d] / st.hOf(i);
  return g;
}

template <int Dim>
static double FitLaplacian(const Stencils<Dim> &st, PetscInt i, PetscInt k)
{
  double lap = 0;
  for (int d = 0; d < Dim; ++d) lap += 2 * st.fit[k * Stencils<Dim>::kQuadTerms + QuadraticDiagonal<Dim>(d)];
  return lap / (st.hOf(i) * st.hOf(i));
}

template <int Dim>
void GfdOperators<Dim>::gradientRow(PetscInt i, const double *gamma, std::vector<Point<Dim>> &g) const
{
  const NeighborList &nl = *st_.nl;
  g.resize(nl.rowSize(i));
  for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
    const PetscInt j      = nl.index[k];
    g[k - nl.offset[i]] = HarmonicMean(gamma, i, j) * (st_.gradientFromFit ? FitGradient(st_, i, k) : Point<Dim>(st_.w[k] * (st_.B[i] * (ps_.x[i] - ps_.x[j]))));
  }
}

template <int Dim>
void GfdOperators<Dim>::laplacianRow(PetscInt i, const double *gamma, std::vector<double> &c) const
{
  const NeighborList &nl = *st_.nl;
  c.resize(nl.rowSize(i));
  const double scale = 2.0 * Dim * st_.L[i];
  for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
    const PetscInt j      = nl.index[k];
    const double   fac    = 1 - (ps_.x[i] - ps_.x[j]).dot(st_.o[i]);
    c[k - nl.offset[i]] = HarmonicMean(gamma, i, j) * (st_.order == 2 ? FitLaplacian(st_, i, k) : scale * st_.w[k] * fac);
  }
}

template <int Dim>
void GfdOperators<Dim>::gradient(const double *f, double *out) const
{
  weightedGradient(f, nullptr, out);
}

template <int Dim>
void GfdOperators<Dim>::weightedGradient(const double *p, const double *gamma, double *out) const
{
  const NeighborList     &nl = *st_.nl;
  std::vector<Point<Dim>> g;
  for (PetscInt i = 0; i < ps_.numOwned(); ++i) {
    gradientRow(i, gamma, g);
    Point<Dim> s = Point<Dim>::Zero();
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) s += g[k - nl.offset[i]] * (p[i] - p[nl.index[k]]);
    for (int d = 0; d < Dim; ++d) out[i * Dim + d] = s[d];
  }
}

template <int Dim>
void GfdOperators<Dim>::gradientTensor(const double *u, double *out) const
{
  const NeighborList     &nl = *st_.nl;
  std::vector<Point<Dim>> g;
  for (PetscInt i = 0; i < ps_.numOwned(); ++i) {
    gradientRow(i, nullptr, g);
    Tensor<Dim> T = Tensor<Dim>::Zero();
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const PetscInt j = nl.index[k];
      for (int b = 0; b < Dim; ++b) T.col(b) += g[k - nl.offset[i]] * (u[i * Dim + b] - u[j * Dim + b]);
    }
    for (int a = 0; a < Dim; ++a)
      for (int b = 0; b < Dim; ++b) out[(i * Dim + a) * Dim + b] = T(a, b);
  }
}

template <int Dim>
void GfdOperators<Dim>::divergence(const double *u, double *out, bool fluidOnly) const
{
  const NeighborList     &nl = *st_.nl;
  std::vector<Point<Dim>> g;
  for (PetscInt i = 0; i < ps_.numOwned(); ++i) {
    gradientRow(i, nullptr, g);
    double s = 0;
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const PetscInt j = nl.index[k];
      if (fluidOnly && !isFluid(ps_.kind[j])) continue;
      for (int d = 0; d < Dim; ++d) s += g[k - nl.offset[i]][d] * (u[i * Dim + d] - u[j * Dim + d]);
    }
    out[i] = s;
  }
}

template <int Dim>
void GfdOperators<Dim>::laplacian(const double *f, int ncomp, double *out) const
{
  const NeighborList &nl = *st_.nl;
  std::vector<double> c;
  for (PetscInt i = 0; i < ps_.numOwned(); ++i) {
    if (st_.laplacianFromFit) {
      c.resize(nl.rowSize(i));
      for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) c[k - nl.offset[i]] = FitLaplacian(st_, i, k);
    } else laplacianRow(i, nullptr, c);
    for (int m = 0; m < ncomp; ++m) {
      double s = 0;
      for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) s += c[k - nl.offset[i]] * (f[nl.index[k] * ncomp + m] - f[i * ncomp + m]);
      out[i * ncomp + m] = s;
    }
  }
}

template <int Dim>
void GfdOperators<Dim>::weightedLaplacian(const double *p, const double *gamma, double *out) const
{
  const NeighborList &nl = *st_.nl;
  std::vector<double> c;
  for (PetscInt i = 0; i < ps_.numOwned(); ++i) {
    laplacianRow(i, gamma, c);
    double s = 0;
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) s += c[k - nl.offset[i]] * (p[nl.index[k]] - p[i]);
    out[i] = s;
  }
}

template <int Dim>
void GfdOperators<Dim>::quadraticShift(const double *f, int ncomp, const double *dr, double *out) const
{
  constexpr int       NB = Stencils<Dim>::kQuadTerms;
  const NeighborList &nl = *st_.nl;
  for (PetscInt i = 0; i < ps_.numOwned(); ++i) {
    Point<Dim> s;
    for (int a = 0; a < Dim; ++a) s[a] = dr[i * Dim + a] / st_.hOf(i);
    const Eigen::Matrix<double, NB, 1> P = QuadraticBasis<Dim>(s);
    for (int c = 0; c < ncomp; ++c) out[i * ncomp + c] = f[i * ncomp + c];
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const double pk = Eigen::Map<const Eigen::Matrix<double, NB, 1>>(&st_.fit[k * NB]).dot(P);
      for (int c = 0; c < ncomp; ++c) out[i * ncomp + c] += pk * (f[nl.index[k] * ncomp + c] - f[i * ncomp + c]);
    }
  }
}

template <int Dim>
void ClampToLocalRange(const ParticleSet<Dim> &ps, const NeighborList &nl, PetscInt i, const Point<Dim> &centre, double reach, const double *f, int nc, double *value)
{
  const double reach2 = reach * reach;
  for (int c = 0; c < nc; ++c) {
    double lo = f[i * nc + c], hi = lo;
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const PetscInt j = nl.index[k];
      if ((ps.x[j] - centre).squaredNorm() > reach2) continue;
      lo = std::min(lo, f[j * nc + c]);
      hi = std::max(hi, f[j * nc + c]);
    }
    value[c] = std::clamp(value[c], lo, hi);
  }
}

template void ClampToLocalRange<2>(const ParticleSet<2> &, const NeighborList &, PetscInt, const Point<2> &, double, const double *, int, double *);
template void ClampToLocalRange<3>(const ParticleSet<3> &, const NeighborList &, PetscInt, const Point<3> &, double, const double *, int, double *);
template class GfdOperators<2>;
template class GfdOperators<3>;

} // namespace gfdmix
