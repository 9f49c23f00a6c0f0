// Short cavity runs: the distributed run equals a serial run of the same case to round-off, and
// the projection removes the divergence of the predicted velocity away from the lid corners.
#include <gfdmix/app/simulation.hpp>
#include <gtest/gtest.h>
#include <array>
#include <map>

using namespace gfdmix;

namespace {

const char *kCase = "-scene cavity -re 100 -dx 0.05 -shift_coeff 0.1 -ppe_ksp_rtol 1e-12 -output_dir test_cavity_run_output";

// The test case with `extra` options, set up on comm and advanced by `steps` steps.
PetscErrorCode SetUpAndRun(Simulation<2> &sim, MPI_Comm comm, const char *extra, PetscInt steps)
{
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsClear(nullptr));
  PetscCall(PetscOptionsInsertString(nullptr, kCase));
  PetscCall(PetscOptionsInsertString(nullptr, extra));
  PetscCall(sim.setUp(comm));
  for (PetscInt s = 0; s < steps; ++s) PetscCall(sim.step());
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The state and last report after `steps` steps; optionally how often the fits were built and the
// PPE matrix assembled.
PetscErrorCode RunSteps(MPI_Comm comm, PetscInt steps, std::vector<double> *state, StepReport *last, const char *extra = "", PetscInt *fits = nullptr,
                        PetscInt *assemblies = nullptr)
{
  PetscFunctionBeginUser;
  Simulation<2> sim;
  PetscCall(SetUpAndRun(sim, comm, extra, steps));
  PetscCall(sim.gatherState(state));
  *last = sim.lastReport();
  if (fits) *fits = sim.stencilBuilds();
  if (assemblies) *assemblies = sim.ppeAssemblies();
  PetscCall(sim.destroy());
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

void CheckDistributedEqualsSerial(const char *extra)
{
  int rank;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  const PetscInt      steps = 20;
  std::vector<double> par, ser;
  StepReport          rp, rs;
  ASSERT_EQ(RunSteps(PETSC_COMM_WORLD, steps, &par, &rp, extra), 0);
  double diff = 0;
  if (rank == 0) {
    ASSERT_EQ(RunSteps(PETSC_COMM_SELF, steps, &ser, &rs, extra), 0);
    ASSERT_EQ(par.size(), ser.size()) << "same fluid particles";
    for (size_t k = 0; k < par.size(); k += 6) ASSERT_EQ(par[k], ser[k]) << "same gids in the same order";
    // gid, x, y, u, v, p per particle; the pressure is compared as it is (same reference particle).
    for (size_t k = 0; k < par.size(); ++k) diff = std::max(diff, std::abs(par[k] - ser[k]));
    // The progress line's reductions over ranks: the divergence carried into the last step and its
    // change since the projection before (nonzero: the particles moved, the dummies were mirrored again).
    EXPECT_GT(rs.movedRms, 0);
    EXPECT_NEAR(rp.carriedRms, rs.carriedRms, 1e-9 * (1 + rs.carriedRms));
    EXPECT_NEAR(rp.movedRms, rs.movedRms, 1e-9 * (1 + rs.movedRms));
    EXPECT_NEAR(rp.divRms, rs.divRms, 1e-9 * (1 + rs.divRms));
    std::printf("[%s] max |distributed - serial| over positions, velocities, pressures after %d steps: %.3e\n", extra[0] ? extra : "default", (int)steps, diff);
  }
  MPI_Bcast(&diff, 1, MPI_DOUBLE, 0, PETSC_COMM_WORLD);
  EXPECT_LT(diff, 1e-9) << "round-off only: KSP rtol is 1e-12";
}

TEST(CavityRun, DistributedEqualsSerial) { CheckDistributedEqualsSerial(""); }
// The subtracted corner flow goes through the wall mirror's reduction over ranks and the halo.
TEST(CavityRun, DistributedEqualsSerialWithCornerSubtraction) { CheckDistributedEqualsSerial("-singular_subtraction"); }
// Both curvatures in the mirror and the fit's viscous Laplacian; and the remeshed step's
// departure-point fit.
TEST(CavityRun, DistributedEqualsSerialWithCurvedMirror) { CheckDistributedEqualsSerial("-dummy_tangential_curvature -dummy_normal_curvature -viscous_laplacian fit"); }
// The tangential curvature from the wall's momentum balance: the pressure as one more component of the mirror fit.
TEST(CavityRun, DistributedEqualsSerialWithPressureBalanceCurvature)
{
  CheckDistributedEqualsSerial("-eulerian -eulerian_convection remesh -dummy_tangential_curvature -dummy_tangential_curvature_source pressure");
}
TEST(CavityRun, DistributedEqualsSerialWithPredictorBalancePressure)
{
  CheckDistributedEqualsSerial("-eulerian -eulerian_convection remesh -singular_subtraction -dummy_tangential_curvature_source pressure -dummy_tangential_curvature_pressure predictor");
}
TEST(CavityRun, DistributedEqualsSerialWithRemeshAboutTheDeparturePoint) { CheckDistributedEqualsSerial("-eulerian -eulerian_convection remesh -remesh_centre departure -remesh_degree 4"); }
// The default filter after the projection mirrors and extends L u across ranks (DistributedEqualsSerial);
// without it, the paper's projection; with the subtraction it acts on the smooth part.
TEST(CavityRun, DistributedEqualsSerialWithoutProjectionFilter) { CheckDistributedEqualsSerial("-projection_filter 0"); }
TEST(CavityRun, DistributedEqualsSerialWithProjectionFilterAndCornerSubtraction) { CheckDistributedEqualsSerial("-projection_filter 1e-3 -singular_subtraction -eulerian -eulerian_convection remesh"); }
// The wall rows' increment source reads the velocities of ghosts; the curvature goes through the mirror fit.
TEST(CavityRun, DistributedEqualsSerialWithHybridWallRows) { CheckDistributedEqualsSerial("-ppe_wall_rhs hybrid -dummy_normal_curvature"); }
// The configuration recommended for fine spacings: the hybrid rows keep the velocity form at the lid
// ends, where the subtraction's share of the divergence is taken off the fluid rows only.
TEST(CavityRun, DistributedEqualsSerialWithHybridRowsAndCornerSubtraction) { CheckDistributedEqualsSerial("-ppe_wall_rhs hybrid -dummy_normal_curvature -singular_subtraction"); }
// A graded cloud on the fixed lattice: per-particle smoothing lengths go to the ghosts, the pruned
// (unsymmetric) neighbour rows into the PPE's preallocation, and each dummy's own h into the mirror.
TEST(CavityRun, DistributedEqualsSerialOnAGradedCloud) { CheckDistributedEqualsSerial("-eulerian -refine_levels 2 -refine_radius 0.2"); }
// One refined level over the whole cavity is the uniform cloud of half the spacing, with dummies as
// deep as the coarse level's: the graded path (per-particle h, pruned rows, per-dummy mirror, level
// ordering of the ids) must reproduce the uniform path run with the same dummy depth.
TEST(CavityRun, OneLevelEverywhereEqualsTheUniformHalfSpacingCloud)
{
  int rank;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  const PetscInt      steps = 20;
  std::vector<double> graded, uniform;
  StepReport          rg, ru;
  ASSERT_EQ(RunSteps(PETSC_COMM_WORLD, steps, &graded, &rg, "-eulerian -refine_levels 1 -refine_region lid -refine_radius 1.1"), 0);
  ASSERT_EQ(RunSteps(PETSC_COMM_WORLD, steps, &uniform, &ru, "-eulerian -dx 0.025 -dummy_layers 4"), 0);
  if (rank != 0) return;
  ASSERT_EQ(graded.size(), uniform.size()) << "the same 40 x 40 fluid particles";
  double diff = 0, umax = 0;
  for (size_t k = 0; k < graded.size(); ++k) diff = std::max(diff, std::abs(graded[k] - uniform[k]));
  for (size_t k = 3; k < uniform.size(); k += 6) umax = std::max(umax, std::abs(uniform[k]));
  std::printf("max |one level everywhere - uniform dx/2| over gids, positions, velocities, pressures after %d steps: %.3e (max |u| %.3f)\n", (int)steps, diff, umax);
  EXPECT_GT(umax, 0.1) << "the flow has started";
  EXPECT_LT(diff, 1e-9) << "round-off only: KSP rtol is 1e-12";
}

// The stretched cloud: h per particle from the local cell, three dummy layers, anisotropic stencils.
TEST(CavityRun, DistributedEqualsSerialOnAStretchedCloud) { CheckDistributedEqualsSerial("-eulerian -eulerian_convection remesh -stretch 0.3"); }
// The old pressure is carried, shifted and migrated with the particles.
TEST(CavityRun, DistributedEqualsSerialWithPressureIncrement) { CheckDistributedEqualsSerial("-pressure_increment 0.5"); }

// The trapezoid's old velocity is the particle's own across migration between ranks.
TEST(CavityRun, DistributedEqualsSerialWithTrapezoidPositions) { CheckDistributedEqualsSerial("-position_update trapezoid"); }

// Kept fits and PPE matrix (-reuse_operators, the default) against both rebuilt at every step:
// on fixed particles the same arithmetic, so the same state to the last bit, from one fit and one
// assembly; on moving particles both are rebuilt at every step.
void CheckReusedOperators(const char *config, bool fixed)
{
  const PetscInt      steps = 20;
  std::vector<double> kept, rebuilt;
  PetscInt            fk, ak, fr, ar;
  StepReport          rk, rr;
  const std::string   off = std::string(config) + " -reuse_operators 0";
  ASSERT_EQ(RunSteps(PETSC_COMM_WORLD, steps, &kept, &rk, config, &fk, &ak), 0);
  ASSERT_EQ(RunSteps(PETSC_COMM_WORLD, steps, &rebuilt, &rr, off.c_str(), &fr, &ar), 0);
  EXPECT_EQ(fr, steps);
  EXPECT_EQ(ar, steps);
  EXPECT_EQ(fk, fixed ? 1 : steps);
  EXPECT_EQ(ak, fixed ? 1 : steps);
  ASSERT_EQ(kept.size(), rebuilt.size());
  double diff = 0;
  for (size_t k = 0; k < kept.size(); ++k) diff = std::max(diff, std::abs(kept[k] - rebuilt[k]));
  EXPECT_EQ(diff, 0.0) << "kept against rebuilt operators, after " << steps << " steps";
}

TEST(CavityRun, ReusedOperatorsOnFixedParticlesEqualRebuiltOnes)
{
  CheckReusedOperators("-re 1000 -eulerian -eulerian_convection remesh -pressure_increment 0.6875 -ppe_divergence_relaxation_cfl 0.1 -projection_filter 2e-4", true);
}
TEST(CavityRun, ReusedOperatorsWithExactRowsAndCornerSubtraction) { CheckReusedOperators("-eulerian -ppe_exact_rows wall_jumps -singular_subtraction", true); }
TEST(CavityRun, OperatorsOfMovingParticlesAreRebuiltEveryStep) { CheckReusedOperators("", false); }

// -position_update trapezoid: without shifting, away from the walls' kinematic limit, a step moves
// each particle by dt (u^n + u^{n+1}) / 2, which differs from the default dt u^{n+1} by dt^2 a / 2.
TEST(CavityRun, TrapezoidMovesParticlesWithTheMeanVelocity)
{
  int rank;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  Simulation<2>       sim;
  std::vector<double> before, after;
  ASSERT_EQ(SetUpAndRun(sim, PETSC_COMM_WORLD, "-shift_coeff 0 -position_update trapezoid", 10), 0);
  ASSERT_EQ(sim.gatherState(&before), 0);
  ASSERT_EQ(sim.step(), 0);
  ASSERT_EQ(sim.gatherState(&after), 0);
  const double dt = sim.lastReport().dt;
  double       err[2] = {0, 0}; // against the trapezoid, against dt u^{n+1}
  if (rank == 0) {
    ASSERT_EQ(before.size(), after.size());
    for (size_t k = 0; k < before.size(); k += 6) {
      ASSERT_EQ(before[k], after[k]) << "same gids in the same order";
      const double x = before[k + 1], y = before[k + 2];
      if (std::min(std::min(x, 1 - x), std::min(y, 1 - y)) < 0.15) continue;
      for (int d = 0; d < 2; ++d) {
        const double moved = after[k + 1 + d] - before[k + 1 + d];
        err[0] = std::max(err[0], std::abs(moved - 0.5 * dt * (before[k + 3 + d] + after[k + 3 + d])));
        err[1] = std::max(err[1], std::abs(moved - dt * after[k + 3 + d]));
      }
    }
    std::printf("trapezoid step (dt = %.3e): max |dx - dt (u_old + u_new) / 2| = %.3e, max |dx - dt u_new| = %.3e\n", dt, err[0], err[1]);
  }
  MPI_Bcast(err, 2, MPI_DOUBLE, 0, PETSC_COMM_WORLD);
  EXPECT_LT(err[0], 1e-14);
  EXPECT_GT(err[1], 1e-7) << "the velocity changed over the step, so the two updates differ";
  ASSERT_EQ(sim.destroy(), 0);
}

TEST(CavityRun, ProjectionRemovesDivergenceAwayFromLidCorners)
{
  Simulation<2> sim;
  ASSERT_EQ(SetUpAndRun(sim, PETSC_COMM_WORLD, "", 50), 0);
  // div(u) after projection on fluid particles at least 3h from the lid corners.
  const auto &ps  = sim.particles();
  const int   div = ps.fieldIndex("divergence");
  double      loc[3] = {0, 0, 0}, glob[3];
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    if (!isFluid(ps.kind[i])) continue;
    const double dc = std::min((ps.x[i] - Point<2>(0, 1)).norm(), (ps.x[i] - Point<2>(1, 1)).norm());
    if (dc < 0.15) continue;
    const double d = ps.data(div)[i];
    loc[0] += d * d;
    loc[1] += 1;
    loc[2] = std::max(loc[2], std::abs(d));
  }
  MPI_Allreduce(loc, glob, 2, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  MPI_Allreduce(&loc[2], &glob[2], 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  const double rms = std::sqrt(glob[0] / glob[1]);
  PetscPrintf(PETSC_COMM_WORLD, "t = %.2f: div(u) away from the lid corners: rms %.3e, max %.3e (all fluid: rms %.3e, max %.3e)\n", (double)sim.time(), rms, glob[2],
              (double)sim.lastReport().divRms, (double)sim.lastReport().divMax);
  // U / dx = 20 is the scale of an unprojected velocity gradient here.
  EXPECT_LT(rms, 0.05);
  EXPECT_LT(glob[2], 0.5);
  ASSERT_EQ(sim.destroy(), 0);
}

// -ppe_exact_rows: on its rows the PPE is the product of the divergence and gradient the step uses,
// so the divergence after the correction there is the uniform compatibility source times dt, at
// the fluid particles next to the lid corners where the default leaves about 5 (U / dx = 20).
// Measured without the projection filter, which changes u after the correction.
TEST(CavityRun, ExactRowsRemoveTheCornerDivergence)
{
  double corner[2];
  for (int exact = 0; exact < 2; ++exact) {
    Simulation<2> sim;
    ASSERT_EQ(SetUpAndRun(sim, PETSC_COMM_WORLD, exact ? "-ppe_exact_rows wall_jumps -projection_filter 0" : "-projection_filter 0", 5), 0);
    const auto &ps  = sim.particles();
    const int   div = ps.fieldIndex("divergence");
    double      loc = 0;
    for (PetscInt i = 0; i < ps.numOwned(); ++i) {
      const double dc = std::min((ps.x[i] - Point<2>(0, 1)).norm(), (ps.x[i] - Point<2>(1, 1)).norm());
      if (isFluid(ps.kind[i]) && dc < 0.05) loc = std::max(loc, std::abs(ps.data(div)[i]));
    }
    MPI_Allreduce(&loc, &corner[exact], 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
    const double source = std::abs(sim.lastReport().ppe.source) * sim.lastReport().dt;
    PetscPrintf(PETSC_COMM_WORLD, "exact rows %s: max |div u| at the lid-corner particles %.6e (|source| dt %.6e)\n", exact ? "on" : "off", corner[exact], source);
    if (exact) {
      EXPECT_NEAR(corner[exact], source, 1e-7) << "div u = -source dt on exact rows, to the KSP tolerance";
    }
    ASSERT_EQ(sim.destroy(), 0);
  }
  EXPECT_GT(corner[0], 1.0) << "the default leaves an O(U/dx) divergence there";
}

// The mass source next to the upstream lid end (sum of div u dV over the 0.15 x 0.15 corner square,
// the error that drives the first-order centre-line error; docs/cavity_results.md) with and without
// the subtraction of the singular corner flow, after 5 steps on the fixed lattice; and the same pair
// with -ppe_divergence_relaxation (tau = 5 dt), where the corner flow's share of D u must stay
// removed in full: relaxed with the rest (as a first version did), it came back, 1.5e-2 against
// 2.0e-2 for the relaxation alone and 0.87e-2 with the share removed.
TEST(CavityRun, CornerSubtractionReducesTheCornerSource)
{
  const char *runs[] = {"-eulerian", "-eulerian -singular_subtraction", "-eulerian -ppe_divergence_relaxation 0.05",
                        "-eulerian -singular_subtraction -ppe_divergence_relaxation 0.05"};
  double      sum[4];
  for (int sub = 0; sub < 4; ++sub) {
    Simulation<2> sim;
    ASSERT_EQ(SetUpAndRun(sim, PETSC_COMM_WORLD, runs[sub], 5), 0);
    const auto &ps  = sim.particles();
    const int   div = ps.fieldIndex("divergence");
    double      loc = 0;
    for (PetscInt i = 0; i < ps.numOwned(); ++i)
      if (isFluid(ps.kind[i]) && ps.x[i][0] < 0.15 && ps.x[i][1] > 0.85) loc += ps.data(div)[i] * 0.05 * 0.05;
    MPI_Allreduce(&loc, &sum[sub], 1, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
    PetscPrintf(PETSC_COMM_WORLD, "[%s] dt %.3e: sum of div u dV over the upper left corner square %.6e\n", runs[sub], (double)sim.lastReport().dt, sum[sub]);
    if (sub >= 2) {
      EXPECT_GT(0.05, 2 * sim.lastReport().dt) << "the relaxation acts only for tau > dt";
    }
    ASSERT_EQ(sim.destroy(), 0);
  }
  EXPECT_LT(std::abs(sum[1]), 0.5 * std::abs(sum[0]));
  EXPECT_LT(std::abs(sum[3]), 0.5 * std::abs(sum[2]));
}

// A uniform body force on a fluid of one density is balanced by a hydrostatic pressure: the
// velocities and positions do not change, and the pressure gains g . (x - x_ref), x_ref the
// reference particle (p = 0), here the outer bottom-left dummy at (-2 dx, -2 dx). The walls' rows
// must ask n . grad p = n . g and must not read the body force as a source. The pressure belongs to
// the positions of the solve, before the particles moved by dt u (no shifting here, a fixed step).
void CheckGravityIsHydrostatic(const char *extra)
{
  const Point<2>      g(0.7, -9.81), xref(-0.1, -0.1);
  const double        dt = 0.01;
  std::vector<double> with, without;
  StepReport          r;
  char                base[256], opts[320];
  PetscSNPrintf(base, sizeof(base), "%s -shift_coeff 0 -dt %g", extra, dt);
  PetscSNPrintf(opts, sizeof(opts), "%s -gravity %g,%g", base, g[0], g[1]);
  ASSERT_EQ(RunSteps(PETSC_COMM_WORLD, 20, &with, &r, opts), 0);
  ASSERT_EQ(RunSteps(PETSC_COMM_WORLD, 20, &without, &r, base), 0);
  ASSERT_EQ(with.size(), without.size());
  double du = 0, dp = 0;
  int    checked = 0;
  for (size_t k = 0; k < with.size(); k += 6) {
    for (int c = 1; c < 5; ++c) du = std::max(du, std::abs(with[k + c] - without[k + c]));
    const Point<2> x(without[k + 1] - dt * without[k + 3], without[k + 2] - dt * without[k + 4]);
    if (std::min(x.minCoeff(), 1 - x.maxCoeff()) < 0.05) continue; // the wall gap may have shortened the step
    dp = std::max(dp, std::abs(with[k + 5] - without[k + 5] - g.dot(x - xref)));
    ++checked;
  }
  PetscPrintf(PETSC_COMM_WORLD, "[gravity %s] after 20 steps: max |difference| in positions and velocities %.3e; pressure minus g . (x - x_ref) %.3e (%d particles)\n", extra, du, dp,
              checked);
  EXPECT_GT(checked, 200);
  EXPECT_LT(du, 1e-9);
  EXPECT_LT(dp, 1e-8 * g.norm());
}

TEST(CavityRun, GravityIsHydrostatic) { CheckGravityIsHydrostatic(""); }
TEST(CavityRun, GravityIsHydrostaticWithHybridRowsAndSubtraction) { CheckGravityIsHydrostatic("-ppe_wall_rhs hybrid -dummy_normal_curvature -singular_subtraction"); }

// The remeshed convection on fixed particles with every piece that crosses ranks: the re-sampled
// velocities read the ghosts' fit neighbours, and the graded cloud its own h per particle.
TEST(CavityRun, DistributedEqualsSerialWithRemeshOnAGradedCloud) { CheckDistributedEqualsSerial("-eulerian -eulerian_convection remesh -refine_levels 1"); }
// With the subtraction the fit re-samples the smooth part, and the corner flow is added back at each
// departure point, which lies off the particle.
// -projection orthogonal: its extension matrix holds the mirror fits, whose supports cross ranks.
TEST(CavityRun, DistributedEqualsSerialWithOrthogonalProjection) { CheckDistributedEqualsSerial("-eulerian -eulerian_convection remesh -projection orthogonal"); }
// -projection symmetric: the same extension, and a compact Laplacian whose pairs cross ranks.
TEST(CavityRun, DistributedEqualsSerialWithSymmetricProjection) { CheckDistributedEqualsSerial("-eulerian -eulerian_convection remesh -projection symmetric"); }
// ... and with the eq. 13 weights and the odd extension, whose dummies read a wall pressure on the foot of their mirror line.
TEST(CavityRun, DistributedEqualsSerialWithSymmetricProjectionVariants)
{
  CheckDistributedEqualsSerial("-eulerian -eulerian_convection remesh -projection symmetric -projection_laplacian kernel -projection_extension_odd");
}
TEST(CavityRun, DistributedEqualsSerialWithRemeshSubtractionAndRelaxation)
{
  CheckDistributedEqualsSerial("-eulerian -eulerian_convection remesh -singular_subtraction -ppe_divergence_relaxation 0.05");
}
TEST(CavityRun, DistributedEqualsSerialWithRemeshAndCornerSubtraction) { CheckDistributedEqualsSerial("-eulerian -eulerian_convection remesh -singular_subtraction"); }

// On fixed particles at Re = 1000, forward Euler with the central convection term blows up (at
// t = 1.75 next to the downstream lid end, docs/cavity_results.md); the remeshed convection must
// stay bounded to t = 2, with no fluid speed above the lid's. Both are run, so the test sees the
// difference; with the paper's projection (-projection_filter 0): the default filter damps the
// central term's grid-scale growth too, and that run reaches t = 2 (not followed further).
TEST(CavityRun, RemeshedConvectionIsStableAtRe1000)
{
  PetscInt reached[2] = {0, 0};
  double   tEnd[2]    = {0, 0};
  double   umax       = 0;
  for (int remesh = 0; remesh < 2; ++remesh) {
    Simulation<2> sim;
    ASSERT_EQ(SetUpAndRun(sim, PETSC_COMM_WORLD, remesh ? "-re 1000 -t_end 3 -eulerian -eulerian_convection remesh -projection_filter 0" : "-re 1000 -t_end 3 -eulerian -projection_filter 0", 0), 0);
    PetscErrorCode ierr = PETSC_SUCCESS;
    for (; sim.time() < 2.0 && !ierr; ++reached[remesh]) {
      ASSERT_EQ(PetscPushErrorHandler(PetscReturnErrorHandler, nullptr), 0);
      ierr = sim.step();
      ASSERT_EQ(PetscPopErrorHandler(), 0);
      if (remesh && !ierr) umax = std::max(umax, (double)sim.lastReport().umax);
    }
    tEnd[remesh] = sim.time();
    (void)sim.destroy();
  }
  PetscPrintf(PETSC_COMM_WORLD, "Re = 1000, fixed lattice: central convection stopped at t = %.4f (step %d), remeshed at t = %.4f (step %d), largest fluid speed %.4f\n", tEnd[0],
              (int)reached[0], tEnd[1], (int)reached[1], umax);
  EXPECT_LT(tEnd[0], 2.0) << "forward Euler with central convection is expected to blow up";
  EXPECT_GE(tEnd[1], 2.0);
  EXPECT_LE(umax, 1.0);
}

namespace {

// One step from the snapshot in `dir` with time step dt: the fields `pressure` and
// `balance_pressure` of the owned particles, by gid.
PetscErrorCode StepFrom(const char *dir, const char *extra, double dt, std::map<PetscInt, std::array<double, 2>> *p)
{
  char opts[512];
  PetscFunctionBeginUser;
  PetscCall(PetscSNPrintf(opts, sizeof(opts), "%s -restart %s -dt %g", extra, dir, dt));
  Simulation<2> sim;
  PetscCall(SetUpAndRun(sim, PETSC_COMM_WORLD, opts, 1));
  const auto &ps = sim.particles();
  const int   ip = ps.fieldIndex("pressure"), ib = ps.fieldIndex("balance_pressure");
  PetscCheck(ib >= 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "no balance_pressure field");
  for (PetscInt i = 0; i < ps.numOwned(); ++i) (*p)[ps.gid[i]] = {ps.data(ip)[i], ps.data(ib)[i]};
  PetscCall(sim.destroy());
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

// -dummy_tangential_curvature_pressure predictor: from the same state, the pressure of the
// predictor's change does not depend on the step (its source is (u* - u)/dt = the acceleration),
// while the projection's pressure, which also removes the divergence the velocity carries in, grows
// as 1/dt. Re = 1000 on the fixed lattice with the remeshed step and the corner subtraction.
TEST(CavityRun, PredictorBalancePressureDoesNotDependOnTheStep)
{
  const char *extra = "-re 1000 -eulerian -eulerian_convection remesh -singular_subtraction -projection_filter 0 -dummy_tangential_curvature_source pressure "
                      "-dummy_tangential_curvature_pressure predictor";
  char        base[512];
  PetscSNPrintf(base, sizeof(base), "%s -dt 0.004 -t_end 0.4 -output_interval 0.4 -monitor_interval 1000", extra);
  {
    Simulation<2> sim;
    ASSERT_EQ(SetUpAndRun(sim, PETSC_COMM_WORLD, base, 0), 0);
    ASSERT_EQ(sim.run(), 0);
    ASSERT_EQ(sim.destroy(), 0);
  }
  std::map<PetscInt, std::array<double, 2>> a, b;
  ASSERT_EQ(StepFrom("test_cavity_run_output", extra, 0.004, &a), 0);
  ASSERT_EQ(StepFrom("test_cavity_run_output", extra, 0.001, &b), 0);
  ASSERT_EQ(a.size(), b.size());
  double loc[4] = {0, 0, 0, 0}, glob[4]; // max |p_a - p_b|, max |p_a|, the same for the balance pressure
  for (const auto &[gid, va] : a) {
    const auto &vb = b.at(gid);
    for (int c = 0; c < 2; ++c) {
      loc[2 * c]     = std::max(loc[2 * c], std::abs(va[c] - vb[c]));
      loc[2 * c + 1] = std::max(loc[2 * c + 1], std::abs(va[c]));
    }
  }
  MPI_Allreduce(loc, glob, 4, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  PetscPrintf(PETSC_COMM_WORLD, "one step with dt = 0.004 and 0.001 from the same state: projection pressure differs by %.3e (max %.3e), balance pressure by %.3e (max %.3e)\n", glob[0],
              glob[1], glob[2], glob[3]);
  EXPECT_GT(glob[0], 0.1 * glob[1]) << "the projection's pressure carries a part that grows as 1/dt";
  EXPECT_LT(glob[2], 1e-6 * glob[3]) << "the predictor's pressure is the same at every step";
}

namespace {

// Fluid velocities by gid after `steps` steps of the case with `extra`.
PetscErrorCode VelocitiesAfter(const char *extra, PetscInt steps, std::map<PetscInt, std::array<double, 2>> *u)
{
  PetscFunctionBeginUser;
  std::vector<double> state;
  StepReport          last;
  PetscCall(RunSteps(PETSC_COMM_WORLD, steps, &state, &last, extra));
  for (size_t k = 0; k + 5 < state.size(); k += 6) (*u)[static_cast<PetscInt>(state[k])] = {state[k + 3], state[k + 4]};
  PetscFunctionReturn(PETSC_SUCCESS);
}

double MaxDifference(const std::map<PetscInt, std::array<double, 2>> &a, const std::map<PetscInt, std::array<double, 2>> &b)
{
  double d = 0;
  for (const auto &[gid, va] : a)
    for (int c = 0; c < 2; ++c) d = std::max(d, std::abs(va[c] - b.at(gid)[c]));
  return d;
}

} // namespace

// On fixed particles the velocity form's steady state satisfies D u = dt (L - D G) p: the step
// size is the strength of the constraint's regularisation next to the lid ends, and the flow
// depends on it (docs/cavity_results.md, "The time-step dependence of the fixed particles"). With
// -ppe_divergence_relaxation tau that strength is tau at any dt <= tau, so halving dt under
// tau = the larger step must change the flow much less than halving it without. A first version
// relaxed the re-sampled velocity's whole divergence, which leaves tau D((u.grad)u) in the
// constraint instead, and does not settle at Re = 1000.
TEST(CavityRun, DivergenceRelaxationMakesTheRemeshedSteadyStateIndependentOfTheStep)
{
  const char    *common = "-eulerian -eulerian_convection remesh -singular_subtraction -projection_filter 0 -t_end 100 -ppe_ksp_rtol 1e-10";
  const PetscInt n      = 500;
  char        a[256], b[256], c[256];
  PetscSNPrintf(a, sizeof(a), "%s -dt 0.01", common);
  PetscSNPrintf(b, sizeof(b), "%s -dt 0.005", common);
  PetscSNPrintf(c, sizeof(c), "%s -dt 0.005 -ppe_divergence_relaxation 0.01", common);
  std::map<PetscInt, std::array<double, 2>> ua, ub, uc;
  ASSERT_EQ(VelocitiesAfter(a, n, &ua), 0);
  ASSERT_EQ(VelocitiesAfter(b, 2 * n, &ub), 0);
  ASSERT_EQ(VelocitiesAfter(c, 2 * n, &uc), 0);
  int rank;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  if (rank != 0) return;
  const double dab = MaxDifference(ua, ub), dac = MaxDifference(ua, uc);
  std::printf("Re = 100, t = %.1f: max |u(dt = 0.01) - u(dt = 0.005)| %.3e, with tau = 0.01 at dt = 0.005 %.3e\n", n * 0.01, dab, dac);
  EXPECT_LT(dac, 0.25 * dab);
}
