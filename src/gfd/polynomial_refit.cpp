// Weighted least-squares polynomial refit for shifted particles.
#include <gfdmix/gfd/kernel.hpp>
#include <gfdmix/gfd/polynomial_refit.hpp>
#include <Eigen/Dense>

namespace gfdmix {

namespace {

// Fixed-capacity Eigen types (a quartic in 3D has 34 terms; fields have at most 3 components), so the
// per-particle fit in the time loop does not touch the heap.
constexpr int kMaxTerms = 34, kMaxComp = 3;
using Basis  = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxTerms, 1>;
using Normal = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxTerms, kMaxTerms>;
using Coeffs = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxTerms, kMaxComp>;

// Exponents of the monomials of total degree 1..degree in Dim variables, lowest degree first.
template <int Dim>
std::vector<std::array<int, Dim>> Monomials(int degree, int lowest = 1)
{
  std::vector<std::array<int, Dim>> all;
  std::array<int, Dim>              e{};
  // Every exponent vector with entries 0..degree, kept if its total degree is lowest..degree.
  const int                         base = degree + 1;
  int                               count = 1;
  for (int d = 0; d < Dim; ++d) count *= base;
  for (int c = 0; c < count; ++c) {
    int rest = c, total = 0;
    for (int d = 0; d < Dim; ++d) {
      e[d] = rest % base;
      rest /= base;
      total += e[d];
    }
    if (total >= lowest && total <= degree) all.push_back(e);
  }
  std::stable_sort(all.begin(), all.end(), [](const auto &a, const auto &b) {
    int ta = 0, tb = 0;
    for (int d = 0; d < Dim; ++d) ta += a[d], tb += b[d];
    return ta < tb;
  });
  return all;
}

template <int Dim>
void Evaluate(const std::vector<std::array<int, Dim>> &mono, const Point<Dim> &s, Basis &P)
{
  P.resize(mono.size());
  for (size_t m = 0; m < mono.size(); ++m) {
    double v = 1;
    for (int d = 0; d < Dim; ++d)
      for (int p = 0; p < mono[m][d]; ++p) v *= s[d];
    P[m] = v;
  }
}

// Weighted least-squares fit of the monomials `mono` in (x_j - centre) / h over i and its
// neighbours, weights W(|x_j - centre| / h), to f_j - f_i (anchored: a Taylor fit about x_i, with
// mono of degree >= 1) or to f_j (mono with the constant: moving least squares about centre);
// false if they do not determine it.
template <int Dim>
bool Fit(const ParticleSet<Dim> &ps, const NeighborList &nl, PetscReal h, PetscInt i, const Point<Dim> &centre, const std::vector<std::array<int, Dim>> &mono,
         const double *f, int ncomp, bool anchored, Coeffs &a, double *pivot)
{
  const int nb  = static_cast<int>(mono.size());
  Normal    M   = Normal::Zero(nb, nb);
  Coeffs    rhs = Coeffs::Zero(nb, ncomp);
  Basis     P(nb);
  auto      add = [&](PetscInt j) {
    const Point<Dim> r = (ps.x[j] - centre) / h;
    const double     w = QuinticKernel(r.norm());
    if (w <= 0) return;
    Evaluate<Dim>(mono, r, P);
    M.noalias() += w * P * P.transpose();
    for (int c = 0; c < ncomp; ++c) rhs.col(c) += w * (f[j * ncomp + c] - (anchored ? f[i * ncomp + c] : 0.0)) * P;
  };
  add(i); // anchored: adds nothing (f_i - f_i = 0)
  for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) add(nl.index[k]);
  Eigen::LDLT<Normal> ldlt(M);
  const auto          D = ldlt.vectorD();
  *pivot                = D.minCoeff() / std::max(D.maxCoeff(), 1e-300);
  if (ldlt.info() != Eigen::Success || !(*pivot > 1e-12)) return false;
  a = ldlt.solve(rhs);
  return true;
}

} // namespace

template <int Dim>
PetscErrorCode RefitShift(const ParticleSet<Dim> &ps, const NeighborList &nl, PetscReal h, int degree, const double *f, int ncomp, const double *dr,
                          double *out)
{
  PetscFunctionBeginUser;
  PetscCheck(degree >= 2 && degree <= 4, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Shift refit degree %d: accepted 2, 3 or 4", degree);
  PetscCheck(ncomp <= kMaxComp, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Shift refit of a %d-component field: at most %d", ncomp, kMaxComp);
  const auto high = Monomials<Dim>(degree), quad = Monomials<Dim>(2);
  Coeffs     a;
  Basis      P;
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    for (int c = 0; c < ncomp; ++c) out[i * ncomp + c] = f[i * ncomp + c];
    Point<Dim> s;
    for (int d = 0; d < Dim; ++d) s[d] = dr[i * Dim + d] / h;
    if (!isFluid(ps.kind[i]) || s.squaredNorm() == 0) continue;
    double      pivot;
    const auto *mono = &high;
    // The corner of a free cloud can hold fewer neighbours than a cubic has terms: quadratic there.
    bool ok = Fit<Dim>(ps, nl, h, i, ps.x[i], high, f, ncomp, true, a, &pivot);
    if (!ok && degree > 2) ok = Fit<Dim>(ps, nl, h, i, ps.x[i], *(mono = &quad), f, ncomp, true, a, &pivot);
    PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_MAT_LU_ZRPVT, "Singular shift refit (-shift_correction) at particle gid %" PetscInt_FMT " with %" PetscInt_FMT " neighbours: relative pivot %g",
               ps.gid[i], nl.rowSize(i), pivot);
    Evaluate<Dim>(*mono, s, P);
    for (int c = 0; c < ncomp; ++c) out[i * ncomp + c] += P.dot(a.col(c));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode MlsAtShiftedPoints(const ParticleSet<Dim> &ps, const NeighborList &nl, PetscReal h, int degree, const double *f, int ncomp, const double *dr, double *out)
{
  PetscFunctionBeginUser;
  PetscCheck(degree >= 1 && degree <= 4, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Moving least-squares degree %d: accepted 1 to 4", degree);
  PetscCheck(ncomp <= kMaxComp, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Moving least squares of a %d-component field: at most %d", ncomp, kMaxComp);
  std::vector<std::vector<std::array<int, Dim>>> mono; // degree, degree - 1, ..., 1, each with the constant
  for (int p = degree; p >= 1; --p) mono.push_back(Monomials<Dim>(p, 0));
  Coeffs a;
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    for (int c = 0; c < ncomp; ++c) out[i * ncomp + c] = f[i * ncomp + c];
    if (!isFluid(ps.kind[i])) continue;
    Point<Dim> xc = ps.x[i];
    for (int d = 0; d < Dim; ++d) xc[d] += dr[i * Dim + d];
    double pivot;
    bool   ok = false;
    // The corner of a free cloud may not determine the full degree: the next lower one there.
    for (size_t k = 0; k < mono.size() && !ok; ++k) ok = Fit<Dim>(ps, nl, h, i, xc, mono[k], f, ncomp, false, a, &pivot);
    PetscCheck(ok, PETSC_COMM_SELF, PETSC_ERR_MAT_LU_ZRPVT,
               "Singular moving least-squares fit at the departure point of particle gid %" PetscInt_FMT " with %" PetscInt_FMT " neighbours: relative pivot %g", ps.gid[i], nl.rowSize(i), pivot);
    for (int c = 0; c < ncomp; ++c) out[i * ncomp + c] = a(0, c);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

template PetscErrorCode MlsAtShiftedPoints<2>(const ParticleSet<2> &, const NeighborList &, PetscReal, int, const double *, int, const double *, double *);
template PetscErrorCode MlsAtShiftedPoints<3>(const ParticleSet<3> &, const NeighborList &, PetscReal, int, const double *, int, const double *, double *);
template PetscErrorCode RefitShift<2>(const ParticleSet<2> &, const NeighborList &, PetscReal, int, const double *, int, const double *, double *);
template PetscErrorCode RefitShift<3>(const ParticleSet<3> &, const NeighborList &, PetscReal, int, const double *, int, const double *, double *);

} // namespace gfdmix
