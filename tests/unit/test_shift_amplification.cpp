// Does the shifting's field correction amplify anything? With the shift dr held fixed, the
// correction is a linear map A on the particle values, f -> f + (fit of f about i evaluated at
// dr_i). Applied every step, an eigenvalue |lambda| > 1 grows without any physics. This assembles A
// column by column on a jittered lattice (the particles within the support of the cloud's edge are
// not shifted, so their rows are identity) and measures its spectral radius for the quadratic and
// the cubic fit. Each rank builds the whole cloud on PETSC_COMM_SELF.
#include "test_clouds.hpp"
#include <gfdmix/gfd/polynomial_refit.hpp>
#include <gfdmix/gfd/stencil.hpp>
#include <gtest/gtest.h>
#include <Eigen/Eigenvalues>

using namespace gfdmix;

namespace {

double CorrectionRadius(int degree, double shiftOverH, bool randomDirection)
{
  const int          n = 20;
  const double       h = 1.0 / n;
  ParticleSet<2>     ps;
  Decomposition<2>   decomp;
  Halo<2>            halo;
  NeighborList       nl;
  test::AddLattice(ps, n, 0.2, 0, 1);
  EXPECT_EQ(test::Distribute(PETSC_COMM_SELF, ps, kKernelSupport * h, decomp, halo), 0);
  EXPECT_EQ(BuildNeighborList(ps, kKernelSupport * h, &nl), 0);
  const PetscInt      N = ps.numOwned();
  std::vector<double> dr(2 * N, 0.0), f(N), out(N);
  for (PetscInt i = 0; i < N; ++i) {
    const double depth = std::min(ps.x[i].minCoeff(), 1 - ps.x[i].maxCoeff());
    if (depth < kKernelSupport * h) continue;
    const double angle = randomDirection ? 2 * M_PI * test::Hash01(ps.gid[i], 7) : 0.3;
    dr[2 * i]          = shiftOverH * h * std::cos(angle);
    dr[2 * i + 1]      = shiftOverH * h * std::sin(angle);
  }
  Eigen::MatrixXd A(N, N);
  for (PetscInt j = 0; j < N; ++j) {
    std::fill(f.begin(), f.end(), 0.0);
    f[j] = 1;
    EXPECT_EQ(RefitShift(ps, nl, h, degree, f.data(), 1, dr.data(), out.data()), 0);
    for (PetscInt i = 0; i < N; ++i) A(i, j) = out[i];
  }
  (void)halo.destroy();
  return Eigen::EigenSolver<Eigen::MatrixXd>(A, false).eigenvalues().cwiseAbs().maxCoeff();
}

} // namespace

// Measured (n = 20, jitter 0.2): random directions, s = 0.02 / 0.1 h: quadratic 1.0125 / 1.058,
// cubic 1.033 / 1.158; one direction: quadratic 1.0012 / 1.0022, cubic 1.0044 / 1.018. Neither
// fit is a contraction (the projection and the viscous term have to damp what the correction
// amplifies), and the cubic amplifies two to eight times as much: the reason -shift_correction 3
// blows the Re = 1000 cavity up within a few time units (docs/cavity_results.md).
TEST(ShiftAmplification, CubicCorrectionAmplifiesMoreThanQuadratic)
{
  for (bool random : {true, false})
    for (double s : {0.02, 0.1}) {
      const double r2 = CorrectionRadius(2, s, random), r3 = CorrectionRadius(3, s, random);
      PetscPrintf(PETSC_COMM_WORLD, "%s shift %.2f h: spectral radius of the correction, quadratic %.6f, cubic %.6f\n", random ? "random" : "uniform", s, r2, r3);
      EXPECT_GT(r3 - 1, 2 * (r2 - 1)) << "shift " << s << " h, " << (random ? "random" : "uniform") << " directions";
    }
}
