// Three projections built from the same frozen pieces of the cavity step (method notes section 2b,
// the stability requirement: the projection's spectral radius). gfdmix's projection is the paper's
// approximate one, P = I - G A^-1 D with A the eq. 13 Laplacian: consistent on disordered clouds,
// but A is not D G, and P has real eigenvalues slightly above 1 (+2e-3) next to the walls that do
// not shrink as the spacing does (all measured with -projection_filter 0: the default filter after
// the projection removes that growth, test_projection_spectrum.cpp). The alternatives measured here
// have rho(P) = 1 by construction:
//  - orthogonal: P = I - G (G^T G)^+ G^T, the pressure extended evenly to walls and dummies. Its
//    step P (I + dt T) is stable at every time step, but its divergence, -G^T, is consistent only
//    on a lattice: on a cloud jittered by 0.2 dx it changes a smooth solenoidal field by 50-60 %,
//    at every spacing;
//  - oblique with the projection's own divergence: P = I - G (D G)^+ D, idempotent and consistent,
//    but |P| reaches 30-100 (the checkerboard modes of D G) and its step grows on a jittered cloud
//    at dx = 0.05.
//  - symmetric: P = I - G K^-1 G^T with K the nearest-neighbour Laplacian (-projection symmetric):
//    eigenvalues in [0, 1], more consistent than either on the lattice, bounded but not converging
//    on the jittered cloud.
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
  Eigen::VectorXd x, y;        // fluid positions, in the order of the pieces
  Eigen::VectorXd state;       // the fluid velocities when the pieces were taken
};

// steps: time steps taken before the pieces (a flow to measure projections on).
Pieces Build(const std::string &options, double dt, bool withPaper, PetscInt steps = 0)
{
  Pieces pc;
  EXPECT_EQ(PetscOptionsClear(nullptr), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, ("-scene cavity -projection_filter 0 " + options).c_str()), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, "-output_dir test_constructions_output -t_end 100 -ppe_ksp_rtol 1e-12 -ppe_warm_start 0"), 0);
  Simulation<2> sim;
  EXPECT_EQ(sim.setUp(PETSC_COMM_WORLD), 0);
  for (PetscInt k = 0; k < steps; ++k) EXPECT_EQ(sim.step(), 0);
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
  pc.state.resize(nu);
  pc.x.resize(np);
  pc.y.resize(np);
  const double *vel = ps.data(ps.fieldIndex("velocity"));
  const double pi = M_PI;
  PetscInt     a  = 0;
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    if (!isFluid(ps.kind[i])) continue;
    pc.x[a] = ps.x[i][0];
    pc.y[a] = ps.x[i][1];
    const double sx = std::sin(pi * ps.x[i][0]), sy = std::sin(pi * ps.x[i][1]);
    pc.solenoidal[2 * a]     = 2 * pi * sx * sx * sy * std::cos(pi * ps.x[i][1]);
    pc.solenoidal[2 * a + 1] = -2 * pi * sy * sy * sx * std::cos(pi * ps.x[i][0]);
    pc.state[2 * a]          = vel[2 * i];
    pc.state[2 * a + 1]      = vel[2 * i + 1];
    ++a;
  }
  EXPECT_EQ(sim.destroy(), 0);
  return pc;
}

Eigen::MatrixXd Orthogonal(const Pieces &pc)
{
  Eigen::BDCSVD<Eigen::MatrixXd> svd(pc.G, Eigen::ComputeThinU); // 10x faster than JacobiSVD here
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

// The symmetric approximate projection I - G K^-1 G^T with K the nearest-neighbour Laplacian of the
// fluid pressures (pairs closer than 1.3 dx, weight 1 / r^2), built here from the positions alone.
Eigen::MatrixXd Symmetric(const Pieces &pc, double dx)
{
  const Eigen::Index np = pc.G.cols();
  Eigen::MatrixXd    K  = Eigen::MatrixXd::Constant(np, np, 1.0 / np); // the constant pressure
  for (Eigen::Index i = 0; i < np; ++i)
    for (Eigen::Index j = 0; j < np; ++j) {
      const double r2 = std::pow(pc.x[i] - pc.x[j], 2) + std::pow(pc.y[i] - pc.y[j], 2);
      if (i == j || r2 >= std::pow(1.3 * dx, 2)) continue;
      K(i, j) -= 1 / r2;
      K(i, i) += 1 / r2;
    }
  return Eigen::MatrixXd::Identity(pc.G.rows(), pc.G.rows()) - pc.G * K.ldlt().solve(pc.G.transpose());
}

double Rho(const Eigen::MatrixXd &m)
{
  Eigen::EigenSolver<Eigen::MatrixXd> es(m, false);
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

// |P u - u| / |u| for the smooth solenoidal field, which meets the homogeneous wall conditions.
double SolenoidalChange(const Eigen::MatrixXd &P, const Pieces &pc) { return (P * pc.solenoidal - pc.solenoidal).norm() / pc.solenoidal.norm(); }


// |P u - u| / |u| of the orthogonal projection, applied without forming P.
double OrthogonalChange(const Pieces &pc)
{
  const Eigen::Index np = pc.G.cols();
  Eigen::MatrixXd    N  = pc.G.transpose() * pc.G;
  N += Eigen::MatrixXd::Constant(np, np, 1.0 / np); // the constant pressure, the one null mode
  const Eigen::VectorXd p = N.ldlt().solve(pc.G.transpose() * pc.solenoidal);
  return (pc.G * p).norm() / pc.solenoidal.norm();
}

// The same for gfdmix's projection, one PPE solve (walls at rest).
double ApproximateChange(const std::string &options)
{
  EXPECT_EQ(PetscOptionsClear(nullptr), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, ("-scene cavity -projection_filter 0 " + options).c_str()), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, "-output_dir test_constructions_output -t_end 100 -ppe_ksp_rtol 1e-12 -ppe_warm_start 0"), 0);
  Simulation<2> sim;
  EXPECT_EQ(sim.setUp(PETSC_COMM_WORLD), 0);
  const double pi    = M_PI;
  auto         field = [pi](const Point<2> &x) {
    const double sx = std::sin(pi * x[0]), sy = std::sin(pi * x[1]);
    return Point<2>(2 * pi * sx * sx * sy * std::cos(pi * x[1]), -2 * pi * sy * sy * sx * std::cos(pi * x[0]));
  };
  std::vector<double> ch;
  EXPECT_EQ(sim.projectionChange(field, 0.01, &ch, true), 0);
  double dch = 0, du = 0;
  for (size_t k = 0; k < ch.size(); k += 3) {
    dch += ch[k + 2] * ch[k + 2];
    du += field(Point<2>(ch[k], ch[k + 1])).squaredNorm();
  }
  EXPECT_EQ(sim.destroy(), 0);
  return std::sqrt(dch / du);
}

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

// Where it grows: the eigenvector of the largest eigenvalue is a wall-normal velocity that alternates
// from particle to particle along the walls, in the first fluid row (the eigenvalues next below
// it, 1.0018, 1.0014, ..., are the same pattern with other envelopes). Its share of the
// eigenvector's energy in the first row's wall-normal components is measured 0.82.
TEST(ProjectionConstructions, ApproximateProjectionGrowsOnAlternatingWallNormalModes)
{
  const double dx = 0.1;
  const Pieces pc = Build("-dx 0.1 -re 1000", 0.01, true);
  Eigen::EigenSolver<Eigen::MatrixXd> es(pc.P, true);
  Eigen::Index                        top;
  es.eigenvalues().cwiseAbs().maxCoeff(&top);
  Eigen::VectorXd v = es.eigenvectors().col(top).real();
  v /= v.norm();
  double normalRow = 0, alternating = 0, pairs = 0;
  for (Eigen::Index a = 0; a < pc.x.size(); ++a) {
    const bool left = pc.x[a] < dx, right = pc.x[a] > 1 - dx, bottom = pc.y[a] < dx, top_ = pc.y[a] > 1 - dx;
    if (left || right) normalRow += v[2 * a] * v[2 * a];
    if (bottom || top_) normalRow += v[2 * a + 1] * v[2 * a + 1];
    if (!(left || right) || bottom || top_) continue;
    for (Eigen::Index b = 0; b < pc.x.size(); ++b) // the next particle up the same wall
      if (std::abs(pc.x[b] - pc.x[a]) < 1e-9 && std::abs(pc.y[b] - pc.y[a] - dx) < 1e-9 && pc.y[b] < 1 - dx) {
        pairs += 1;
        alternating += v[2 * a] * v[2 * b] < 0;
      }
  }
  PetscPrintf(PETSC_COMM_WORLD, "[gfdmix projection, lattice dx 0.1] top eigenvalue %.6f: first-row wall-normal energy %.3f, sign changes along the side walls %.0f of %.0f\n",
              es.eigenvalues()[top].real(), normalRow, alternating, pairs);
  EXPECT_GT(normalRow, 0.75);
  EXPECT_EQ(alternating, pairs);
}

// A pair adjoint in a local inner product: G = -M^-1 D^T with one 2x2 block M_i per particle,
// chosen so that G is exact for linear pressures (M_i = -sum_j D_ji^T x_j^T). Such an M would make
// P = I - G (D G)^+ D an M-orthogonal projection that is also consistent. It is not positive next
// to the walls: the symmetric parts' eigenvalues span -3.1 ... 1.4 on the lattice and -3.7 ... 4.5
// on the jittered cloud (dx = 0.1).
TEST(ProjectionConstructions, NoLocalInnerProductMakesTheDivergenceSelfAdjoint)
{
  for (const char *cloud : {"", "-jitter 0.2"}) {
    const Pieces pc = Build(std::string("-dx 0.1 -re 1000 ") + cloud, 0.02, false);
    const Eigen::Index np = pc.D.rows();
    Eigen::MatrixXd xy(np, 2);
    double lo = 1e30, hi = -1e30;
    for (Eigen::Index i = 0; i < np; ++i) {
      xy(i, 0) = pc.x[i];
      xy(i, 1) = pc.y[i];
    }
    const Eigen::MatrixXd C = pc.D.transpose() * xy; // (2 np) x 2: rows 2i, 2i+1 are -M_i
    for (Eigen::Index i = 0; i < np; ++i) {
      const Eigen::Matrix2d M  = -C.block<2, 2>(2 * i, 0);
      const Eigen::Matrix2d Ms = 0.5 * (M + M.transpose());
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(Ms);
      lo = std::min(lo, es.eigenvalues()[0]);
      hi = std::max(hi, es.eigenvalues()[1]);
    }
    PetscPrintf(PETSC_COMM_WORLD, "[local inner product, dx 0.1 %s] eigenvalues of M from %.3f to %.3f\n", cloud, lo, hi);
    EXPECT_LT(lo, 0);
  }
}

// On the lattice the orthogonal projection is the more consistent one: |P u - u| / |u| falls from
// 3.8e-2 to 1.4e-3 from dx = 0.1 to 0.025 (order 2.4), gfdmix's from 1.8e-2 to 2.6e-3 (order 1.4).
// With rho(P) = 1 and a step that decays at every time step, that made it the candidate for fixed
// particles on a lattice: -projection orthogonal (with -eulerian; at Re = 1000 the cavity's vortex
// does not form with it, docs/cavity_results.md).
TEST(ProjectionConstructions, OrthogonalIsSecondOrderOnTheLattice)
{
  const char *dx[3] = {"-dx 0.1 -re 1000", "-dx 0.05 -re 1000", "-dx 0.025 -re 1000"};
  double      orth[3], approx[3];
  for (int k = 0; k < 3; ++k) {
    orth[k]   = OrthogonalChange(Build(dx[k], 0.01, false));
    approx[k] = ApproximateChange(dx[k]);
    PetscPrintf(PETSC_COMM_WORLD, "[%s, lattice] |Pu - u|/|u|: orthogonal %.3e, gfdmix %.3e\n", dx[k], orth[k], approx[k]);
  }
  const double orderOrth = std::log2(orth[1] / orth[2]), orderApprox = std::log2(approx[1] / approx[2]);
  PetscPrintf(PETSC_COMM_WORLD, "observed order from dx = 0.05 to 0.025: orthogonal %.2f, gfdmix %.2f\n", orderOrth, orderApprox);
  EXPECT_GT(orderOrth, 2.0);
  EXPECT_LT(orth[2], approx[2]);
  EXPECT_GT(orderApprox, 0.8);
}

// The solver's -projection orthogonal (matrices X, G_e, N and a CG solve, src/solver/
// orthogonal_projection.cpp), probed like the approximate one, is the dense construction above.
TEST(ProjectionConstructions, SolverOrthogonalProjectionIsTheDenseOne)
{
  for (const char *cloud : {"", "-jitter 0.2"}) {
    const Pieces pc = Build(std::string("-dx 0.1 -re 1000 -eulerian -eulerian_convection remesh -projection orthogonal ") + cloud, 0.01, true);
    const double diff = (pc.P - Orthogonal(pc)).cwiseAbs().maxCoeff();
    PetscPrintf(PETSC_COMM_WORLD, "[solver's orthogonal projection %s] max |P_solver - P_dense| = %.2e\n", cloud, diff);
    EXPECT_LT(diff, 1e-8);
  }
}

// -projection symmetric: the pair (G, -G^T) with a compact Laplacian K instead of G^T G, the
// particle form of the cell-centred approximate projection (Almgren, Bell & Szymczak 1996). The
// solver's equals the dense construction; P is symmetric with eigenvalues in [0, 1] (measured
// 0.04 ... 1 at dx = 0.1), so its step does not grow at any time step (dt down to CFL 0.0125 here).
// Consistency: on the lattice 5.1e-3 -> 1.4e-3 from dx = 0.1 to 0.05 (better than either projection
// above); on the jittered cloud 3.6e-2 and 4.1e-2, bounded where the orthogonal one removes half of
// the field, but not converging: -G^T is no divergence there.
TEST(ProjectionConstructions, SymmetricProjection)
{
  double lattice[2], jittered[2];
  for (int k = 0; k < 2; ++k) {
    const double dx = k == 0 ? 0.1 : 0.05;
    for (const char *cloud : {"", "-jitter 0.2"}) {
      const std::string opts = "-dx " + std::to_string(dx) + " -re 1000 -eulerian -eulerian_convection remesh -remesh_limit 0 -projection symmetric " + cloud;
      const Pieces      pc   = Build(opts, 0.2 * dx, k == 0);
      const Eigen::MatrixXd P = Symmetric(pc, dx);
      (*cloud ? jittered : lattice)[k] = SolenoidalChange(P, pc);
      if (k > 0) continue;
      const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (P + P.transpose())).eigenvalues();
      const double          diff = (pc.P - P).cwiseAbs().maxCoeff();
      PetscPrintf(PETSC_COMM_WORLD, "[symmetric, %s] max |P_solver - P_dense| = %.2e, |P - P^T| = %.1e, eigenvalues %.3f ... %.15f\n", opts.c_str(), diff,
                  (P - P.transpose()).cwiseAbs().maxCoeff(), ev.minCoeff(), ev.maxCoeff());
      EXPECT_LT(diff, 1e-8);
      EXPECT_LT((P - P.transpose()).cwiseAbs().maxCoeff(), 1e-10);
      EXPECT_GT(ev.minCoeff(), -1e-12);
      EXPECT_LT(ev.maxCoeff(), 1 + 1e-12);
      for (double dt : {0.02, 0.00125}) {
        const double rs = Rho(P * Build(opts, dt, false).A);
        PetscPrintf(PETSC_COMM_WORLD, "[symmetric, %s, dt %g] rho(S) - 1 = %.3e\n", opts.c_str(), dt, rs - 1);
        EXPECT_LE(rs, 1 + 1e-9);
      }
    }
  }
  PetscPrintf(PETSC_COMM_WORLD, "[symmetric] |Pu - u|/|u|: lattice %.3e -> %.3e, jittered %.3e -> %.3e (dx 0.1 -> 0.05)\n", lattice[0], lattice[1], jittered[0], jittered[1]);
  EXPECT_LT(lattice[1], lattice[0] / 2.5);
  EXPECT_LT(jittered[1], 0.1);
  EXPECT_GT(jittered[1], 0.5 * jittered[0]); // no convergence on the disordered cloud
}

// The classical adjoint pair on the lattice, for comparison: second-order summation-by-parts
// differences on the nodes {0, 1/2, 3/2, ..., n - 1/2, n} dx in each direction (norm H: trapezoid
// weights, one-sided at the ends), whose wall nodes (the feet of the fluid columns; not gfdmix
// particles) carry the wall velocity, and the five-point Laplacian with the same cell widths as K.
struct Sbp {
  Eigen::MatrixXd G, Div, K; // fluid velocities from node pressures; node divergence of fluid velocities
  Eigen::VectorXd Hu;        // the norm's weight of each fluid velocity component
};

Sbp LatticeSbp(const Pieces &pc)
{
  const int nf = static_cast<int>(pc.x.size()), n = static_cast<int>(std::lround(std::sqrt(nf))), m = n + 2, N = m * m;
  const double dx = 1.0 / n;
  std::vector<double> z(m), h(m);
  for (int k = 0; k < m; ++k) z[k] = k == 0 ? 0 : (k == m - 1 ? 1 : (k - 0.5) * dx);
  for (int k = 0; k < m; ++k) h[k] = 0.5 * (z[std::min(k + 1, m - 1)] - z[std::max(k - 1, 0)]);
  Eigen::MatrixXd D1 = Eigen::MatrixXd::Zero(m, m); // H^-1 Q, Q + Q^T = diag(-1, 0, ..., 0, 1)
  for (int k = 0; k < m; ++k) {
    if (k + 1 < m) D1(k, k + 1) += 0.5 / h[k];
    if (k > 0) D1(k, k - 1) -= 0.5 / h[k];
    if (k == 0 || k == m - 1) D1(k, k) += (k == 0 ? -0.5 : 0.5) / h[k];
  }
  std::vector<int> fluid(static_cast<size_t>(m) * m, -1); // node (kx, ky) -> fluid index
  for (int a = 0; a < nf; ++a) fluid[static_cast<size_t>(std::lround(pc.x[a] / dx + 0.5)) * m + std::lround(pc.y[a] / dx + 0.5)] = a;
  Sbp s;
  s.G   = Eigen::MatrixXd::Zero(2 * nf, N);
  s.Div = Eigen::MatrixXd::Zero(N, 2 * nf);
  s.K   = Eigen::MatrixXd::Constant(N, N, 1e-3 / N); // the constant pressure
  s.Hu.resize(2 * nf);
  for (int kx = 0; kx < m; ++kx)
    for (int ky = 0; ky < m; ++ky) {
      const int a = fluid[kx * m + ky];
      if (a >= 0) s.Hu[2 * a] = s.Hu[2 * a + 1] = h[kx] * h[ky];
      for (int l = 0; l < m; ++l) {
        if (a >= 0) {
          s.G(2 * a, l * m + ky) += D1(kx, l);
          s.G(2 * a + 1, kx * m + l) += D1(ky, l);
        }
        if (fluid[l * m + ky] >= 0) s.Div(kx * m + ky, 2 * fluid[l * m + ky]) += D1(kx, l);
        if (fluid[kx * m + l] >= 0) s.Div(kx * m + ky, 2 * fluid[kx * m + l] + 1) += D1(ky, l);
      }
      for (int e = 0; e < 2; ++e) { // the edges to (kx + 1, ky) and (kx, ky + 1)
        const int b = e == 0 ? (kx + 1) * m + ky : kx * m + ky + 1;
        if ((e == 0 ? kx : ky) + 1 >= m) continue;
        const double w = e == 0 ? h[ky] / (z[kx + 1] - z[kx]) : h[kx] / (z[ky + 1] - z[ky]);
        s.K(kx * m + ky, kx * m + ky) += w;
        s.K(b, b) += w;
        s.K(kx * m + ky, b) -= w;
        s.K(b, kx * m + ky) -= w;
      }
    }
  return s;
}

// The pair is adjoint (div = -H^-1 G^T H to round-off) and its symmetric projection has
// eigenvalues in [0, 1] in the H inner product; its change of the solenoidal field is 2.8e-2 and
// 8.5e-3 at dx = 0.1 and 0.05 (the GFD-based symmetric projection's: 5.1e-3 and 1.4e-3).
TEST(ProjectionConstructions, LatticeSummationByPartsPair)
{
  double change[2];
  for (int k = 0; k < 2; ++k) {
    const Pieces          pc = Build(k == 0 ? "-dx 0.1 -re 1000" : "-dx 0.05 -re 1000", 0.01, false);
    const Sbp             s  = LatticeSbp(pc);
    const Eigen::MatrixXd Ht = s.G.transpose() * s.Hu.asDiagonal(); // G^T H
    const Eigen::MatrixXd P  = Eigen::MatrixXd::Identity(s.G.rows(), s.G.rows()) - s.G * s.K.ldlt().solve(Ht);
    const Eigen::MatrixXd Sh = s.Hu.cwiseSqrt().asDiagonal() * P * s.Hu.cwiseSqrt().cwiseInverse().asDiagonal();
    const Eigen::VectorXd ev = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(0.5 * (Sh + Sh.transpose())).eigenvalues();
    // adjointness: G^T H_u = -H_n Div with H_n diagonal (the nodes' weights): read each H_n from the
    // row's largest entry, then check every entry
    Eigen::VectorXd hn(s.Div.rows());
    for (Eigen::Index r = 0; r < s.Div.rows(); ++r) {
      Eigen::Index c;
      hn[r] = s.Div.row(r).cwiseAbs().maxCoeff(&c) > 0 ? -Ht(r, c) / s.Div(r, c) : 0; // the corners see no fluid velocity
    }
    const double adj = (Ht + hn.asDiagonal() * s.Div).cwiseAbs().maxCoeff() / Ht.cwiseAbs().maxCoeff();
    const Eigen::VectorXd d = P * pc.solenoidal - pc.solenoidal;
    change[k] = std::sqrt(d.dot(s.Hu.asDiagonal() * d) / pc.solenoidal.dot(s.Hu.asDiagonal() * pc.solenoidal));
    PetscPrintf(PETSC_COMM_WORLD, "[lattice SBP pair, dx %s] |G^T H + H div| / |G^T H| = %.1e, |S - S^T| = %.1e, eigenvalues %.3f ... %.15f, |Pu - u|_H / |u|_H = %.3e\n", k == 0 ? "0.1" : "0.05", adj,
                (Sh - Sh.transpose()).cwiseAbs().maxCoeff(), ev.minCoeff(), ev.maxCoeff(), change[k]);
    EXPECT_LT(adj, 1e-12);
    EXPECT_GT(ev.minCoeff(), -1e-12);
    EXPECT_LT(ev.maxCoeff(), 1 + 1e-12);
  }
  EXPECT_LT(change[1], 0.6 * change[0]);
}

// What each projection takes from a Re = 1000 flow per step (the fraction of its kinetic energy),
// on the state after 2000 steps (t = 20) of gfdmix's projection at dx = 0.05, fixed particles,
// remeshed step: the symmetric projection with gfdmix's gradient 0.63 %, the lattice SBP pair's
// symmetric projection 0.87 % and its orthogonal one 2.5 %, most of it next to the walls, where the
// one or two particles of the wall layers make every discrete divergence of the right flow large.
// gfdmix's projection carries that divergence instead, and forms the vortex. About 40 s; run with
// --gtest_also_run_disabled_tests.
TEST(DISABLED_ProjectionConstructions, EnergyTakenFromARe1000Flow)
{
  const Pieces pc = Build("-dx 0.05 -re 1000 -eulerian -eulerian_convection remesh -t_end 20", 0.01, false, 2000);
  const Sbp    s  = LatticeSbp(pc);
  auto         taken = [&](const Eigen::MatrixXd &P, const Eigen::VectorXd &w) {
    const Eigen::VectorXd pu = P * pc.state;
    return 1 - pu.dot(w.asDiagonal() * pu) / pc.state.dot(w.asDiagonal() * pc.state);
  };
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(pc.state.size());
  const double          gfd = taken(Symmetric(pc, 0.05), one);
  const Eigen::MatrixXd Ht  = s.G.transpose() * s.Hu.asDiagonal();
  const double          sbp = taken(Eigen::MatrixXd::Identity(s.G.rows(), s.G.rows()) - s.G * s.K.ldlt().solve(Ht), s.Hu);
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(Ht * s.G);
  cod.setThreshold(1e-10);
  const double sbpOrth = taken(Eigen::MatrixXd::Identity(s.G.rows(), s.G.rows()) - s.G * cod.pseudoInverse() * Ht, s.Hu);
  PetscPrintf(PETSC_COMM_WORLD, "[Re = 1000 flow, dx 0.05, t = 20] kinetic energy taken per step: symmetric (gfdmix's gradient) %.2e, SBP symmetric %.2e, SBP orthogonal %.2e\n", gfd, sbp, sbpOrth);
  EXPECT_GT(gfd, 1e-3);
  EXPECT_GT(sbp, 1e-3);
  EXPECT_GT(sbpOrth, sbp);
}
