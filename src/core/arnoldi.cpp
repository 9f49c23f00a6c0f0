#include <gfdmix/core/arnoldi.hpp>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <random>
#include <vector>

namespace gfdmix {

namespace {

using Cplx = std::complex<double>;

// |h^T y| for the row h^T = H(k, 0:k): the residual ||A V y - lambda V y|| of a unit Ritz vector
// V y of the Krylov decomposition A V_k = V_k H_k + v_k h^T (for plain Arnoldi h = H(k, k-1) e_k).
double Residual(const Eigen::MatrixXd &H, PetscInt k, const Eigen::VectorXcd &y)
{
  Cplx r = 0;
  for (PetscInt i = 0; i < k; ++i) r += H(k, i) * y(i);
  return std::abs(r);
}

// The Ritz pair of largest modulus of the leading k x k block of H.
void OutermostRitz(const Eigen::MatrixXd &H, PetscInt k, ArnoldiEstimate *est)
{
  Eigen::EigenSolver<Eigen::MatrixXd> es(H.topLeftCorner(k, k), true);
  Eigen::Index                         best = 0;
  es.eigenvalues().cwiseAbs().maxCoeff(&best);
  est->value    = es.eigenvalues()(best);
  est->residual = Residual(H, k, es.eigenvectors().col(best).normalized());
}

// Swaps the adjacent diagonal entries i, i+1 of the upper triangular Schur factor T by a plane
// rotation, updating the Schur vectors U (the reordering step of LAPACK's ztrexc).
void SwapDiagonal(Eigen::MatrixXcd &T, Eigen::MatrixXcd &U, Eigen::Index i)
{
  const Cplx   t11 = T(i, i), t22 = T(i + 1, i + 1), f = T(i, i + 1), g = t22 - t11;
  const double nf = std::abs(f), ng = std::abs(g), nr = std::hypot(nf, ng);
  if (ng == 0) return; // equal entries: nothing to swap
  // [c s; -conj(s) c] [f; g] = [r; 0]
  const double c = nf / nr;
  const Cplx   s = nf == 0 ? std::conj(g) / ng : (f / nf) * std::conj(g) / nr;
  for (Eigen::Index j = i + 2; j < T.cols(); ++j) {
    const Cplx x = T(i, j), y = T(i + 1, j);
    T(i, j)      = c * x + s * y;
    T(i + 1, j)  = c * y - std::conj(s) * x;
  }
  auto rotateColumns = [&](Eigen::MatrixXcd &M, Eigen::Index rows) {
    for (Eigen::Index r = 0; r < rows; ++r) {
      const Cplx x = M(r, i), y = M(r, i + 1);
      M(r, i)      = c * x + std::conj(s) * y;
      M(r, i + 1)  = c * y - s * x;
    }
  };
  rotateColumns(T, i);
  rotateColumns(U, U.rows());
  T(i, i)         = t22;
  T(i + 1, i + 1) = t11;
}

// Orders the Schur form by modulus, largest first, each complex Ritz value followed by the one
// nearest its conjugate, until `keep` are placed and the last placed has its partner.
PetscInt SortSchur(Eigen::MatrixXcd &T, Eigen::MatrixXcd &U, PetscInt keep)
{
  const Eigen::Index m     = T.rows();
  const double       scale = T.diagonal().cwiseAbs().maxCoeff();
  bool               owed  = false; // the last placed value is complex and its partner is not placed
  Eigen::Index       p     = 0;
  for (; p < m && (p < keep || owed); ++p) {
    Eigen::Index q = p;
    for (Eigen::Index r = p + 1; r < m; ++r) {
      const bool better = owed ? std::abs(T(r, r) - std::conj(T(p - 1, p - 1))) < std::abs(T(q, q) - std::conj(T(p - 1, p - 1))) : std::abs(T(r, r)) > std::abs(T(q, q));
      if (better) q = r;
    }
    for (Eigen::Index r = q; r > p; --r) SwapDiagonal(T, U, r - 1);
    owed = !owed && std::abs(T(p, p).imag()) > 1e-12 * scale;
  }
  return static_cast<PetscInt>(p);
}

// Thick restart of the Krylov decomposition of size m (Stewart's Krylov-Schur): keeps the
// invariant subspace of H_m belonging to its `keep` Ritz values of largest modulus, in a real
// orthonormal basis Z of the span of their Schur vectors (closed under conjugation: a real
// matrix's subspace for a set of values and their conjugates); V <- V Z, H <- [Z^T H_m Z; h^T Z],
// the newest vector v_m moving to v_r. Returns r; est gets the outermost Ritz pair of H_m.
PetscInt Restart(std::vector<double> &V, PetscInt n, PetscInt m, PetscInt keep, Eigen::MatrixXd &H, ArnoldiEstimate *est)
{
  Eigen::ComplexSchur<Eigen::MatrixXcd> schur(H.topLeftCorner(m, m).cast<Cplx>());
  Eigen::MatrixXcd                      T = schur.matrixT(), U = schur.matrixU();
  const PetscInt                        k = SortSchur(T, U, keep);
  est->value    = T(0, 0); // U e_0 is its eigenvector: T is triangular
  est->residual = Residual(H, m, U.col(0));
  Eigen::MatrixXd W(m, 2 * k);
  W << U.leftCols(k).real(), U.leftCols(k).imag();
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(W);
  qr.setThreshold(1e-10);
  const PetscInt        r = static_cast<PetscInt>(qr.rank());
  const Eigen::MatrixXd Z = Eigen::MatrixXd(qr.householderQ()).leftCols(r);
  const Eigen::MatrixXd B = Z.transpose() * H.topLeftCorner(m, m) * Z;
  const Eigen::RowVectorXd b = H.row(m).head(m) * Z;
  Eigen::Map<Eigen::MatrixXd> basis(V.data(), n, m + 1);
  const Eigen::MatrixXd       kept = basis.leftCols(m) * Z;
  basis.leftCols(r)                = kept;
  basis.col(r)                     = basis.col(m);
  H.setZero();
  H.topLeftCorner(r, r) = B;
  H.row(r).head(r)      = b;
  return r;
}

// The same eigenvalue of a real map, whichever of a complex-conjugate pair each one is.
bool SameEigenvalue(Cplx a, Cplx b, double eps) { return std::abs(a - b) <= eps || std::abs(a - std::conj(b)) <= eps; }

} // namespace

PetscErrorCode ArnoldiOutermost(const LinearMap &apply, PetscInt n, const ArnoldiSettings &set, ArnoldiEstimate *out, const ArnoldiMonitor &monitor)
{
  PetscFunctionBeginUser;
  PetscCheck(n > 0 && set.maxSteps > 0 && set.checkEvery > 0 && set.basis >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE,
             "Arnoldi needs n, maxSteps, checkEvery > 0 and basis >= 0 (got %" PetscInt_FMT ", %" PetscInt_FMT ", %" PetscInt_FMT ", %" PetscInt_FMT ")", n, set.maxSteps, set.checkEvery, set.basis);
  const PetscInt m = std::min(set.basis > 0 ? set.basis : set.maxSteps, n), keep = std::max<PetscInt>(1, m / 2);
  PetscCheck(m >= std::min<PetscInt>(n, 4), PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Arnoldi basis %" PetscInt_FMT " is too small to restart: give at least 4", m);
  std::vector<double>                    V(static_cast<size_t>(n) * (m + 1));
  Eigen::MatrixXd                        H = Eigen::MatrixXd::Zero(m + 1, m);
  std::mt19937_64                        gen(20261224); // the same start on every rank
  std::uniform_real_distribution<double> uni(-1, 1);
  Eigen::Map<Eigen::VectorXd>            v0(V.data(), n);
  for (PetscInt i = 0; i < n; ++i) v0(i) = uni(gen);
  v0 /= v0.norm();
  *out = ArnoldiEstimate{};
  PetscInt confirmAt = -1, nextCheck = 0; // the step at which a converged pair is checked again; the next check
  Cplx     first;                         // that pair's value when it converged
  for (PetscInt j = 0, steps = 0; steps < set.maxSteps; ++j) {
    Eigen::Map<Eigen::VectorXd> w(V.data() + static_cast<size_t>(n) * (j + 1), n);
    PetscCall(apply(V.data() + static_cast<size_t>(n) * j, w.data()));
    ++steps;
    // Classical Gram-Schmidt twice: as orthogonal as the modified one repeated, and two matrix-vector
    // products per pass instead of 2 (j + 1) vector operations.
    Eigen::Map<const Eigen::MatrixXd> basis(V.data(), n, j + 1);
    for (int pass = 0; pass < 2; ++pass) {
      const Eigen::VectorXd c = basis.transpose() * w;
      w -= basis * c;
      H.col(j).head(j + 1) += c;
    }
    H(j + 1, j)          = w.norm();
    const bool invariant = H(j + 1, j) <= 1e-14 * H.col(j).norm();
    if (!invariant) w /= H(j + 1, j);
    const bool full = j + 1 == m && steps < set.maxSteps && !invariant;
    // The Ritz values cost O(k^3) for a basis of k: checks thin out to every tenth of the steps so far.
    if (!(invariant || full || steps == set.maxSteps || (steps >= nextCheck && steps % set.checkEvery == 0))) continue;
    nextCheck = steps + std::max(set.checkEvery, steps / 10);
    if (full) j = Restart(V, n, m, keep, H, out) - 1;
    else OutermostRitz(H, j + 1, out);
    out->steps = steps;
    if (monitor) PetscCall(monitor(*out));
    if (invariant) {
      out->confirmed = out->residual < set.tol;
      break;
    }
    const bool converged = out->residual < set.tol;
    if (confirmAt > 0 && (!converged || !SameEigenvalue(out->value, first, 100 * set.tol * std::max(1.0, std::abs(first))))) confirmAt = -1;
    if (confirmAt < 0 && converged) {
      confirmAt = 2 * steps;
      first     = out->value;
    } else if (confirmAt > 0 && steps >= confirmAt) {
      out->confirmed = true;
      break;
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace gfdmix
