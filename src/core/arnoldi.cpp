#include <gfdmix/core/arnoldi.hpp>
#include <Eigen/Eigenvalues>
#include <random>
#include <vector>

namespace gfdmix {

namespace {

// The Ritz pair of largest modulus of the leading k x k block of the Hessenberg matrix H; the
// residual of its Ritz vector is |h(k, k-1)| |y(k-1)| for a unit y.
void OutermostRitz(const Eigen::MatrixXd &H, PetscInt k, ArnoldiEstimate *est)
{
  Eigen::EigenSolver<Eigen::MatrixXd> es(H.topLeftCorner(k, k), true);
  Eigen::Index                         best = 0;
  es.eigenvalues().cwiseAbs().maxCoeff(&best);
  const Eigen::VectorXcd y = es.eigenvectors().col(best).normalized();
  est->value               = es.eigenvalues()(best);
  est->residual            = std::abs(H(k, k - 1)) * std::abs(y(k - 1));
  est->steps               = k;
}

double Dot(const double *a, const double *b, PetscInt n)
{
  double s = 0;
  for (PetscInt i = 0; i < n; ++i) s += a[i] * b[i];
  return s;
}

// The same eigenvalue of a real map, whichever of a complex-conjugate pair each one is.
bool SameEigenvalue(std::complex<double> a, std::complex<double> b, double eps)
{
  return std::abs(a - b) <= eps || std::abs(a - std::conj(b)) <= eps;
}

} // namespace

PetscErrorCode ArnoldiOutermost(const LinearMap &apply, PetscInt n, PetscInt maxSteps, PetscInt checkEvery, double tol, ArnoldiEstimate *out, const ArnoldiMonitor &monitor)
{
  PetscFunctionBeginUser;
  PetscCheck(n > 0 && maxSteps > 0 && checkEvery > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Arnoldi needs n, maxSteps, checkEvery > 0 (got %" PetscInt_FMT ", %" PetscInt_FMT ", %" PetscInt_FMT ")", n, maxSteps, checkEvery);
  const PetscInt      m = std::min(maxSteps, n);
  std::vector<double> V(static_cast<size_t>(n) * (m + 1));
  Eigen::MatrixXd     H = Eigen::MatrixXd::Zero(m + 1, m);
  std::mt19937_64     gen(20261224); // the same start on every rank
  std::uniform_real_distribution<double> uni(-1, 1);
  for (PetscInt i = 0; i < n; ++i) V[i] = uni(gen);
  const double norm0 = std::sqrt(Dot(V.data(), V.data(), n));
  for (PetscInt i = 0; i < n; ++i) V[i] /= norm0;
  *out = ArnoldiEstimate{};
  PetscInt             confirmAt = -1, nextCheck = 0; // the step at which a converged pair is checked again; the next check
  std::complex<double> first;          // that pair's value when it converged
  for (PetscInt j = 0; j < m; ++j) {
    double *w = V.data() + static_cast<size_t>(n) * (j + 1);
    PetscCall(apply(V.data() + static_cast<size_t>(n) * j, w));
    // Classical Gram-Schmidt twice: as orthogonal as the modified one repeated, and two matrix-vector
    // products per pass instead of 2 (j + 1) vector operations.
    Eigen::Map<const Eigen::MatrixXd> basis(V.data(), n, j + 1);
    Eigen::Map<Eigen::VectorXd>       wv(w, n);
    for (int pass = 0; pass < 2; ++pass) {
      const Eigen::VectorXd c = basis.transpose() * wv;
      wv -= basis * c;
      H.col(j).head(j + 1) += c;
    }
    H(j + 1, j) = std::sqrt(Dot(w, w, n));
    const bool invariant = H(j + 1, j) <= 1e-14 * H.col(j).norm();
    // The Ritz values cost O(k^3) at step k: checks thin out to every tenth of the steps so far.
    if (invariant || (j + 1 >= nextCheck && (j + 1) % checkEvery == 0) || j + 1 == m) {
      nextCheck = j + 1 + std::max(checkEvery, (j + 1) / 10);
      OutermostRitz(H, j + 1, out);
      if (monitor) PetscCall(monitor(*out));
      if (invariant) {
        out->confirmed = out->residual < tol;
        break;
      }
      const bool converged = out->residual < tol;
      if (confirmAt > 0 && (!converged || !SameEigenvalue(out->value, first, 100 * tol * std::max(1.0, std::abs(first))))) confirmAt = -1;
      if (confirmAt < 0 && converged) {
        confirmAt = 2 * (j + 1);
        first     = out->value;
      } else if (confirmAt > 0 && j + 1 >= confirmAt) {
        out->confirmed = true;
        break;
      }
    }
    for (PetscInt r = 0; r < n; ++r) w[r] /= H(j + 1, j);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace gfdmix
