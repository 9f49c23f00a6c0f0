// Three projections built from the same frozen pieces of the cavity step (method notes section 2b,
// issue point 9: the projection's spectral radius). gfdmix's projection is the paper's approximate
// one, P = I - G A^-1 D with A the eq. 13 Laplacian: consistent on disordered clouds, but A is not
// D G, and P has real eigenvalues slightly above 1 (+2e-3) next to the walls that do not shrink as
// the spacing does. The two exact alternatives measured here have rho(P) = 1 by construction:
//  - orthogonal: P = I - G (G^T G)^+ G^T, the pressure extended evenly to walls and dummies. Its
//    step P (I + dt T) is stable at every time step, but its divergence, -G^T, is consistent only
//    on a lattice: on a cloud jittered by 0.2 dx it changes a smooth solenoidal field by 50-60 %,
//    at every spacing;
//  - oblique with the projection's own divergence: P = I - G (D G)^+ D, idempotent and consistent,
//    but |P| reaches 30-100 (the checkerboard modes of D G) and its step grows on a jittered cloud
//    at dx = 0.05.
// So rho(P) <= 1 with consistency on disordered clouds needs a divergence and gradient that are
// adjoint and consistent at once (a summation-by-parts or mimetic pair), which gfdmix does not have.
#include <gfdmix/app/simulation.hpp>
#include <gtest/gtest.h>
#include <Eigen/Dense>
#include <Eigen/Eigenvalues>

using namespace gfdmix;

namespace {

struct Pieces {
  Eigen::MatrixXd A, G, D, P; // predictor, gradient, divergence; P: gfdmix's projection (if asked)
  Eigen::VectorXd solenoidal;  // psi = sin^2(pi x) sin^2(pi y) at the fluid particles, zero on the walls
};

Pieces Build(const std::string &options, double dt, bool withPaper)
{
  Pieces pc;
  EXPECT_EQ(PetscOptionsClear(nullptr), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, ("-scene cavity " + options).c_str()), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, "-output_dir test_constructions_output -t_end 100 -ppe_ksp_rtol 1e-12 -ppe_warm_start 0"), 0);
  Simulation<2> sim;
  EXPECT_EQ(sim.setUp(PETSC_COMM_WORLD), 0);
  std::vector<double> A, G, D, P;
  PetscInt            nu = 0, np = 0, n = 0;
  EXPECT_EQ(sim.frozenPieces(dt, &A, &G, &D, &nu, &np), 0);
  pc.A = Eigen::Map<Eigen::MatrixXd>(A.data(), nu, nu);
  pc.G = Eigen::Map<Eigen::MatrixXd>(G.data(), nu, np);
  pc.D = Eigen::Map<Eigen::MatrixXd>(D.data(), np, nu);
  if (withPaper) {
    EXPECT_EQ(sim.frozenStepOperator(dt, false, &P, &n), 0);
    pc.P = Eigen::Map<Eigen::MatrixXd>(P.data(), n, n);
  }
  const ParticleSet<2> &ps = sim.particles();
  pc.solenoidal.resize(nu);
  const double pi = M_PI;
  PetscInt     a  = 0;
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    if (!isFluid(ps.kind[i])) continue;
    const double sx = std::sin(pi * ps.x[i][0]), sy = std::sin(pi * ps.x[i][1]);
    pc.solenoidal[2 * a]     = 2 * pi * sx * sx * sy * std::cos(pi * ps.x[i][1]);
    pc.solenoidal[2 * a + 1] = -2 * pi * sy * sy * sx * std::cos(pi * ps.x[i][0]);
    ++a;
  }
  EXPECT_EQ(sim.destroy(), 0);
  return pc;
}

Eigen::MatrixXd Orthogonal(const Pieces &pc)
{
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(pc.G, Eigen::ComputeFullU);
  svd.setThreshold(1e-10);
  const Eigen::MatrixXd U = svd.matrixU().leftCols(svd.rank());
  return Eigen::MatrixXd::Identity(pc.G.rows(), pc.G.rows()) - U * U.transpose();
}

Eigen::MatrixXd Oblique(const Pieces &pc)
{
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(pc.D * pc.G);
  cod.setThreshold(1e-10);
  return Eigen::MatrixXd::Identity(pc.G.rows(), pc.G.rows()) - pc.G * cod.pseudoInverse() * pc.D;
}

double Rho(const Eigen::MatrixXd &m)
{
  Eigen::EigenSolver<Eigen::MatrixXd> es(m, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

// |P u - u| / |u| for the smooth solenoidal field, which meets the homogeneous wall conditions.
double SolenoidalChange(const Eigen::MatrixXd &P, const Pieces &pc) { return (P * pc.solenoidal - pc.solenoidal).norm() / pc.solenoidal.norm(); }

} // namespace

// Re = 100 and 1000, lattice and jittered cloud, CFL 0.2 down to 0.0125 (dx = 0.1, dt = 0.02 h/U
// ... 0.00125): rho(P) = 1 and the step never grows (the paper's step grows below about CFL 0.05:
// DISABLED_ProjectionSpectrumSmallStep in test_projection_spectrum.cpp).
TEST(ProjectionConstructions, OrthogonalIsStableAtEveryTimeStep)
{
  for (const char *cloud : {"", "-jitter 0.2"})
    for (const char *re : {"-re 100", "-re 1000"})
      for (double dt : {0.02, 0.005, 0.00125}) {
        const std::string opts = std::string("-dx 0.1 ") + re + " " + cloud;
        const Pieces      pc   = Build(opts, dt, false);
        const Eigen::MatrixXd P = Orthogonal(pc);
        const double rp = Rho(P), rs = Rho(P * pc.A);
        PetscPrintf(PETSC_COMM_WORLD, "[orthogonal, %s, dt %g] rho(P) - 1 = %.2e, rho(S) - 1 = %.3e\n", opts.c_str(), dt, rp - 1, rs - 1);
        EXPECT_LE(rp, 1 + 1e-12) << opts;
        EXPECT_LE(rs, 1 + 1e-9) << opts << " dt " << dt;
      }
}

// The price: on the lattice the orthogonal projection converges (3.8e-2 -> 7.6e-3 from dx = 0.1 to
// 0.05), on the jittered cloud it removes half of a solenoidal field at both spacings, where
// gfdmix's projection converges (2.0e-2 -> 8.0e-3).
TEST(ProjectionConstructions, OrthogonalIsInconsistentOnADisorderedCloud)
{
  double lattice[2], jittered[2], paper[2];
  for (int k = 0; k < 2; ++k) {
    const std::string dx = k == 0 ? "-dx 0.1 -re 1000" : "-dx 0.05 -re 1000";
    const Pieces      pl = Build(dx, 0.01, false);
    lattice[k]           = SolenoidalChange(Orthogonal(pl), pl);
    const Pieces pj      = Build(dx + " -jitter 0.2", 0.01, true);
    jittered[k]          = SolenoidalChange(Orthogonal(pj), pj);
    paper[k]             = SolenoidalChange(pj.P, pj);
    PetscPrintf(PETSC_COMM_WORLD, "[%s] |Pu - u|/|u|: orthogonal %.3e (lattice), %.3e (jittered); gfdmix %.3e (jittered)\n", dx.c_str(), lattice[k], jittered[k], paper[k]);
  }
  EXPECT_LT(lattice[1], lattice[0] / 4); // second order or better
  EXPECT_GT(jittered[0], 0.3);
  EXPECT_GT(jittered[1], 0.3);           // no convergence
  EXPECT_LT(paper[1], paper[0] / 2);
  EXPECT_LT(paper[1], 1e-2);
}

// The oblique projection with the projection's own divergence is a projection (P^2 = P, rho = 1),
// and its step is stable at dx = 0.1 ...
TEST(ProjectionConstructions, ExactObliqueIsIdempotent)
{
  for (const char *cloud : {"", "-jitter 0.2"}) {
    const std::string     opts = std::string("-dx 0.1 -re 1000 ") + cloud;
    const Pieces          pc   = Build(opts, 0.02, false);
    const Eigen::MatrixXd P    = Oblique(pc);
    const double          rs   = Rho(P * pc.A);
    PetscPrintf(PETSC_COMM_WORLD, "[oblique, %s] rho(P) - 1 = %.2e, |P^2 - P| / |P| = %.2e, rho(S) - 1 = %.3e, |P|_2 = %.1f\n", opts.c_str(), Rho(P) - 1,
                (P * P - P).norm() / P.norm(), rs - 1, Eigen::JacobiSVD<Eigen::MatrixXd>(P).singularValues()[0]);
    EXPECT_LE(Rho(P), 1 + 1e-12);
    EXPECT_LT((P * P - P).norm(), 1e-9 * P.norm());
    EXPECT_LE(rs, 1 + 1e-9);
  }
}

// ... but not at dx = 0.05 on the jittered cloud: rho(S) - 1 = +3.8e-3 at dt = 0.02 (CFL 0.4),
// +9.4e-4 at 0.005. Run with --gtest_also_run_disabled_tests.
TEST(DISABLED_ProjectionConstructions, ExactObliqueStepJitteredCloud)
{
  for (double dt : {0.02, 0.005}) {
    const Pieces pc = Build("-dx 0.05 -re 1000 -jitter 0.2", dt, false);
    const double rs = Rho(Oblique(pc) * pc.A);
    PetscPrintf(PETSC_COMM_WORLD, "[oblique, dx 0.05, jittered, dt %g] rho(S) - 1 = %.3e\n", dt, rs - 1);
    EXPECT_LE(rs, 1 + 1e-9);
  }
}

// gfdmix's projection: its largest eigenvalue is real, about 1 + 2e-3, on the lattice at dx = 0.1
// and at dx = 0.05 alike, so it is not a truncation error that refinement removes; viscosity
// damps it at CFL 0.2 (test_projection_spectrum.cpp), not at small time steps.
TEST(ProjectionConstructions, ApproximateProjectionGrowthDoesNotShrinkWithSpacing)
{
  double growth[2];
  for (int k = 0; k < 2; ++k) {
    const Pieces pc = Build(k == 0 ? "-dx 0.1 -re 1000" : "-dx 0.05 -re 1000", 0.01, true);
    Eigen::EigenSolver<Eigen::MatrixXd> es(pc.P, false);
    const Eigen::VectorXcd ev = es.eigenvalues();
    Eigen::Index           top;
    ev.cwiseAbs().maxCoeff(&top);
    growth[k] = std::abs(ev[top]) - 1;
    PetscPrintf(PETSC_COMM_WORLD, "[gfdmix projection, lattice, %s] largest eigenvalue %.6f %+.1e i\n", k == 0 ? "dx 0.1" : "dx 0.05", ev[top].real(), ev[top].imag());
    EXPECT_LT(std::abs(ev[top].imag()), 1e-10);
    EXPECT_GT(growth[k], 1e-3);
  }
  EXPECT_GT(growth[1], 0.5 * growth[0]);
}
