// The Arnoldi probe of -frozen_spectrum: on matrices whose outermost eigenvalue is known, and on the
// frozen cavity step against the dense operator's eigenvalues (test_projection_spectrum).
#include <gfdmix/app/simulation.hpp>
#include <gfdmix/core/arnoldi.hpp>
#include <gtest/gtest.h>
#include "test_spectral_radius.hpp"
#include <Eigen/QR>
#include <random>

using namespace gfdmix;

namespace {

// A non-normal upper-bidiagonal matrix (its eigenvalues are its diagonal) with one real outlier and
// a rotation block carrying a complex pair of modulus `pair`. The bulk's pseudospectrum stays
// inside |z| = 0.9 (diagonal within 0.6, coupling 0.3), so round-off cannot move it past either.
std::vector<double> Triangular(PetscInt n, double outlier, double pair)
{
  std::vector<double> a(static_cast<size_t>(n) * n, 0.0); // row-major
  for (PetscInt i = 0; i < n; ++i) {
    a[i * n + i] = 0.6 * std::cos(0.37 * i);
    if (i + 1 < n) a[i * n + i + 1] = 0.3;
  }
  a[0]                            = outlier;
  const double c                  = pair * std::cos(0.3), s = pair * std::sin(0.3);
  const PetscInt k                = n / 2;
  a[k * n + k]                    = c;
  a[k * n + k + 1]                = -s;
  a[(k + 1) * n + k]              = s;
  a[(k + 1) * n + k + 1]          = c;
  return a;
}

ArnoldiEstimate Outermost(const std::vector<double> &a, PetscInt n, PetscInt steps, double tol = 1e-11, PetscInt basis = 0)
{
  ArnoldiEstimate est;
  LinearMap       apply = [&](const double *x, double *y) {
    for (PetscInt i = 0; i < n; ++i) {
      y[i] = 0;
      for (PetscInt j = 0; j < n; ++j) y[i] += a[i * n + j] * x[j];
    }
    return PETSC_SUCCESS;
  };
  EXPECT_EQ(ArnoldiOutermost(apply, n, ArnoldiSettings{steps, 5, basis, tol}, &est), 0);
  return est;
}

} // namespace

TEST(Arnoldi, FindsARealOutlierOfANonNormalMatrix)
{
  const ArnoldiEstimate e = Outermost(Triangular(300, 1.05, 0.5), 300, 300);
  EXPECT_NEAR(e.value.real(), 1.05, 1e-9);
  EXPECT_NEAR(e.value.imag(), 0.0, 1e-9);
  EXPECT_LT(e.residual, 1e-11);
  EXPECT_TRUE(e.confirmed);
  EXPECT_LT(e.steps, 300); // confirmed before the Krylov space filled the whole space
}

TEST(Arnoldi, FindsAComplexPair)
{
  const ArnoldiEstimate e = Outermost(Triangular(300, 0.5, 1.02), 300, 300);
  EXPECT_NEAR(std::abs(e.value), 1.02, 1e-9);
  EXPECT_NEAR(std::abs(std::arg(e.value)), 0.3, 1e-9);
}

// The shape of a frozen step's spectrum: an arc of slow modes just inside the unit circle (200
// complex pairs, moduli in [0.9873, 0.9993], arguments within 0.3) hidden by a random orthogonal
// change of basis. A Krylov space resolves some pairs of the arc's edge long before the one of
// largest modulus (0.9993 at argument 0.05); the estimate must be that one, not the first pair that
// converges. (Stopping at the first pair converged to 1e-8 gives 0.99906, at step 175.)
void CheckArc(PetscInt basis, PetscInt maxSteps)
{
  const int                              pairs = 200, n = 2 * pairs;
  std::mt19937_64                        gen(7);
  std::uniform_real_distribution<double> uni(0, 1);
  Eigen::MatrixXd                        B = Eigen::MatrixXd::Zero(n, n), R(n, n);
  for (int k = 0; k < pairs; ++k) {
    const double r = k == 0 ? 0.9993 : 0.9993 - 0.012 * uni(gen), phi = k == 0 ? 0.05 : 0.3 * (2 * uni(gen) - 1);
    B(2 * k, 2 * k) = B(2 * k + 1, 2 * k + 1) = r * std::cos(phi);
    B(2 * k, 2 * k + 1)                       = -r * std::sin(phi);
    B(2 * k + 1, 2 * k)                       = r * std::sin(phi);
  }
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) R(i, j) = 2 * uni(gen) - 1;
  const Eigen::MatrixXd Q = Eigen::HouseholderQR<Eigen::MatrixXd>(R).householderQ();
  const Eigen::MatrixXd A = Q * B * Q.transpose();
  std::vector<double>   a(static_cast<size_t>(n) * n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) a[static_cast<size_t>(i) * n + j] = A(i, j);
  const ArnoldiEstimate e = Outermost(a, n, maxSteps, 1e-8, basis); // the -frozen_spectrum_tol default
  PetscPrintf(PETSC_COMM_WORLD, "[arc, basis %d] |lambda| = %.10f, arg %.8f, residual %.1e, %d steps\n", (int)basis, std::abs(e.value), std::arg(e.value), e.residual, (int)e.steps);
  EXPECT_TRUE(e.confirmed);
  EXPECT_NEAR(std::abs(e.value), 0.9993, 1e-9);
  EXPECT_NEAR(std::abs(std::arg(e.value)), 0.05, 1e-7);
}

TEST(Arnoldi, DoesNotStopAtThePairThatConvergesFirst) { CheckArc(0, 400); }
TEST(Arnoldi, RestartedDoesNotStopAtThePairThatConvergesFirst) { CheckArc(100, 20000); }

TEST(Arnoldi, RestartedFindsARealOutlierAndAComplexPair)
{
  const ArnoldiEstimate e = Outermost(Triangular(300, 1.05, 0.5), 300, 5000, 1e-11, 30);
  EXPECT_NEAR(e.value.real(), 1.05, 1e-9);
  EXPECT_NEAR(e.value.imag(), 0.0, 1e-9);
  EXPECT_TRUE(e.confirmed);
  const ArnoldiEstimate f = Outermost(Triangular(300, 0.5, 1.02), 300, 5000, 1e-11, 30);
  EXPECT_NEAR(std::abs(f.value), 1.02, 1e-9);
  EXPECT_NEAR(std::abs(std::arg(f.value)), 0.3, 1e-9);
  EXPECT_TRUE(f.confirmed);
}

// The frozen remeshed step with the wall's momentum balance at Re = 1000 (ProjectionSpectrum.
// WallBalanceRemeshedStepRe1000): a contraction with the default clip, growing with the clip 1
// (rho - 1 = -2.3e-3 and +0.14, dense). Arnoldi must give the dense operator's spectral radius.
void CheckAgainstDense(const char *clip, PetscInt basis)
{
  std::string o = std::string("-scene cavity -dx 0.1 -re 1000 -eulerian -eulerian_convection remesh -remesh_limit 0 -dummy_tangential_curvature_source pressure -projection_filter 0"
                              " -ppe_divergence_relaxation_cfl 0.2 -output_dir test_frozen_spectrum_output -t_end 100 -ppe_ksp_rtol 1e-12 -ppe_warm_start 0 -dummy_tangential_curvature_clip ") + clip;
  ASSERT_EQ(PetscOptionsClear(nullptr), 0);
  ASSERT_EQ(PetscOptionsInsertString(nullptr, o.c_str()), 0);
  Simulation<2> sim;
  ASSERT_EQ(sim.setUp(PETSC_COMM_WORLD), 0);
  for (int s = 0; s < 150; ++s) ASSERT_EQ(sim.step(), 0);
  const PetscReal dt = 0.02;
  for (bool terms : {false, true}) {
    std::vector<double> m;
    PetscInt            n = 0;
    ASSERT_EQ(sim.frozenStepOperator(dt, terms, &m, &n), 0);
    const double    dense = SpectralRadius(m, n);
    PetscInt        nk    = 0;
    ArnoldiEstimate est;
    ASSERT_EQ(sim.frozenStepBegin(dt, terms, &nk), 0);
    ASSERT_EQ(nk, n);
    ASSERT_EQ(ArnoldiOutermost([&](const double *x, double *y) { return sim.frozenStepApply(x, y); }, n, ArnoldiSettings{basis ? 4000 : 400, 10, basis, 1e-9}, &est), 0);
    ASSERT_EQ(sim.frozenStepEnd(), 0);
    PetscPrintf(PETSC_COMM_WORLD, "[clip %s, basis %d, %s] dense rho - 1 = %.6e, Arnoldi |lambda| - 1 = %.6e (residual %.1e, %d steps of %d)\n", clip, (int)basis, terms ? "S" : "P", dense - 1, std::abs(est.value) - 1, est.residual,
                (int)est.steps, (int)n);
    EXPECT_TRUE(est.confirmed) << o;
    EXPECT_NEAR(std::abs(est.value), dense, 1e-8) << o;
    if (!basis) {
      EXPECT_LT(est.steps, n / 2) << o; // the point of it: far fewer projections than the dense operator
    }
  }
  ASSERT_EQ(sim.destroy(), 0);
}

TEST(FrozenSpectrum, ArnoldiMatchesTheDenseOperatorContracting) { CheckAgainstDense("0.5", 0); }
TEST(FrozenSpectrum, ArnoldiMatchesTheDenseOperatorGrowing) { CheckAgainstDense("1", 0); }
// With a basis of 100 of the 688 unknowns: memory n 100 and restarts, the same eigenvalues.
TEST(FrozenSpectrum, RestartedArnoldiMatchesTheDenseOperator) { CheckAgainstDense("0.5", 100); }
