// Frozen-particle stability of the projection scheme (method notes section 2b): the spectral
// radius of the whole step S = P (I + dt nu L) must not exceed 1 at Re = 100 and Re = 1000, on a
// regular lattice, a jittered cloud and a particle set taken from a running Re = 1000 cavity, with
// either projection gradient (-projection_gradient).
// The projection P alone is reported (it exceeds 1 slightly next to walls; viscosity bounds S).
// These measure the paper's projection (-projection_filter 0); the filtered one, the default, is
// checked by CheckFiltered, which asserts rho(P) <= 1 as well.
#include <gfdmix/app/simulation.hpp>
#include <gtest/gtest.h>
#include "test_spectral_radius.hpp"

using namespace gfdmix;

namespace {

struct Radii {
  double P = 0, S = 0;
};

// Sets up the cavity from `options`, optionally runs `steps` steps, then probes the frozen step and,
// unless `projectionToo` is false (r.P is then left 0), the projection alone.
Radii Measure(const char *options, PetscInt steps, PetscReal dt, bool projectionToo = true)
{
  Radii r;
  EXPECT_EQ(PetscOptionsClear(nullptr), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, options), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, "-output_dir test_spectrum_output -t_end 100 -ppe_ksp_rtol 1e-11 -ppe_warm_start 0"), 0);
  Simulation<2> sim;
  EXPECT_EQ(sim.setUp(PETSC_COMM_WORLD), 0);
  for (PetscInt s = 0; s < steps; ++s) EXPECT_EQ(sim.step(), 0);
  std::vector<double> M;
  PetscInt            n = 0;
  if (projectionToo) {
    EXPECT_EQ(sim.frozenStepOperator(dt, false, &M, &n), 0);
    r.P = SpectralRadius(M, n);
  }
  EXPECT_EQ(sim.frozenStepOperator(dt, true, &M, &n), 0);
  r.S = SpectralRadius(M, n);
  EXPECT_EQ(sim.destroy(), 0);
  if (projectionToo) PetscPrintf(PETSC_COMM_WORLD, "[%s, %" PetscInt_FMT " steps] rho(P) - 1 = %.3e, rho(S) - 1 = %.3e\n", options, steps, r.P - 1, r.S - 1);
  else PetscPrintf(PETSC_COMM_WORLD, "[%s, %" PetscInt_FMT " steps] rho(S) - 1 = %.3e (P not probed)\n", options, steps, r.S - 1);
  return r;
}

} // namespace

// dx = 0.1 keeps the dense eigenproblems small (100 fluid particles, 200 dofs); dt = 0.2 h / U
// unless given.
void CheckSet(const char *set, PetscInt steps, PetscReal dt = 0.02)
{
  for (const char *re : {"-re 100", "-re 1000"}) {
    const std::string opts = std::string("-scene cavity -dx 0.1 -shift_coeff 0.1 -projection_filter 0 ") + re + " " + set;
    const Radii       r    = Measure(opts.c_str(), steps, dt);
    EXPECT_LE(r.S, 1 + 1e-9) << opts;
  }
}

TEST(ProjectionSpectrum, RegularLattice) { CheckSet("", 0); }
TEST(ProjectionSpectrum, JitteredCloud) { CheckSet("-jitter 0.2", 0); }
// Particles after 150 steps (t = 3) of the moving cavity: the disorder a real run produces.
TEST(ProjectionSpectrum, ParticlesFromARun) { CheckSet("", 150); }
// The same with the paper's renormalised projection gradient (eq. 9) instead of the default fit.
TEST(ProjectionSpectrum, RenormalisedGradientRegularLattice) { CheckSet("-projection_gradient renormalised", 0); }
TEST(ProjectionSpectrum, RenormalisedGradientJitteredCloud) { CheckSet("-projection_gradient renormalised -jitter 0.2", 0); }
TEST(ProjectionSpectrum, RenormalisedGradientParticlesFromARun) { CheckSet("-projection_gradient renormalised", 150); }
// Exact PPE rows (-ppe_exact_rows, docs/walls.md) are stable on the regular lattice but not on a
// disordered cloud: rho(S) - 1 = +2.1e-2 (Re = 100) and +0.10 (Re = 1000) with jitter 0.2, and
// +2.1e-2 at Re = 1000 on the particles of a run; with every fluid row exact, +3.4e-3 on the lattice
// at Re = 1000. All but the first fail, which is why the option is a diagnostic; run them with
// --gtest_also_run_disabled_tests.
TEST(DISABLED_ProjectionSpectrumExact, RegularLattice) { CheckSet("-ppe_exact_rows wall_jumps", 0); }
TEST(DISABLED_ProjectionSpectrumExact, JitteredCloud) { CheckSet("-ppe_exact_rows wall_jumps -jitter 0.2", 0); }
TEST(DISABLED_ProjectionSpectrumExact, ParticlesFromARun) { CheckSet("-ppe_exact_rows wall_jumps -ppe_exact_singular", 150); }
TEST(DISABLED_ProjectionSpectrumExact, AllRowsRegularLattice) { CheckSet("-ppe_exact_rows all", 0); }
// With the wall-normal curvature in the dummies' mirror (-dummy_normal_curvature).
TEST(ProjectionSpectrum, NormalCurvatureRegularLattice) { CheckSet("-dummy_normal_curvature", 0); }
TEST(ProjectionSpectrum, NormalCurvatureJitteredCloud) { CheckSet("-dummy_normal_curvature -jitter 0.2", 0); }
TEST(ProjectionSpectrum, NormalCurvatureParticlesFromARun) { CheckSet("-dummy_normal_curvature", 150); }
// With the tangential velocity's wall-normal curvature in the mirror as well
// (-dummy_tangential_curvature), alone and with the normal curvature and the fit's viscous
// Laplacian, which together make the first fluid row's viscous term consistent
// (WallMirror.NoSlipOperatorsNearTheWall). Measured on the particles of a run as well (not repeated
// here): rho(S) - 1 = -1.0e-2 / -1.0e-3 at Re = 100 / 1000 for either.
TEST(ProjectionSpectrum, TangentialCurvatureRegularLattice) { CheckSet("-dummy_tangential_curvature", 0); }
TEST(ProjectionSpectrum, TangentialCurvatureJitteredCloud) { CheckSet("-dummy_tangential_curvature -jitter 0.2", 0); }
TEST(ProjectionSpectrum, ConsistentWallViscousTermRegularLattice) { CheckSet("-dummy_tangential_curvature -dummy_normal_curvature -viscous_laplacian fit", 0); }
TEST(ProjectionSpectrum, ConsistentWallViscousTermJitteredCloud) { CheckSet("-dummy_tangential_curvature -dummy_normal_curvature -viscous_laplacian fit -jitter 0.2", 0); }
// Wall rows whose PPE source is the divergence of the predictor's change (-ppe_wall_rhs
// increment / hybrid) with the wall-normal curvature in the mirror: measured rho(S) - 1 from
// -9.9e-3 to -9.8e-4 and rho(P) - 1 at most 3.7e-3 on the three sets (docs/walls.md); with
// increment on the particles of a run (not repeated here, to keep the test short): rho(S) - 1 =
// -9.8e-3 / -9.9e-4 at Re = 100 / 1000.
TEST(ProjectionSpectrum, IncrementWallRowsRegularLattice) { CheckSet("-ppe_wall_rhs increment -dummy_normal_curvature", 0); }
TEST(ProjectionSpectrum, IncrementWallRowsJitteredCloud) { CheckSet("-ppe_wall_rhs increment -dummy_normal_curvature -jitter 0.2", 0); }
TEST(ProjectionSpectrum, HybridWallRowsRegularLattice) { CheckSet("-ppe_wall_rhs hybrid -dummy_normal_curvature", 0); }
TEST(ProjectionSpectrum, HybridWallRowsJitteredCloud) { CheckSet("-ppe_wall_rhs hybrid -dummy_normal_curvature -jitter 0.2", 0); }
TEST(ProjectionSpectrum, HybridWallRowsParticlesFromARun) { CheckSet("-ppe_wall_rhs hybrid -dummy_normal_curvature", 150); }
// A share theta of the old pressure gradient in the predictor (-pressure_increment) makes the
// pressure part of the state (the map acts on velocities and pressures). theta = 0.5 is stable on
// the three sets (particles of a run: rho(S) - 1 = -9.9e-3 / -1.0e-3, not repeated here). At
// Re = 1000 rho(S) - 1 is +1.2e-3 at theta = 0.8 on the lattice and +7.2e-4 at 0.6 on the jittered
// cloud; the incremental scheme (theta = 1) is unstable everywhere (+1.9e-2 to +5.7e-2).
TEST(ProjectionSpectrum, HalfPressureIncrementRegularLattice) { CheckSet("-pressure_increment 0.5", 0); }
TEST(ProjectionSpectrum, HalfPressureIncrementJitteredCloud) { CheckSet("-pressure_increment 0.5 -jitter 0.2", 0); }
TEST(DISABLED_ProjectionSpectrumIncremental, JitteredCloud) { CheckSet("-pressure_increment 1 -jitter 0.2", 0); }
// The viscous term from the quadratic fit (-viscous_laplacian fit) changes the step's viscous part
// only; the step must stay a contraction with the hybrid wall rows on the three sets.
TEST(ProjectionSpectrum, FitViscousLaplacianRegularLattice) { CheckSet("-viscous_laplacian fit -ppe_wall_rhs hybrid -dummy_normal_curvature", 0); }
TEST(ProjectionSpectrum, FitViscousLaplacianJitteredCloud) { CheckSet("-viscous_laplacian fit -ppe_wall_rhs hybrid -dummy_normal_curvature -jitter 0.2", 0); }
TEST(ProjectionSpectrum, FitViscousLaplacianParticlesFromARun) { CheckSet("-viscous_laplacian fit -ppe_wall_rhs hybrid -dummy_normal_curvature", 150); }
// A second projection of the corrected velocity (-ppe_passes 2) with the hybrid wall rows: stable on
// the lattice (rho(S) - 1 = -9.7e-4 at Re = 1000) and on the particles of a run (-9.8e-4), but not on
// the jittered cloud at Re = 1000: +1.3e-4 (rho(P) - 1 = 7.5e-3 against 3.7e-3 for one pass). The
// repeated oblique projection grows where eq. 13 and D G differ most. Kept as a measurement.
TEST(ProjectionSpectrum, TwoPassesRegularLattice) { CheckSet("-ppe_passes 2 -ppe_wall_rhs hybrid -dummy_normal_curvature", 0); }
TEST(DISABLED_ProjectionSpectrumTwoPasses, JitteredCloud) { CheckSet("-ppe_passes 2 -ppe_wall_rhs hybrid -dummy_normal_curvature -jitter 0.2", 0); }
TEST(ProjectionSpectrum, TwoPassesParticlesFromARun) { CheckSet("-ppe_passes 2 -ppe_wall_rhs hybrid -dummy_normal_curvature", 150); }

// The fourth-order filter after the projection (-projection_filter eps, solver/velocity_filter):
// u -= eps h^4 L(L u) damps the grid-scale modes on which the approximate projection grows (the
// alternating wall-normal velocities of the first fluid row, and interior modes of disordered
// clouds), so that P itself is a contraction. Measured at dx = 0.1 with eps = 1e-3: rho(P) - 1 =
// -1.4e-4 / -1.2e-4 / -1.5e-4 on the lattice / jittered cloud / particles of a run, against +2.0e-3 /
// +3.3e-3 / +2.9e-3 without it (eps = 3e-4 leaves +1.6e-5 on the jittered cloud; at dx = 0.05,
// eps = 1e-3: -1.0e-5 / -8.4e-6, the filter's damping of the smoothest modes shrinking with h).
// With P a contraction the small time steps at which the step used to grow are stable as well.
void CheckFiltered(const char *set, PetscInt steps, PetscReal dt = 0.02, const char *eps = "1e-3")
{
  for (const char *re : {"-re 100", "-re 1000"}) {
    const std::string opts = std::string("-scene cavity -dx 0.1 -shift_coeff 0.1 -projection_filter ") + eps + " " + re + " " + set;
    const Radii       r    = Measure(opts.c_str(), steps, dt);
    EXPECT_LE(r.P, 1 + 1e-12) << opts;
    EXPECT_LE(r.S, 1 + 1e-9) << opts;
  }
}
TEST(ProjectionSpectrum, FilteredRegularLattice) { CheckFiltered("", 0); }
TEST(ProjectionSpectrum, FilteredJitteredCloud) { CheckFiltered("-jitter 0.2", 0); }
TEST(ProjectionSpectrum, FilteredParticlesFromARun) { CheckFiltered("", 150); }
// Unfiltered, the jittered cloud's step grows at CFL 0.05 / 0.025: +1.4e-3 / +2.3e-3 (Re = 1000;
// +9.2e-4 / +1.9e-3 with the increment wall rows, DISABLED_ProjectionSpectrumSmallStep).
// (Filtered at CFL 0.05: -3.9e-4, measured, not repeated here.)
TEST(ProjectionSpectrum, FilteredSmallStepJitteredCloud)
{
  CheckFiltered("-jitter 0.2", 0, 0.0025);
  CheckFiltered("-jitter 0.2 -ppe_wall_rhs increment -dummy_normal_curvature", 0, 0.0025);
}
// The remeshed step below CFL 0.2 (unfiltered +3.1e-4 / +6.6e-4 at CFL 0.1 / 0.05) and with the
// hybrid wall rows (unfiltered +2.1e-3 at CFL 0.2), linearised about 150 steps of its run.
// (Filtered at CFL 0.1: -2.0e-3, measured, not repeated here.)
TEST(ProjectionSpectrum, FilteredRemeshedStepSmallTimeStep) { CheckFiltered("-eulerian -eulerian_convection remesh -remesh_limit 0", 150, 0.005); }
// The weaker filter of the fixed particles' best steady dx = 0.05 run (eps = 3e-4, CFL 0.1 and 0.05;
// docs/cavity_results.md): the weakest measured that makes P a contraction on the lattice
// (-4.1e-5 at dx = 0.1), and the remeshed step at those time steps a contraction with it.
TEST(ProjectionSpectrum, WeakFilterRemeshedStepSmallTimeStep)
{
  for (PetscReal dt : {0.01, 0.005}) CheckFiltered("-eulerian -eulerian_convection remesh -remesh_limit 0", 150, dt, "3e-4");
}
// The step of cases/cavity_single_re1000_fixed_coarse.opts (the best steady dx = 0.05 result): the
// remeshed step without the filter, h = 0.9 dx, CFL 0.05, the corner flow subtracted, the midpoint
// departure points, a share theta = 0.609375 of the old pressure and the residual relaxed over
// 0.1 dx / U, at Re = 1000 and at its spacing (velocities, pressures and relaxed residuals: 2128
// dofs), linearised about 150 steps from rest without the limiter: rho(S) - 1 = -3.1e-4 (the same
// with the first-order departure points; without the subtraction, theta = 0.5: -3.0e-4). The
// pressure is part of the state and P is not a contraction on its own (+3.4e-3), so only the step
// is asserted, and P is not probed here (that saves a dense probe and eigensolve). About the run's
// steady state at t = 60 rho(S) - 1 = -1.4e-4 (-frozen_spectrum).
// (The file's earlier configuration, h = dx, eps = 2e-4, theta = 0.6875 at CFL 0.1: -1.0e-3 here,
// growing at dx = 0.1, +1.8e-3.) On one rank only: the dense probe of 2128 columns is the suite's
// dearest, and the other tests of this file run the same distributed probe on two ranks.
TEST(ProjectionSpectrum, CoarseFixedCaseFileStep)
{
  PetscMPIInt size;
  ASSERT_EQ(MPI_Comm_size(PETSC_COMM_WORLD, &size), MPI_SUCCESS);
  if (size > 1) GTEST_SKIP() << "one-rank test (cost)";
  const char *opts = "-scene cavity -dx 0.05 -h_factor 0.9 -re 1000 -cfl 0.05 -projection_filter 0 -eulerian -eulerian_convection remesh -remesh_limit 0 "
                     "-pressure_increment 0.609375 -ppe_divergence_relaxation_cfl 0.1 -singular_subtraction -remesh_departure midpoint";
  EXPECT_LE(Measure(opts, 150, 0.00225, false).S, 1 + 1e-9) << opts;
}
// The same weak filter in the fixed particles' configuration measured at three spacings
// (docs/cavity_results.md, "One contractive fixed-particle configuration at three spacings"): the
// remeshed step with the corner subtraction (radius 0.2, taper 0.45) at CFL 0.2, the case's time
// step, on that configuration's coarsest spacing, dx = 0.05 (the later -dx wins; 800 dofs): rho(P) - 1 =
// -3.4e-6, rho(S) - 1 = -2.0e-3 at Re = 1000. At dx = 0.1, where the subtraction's radius is two
// spacings, this step grows (+4.5e-3 at Re = 1000; +2.4e-3 at CFL 0.1; +1.0e-2 unfiltered) and
// needs eps = 1e-3 (-2.0e-3), so the test is not run there.
TEST(ProjectionSpectrum, WeakFilterSubtractedRemeshedStep)
{
  CheckFiltered("-eulerian -eulerian_convection remesh -remesh_limit 0 -singular_subtraction -singular_radius 0.2 -singular_taper 0.45 -dx 0.05", 150, 0.01, "3e-4");
}
// The same at dx = 0.025, Re = 1000 (3200 dofs; 29 min on a core shared with a run, so by hand with
// --gtest_also_run_disabled_tests): rho(P) - 1 = -2.3e-7, rho(S) - 1 = -7.9e-4.
TEST(DISABLED_ProjectionSpectrumFine, WeakFilterSubtractedRemeshedStep)
{
  const Radii r = Measure("-scene cavity -dx 0.025 -re 1000 -projection_filter 3e-4 -eulerian -eulerian_convection remesh -remesh_limit 0 "
                          "-singular_subtraction -singular_radius 0.2 -singular_taper 0.45 -ppe_pc_type gamg", 150, 0.005);
  EXPECT_LE(r.P, 1 + 1e-12);
  EXPECT_LE(r.S, 1 + 1e-9);
}
TEST(ProjectionSpectrum, FilteredRemeshedStepHybridRows) { CheckFiltered("-eulerian -eulerian_convection remesh -remesh_limit 0 -ppe_wall_rhs hybrid -dummy_normal_curvature", 150); }

// The remeshed step on fixed particles (-eulerian -eulerian_convection remesh), linearised about the
// state of a run (150 steps, t = 3): after the projection, the re-sampling at the departure points
// of that state's velocity, frozen like the particles. Without its limiter, which is not linear.
// Stable at CFL 0.2 (rho(S) - 1 = -1.6e-2 / -8.1e-4 at Re = 100 / 1000) and 0.4, but not below at
// Re = 1000: +3.1e-4 at CFL 0.1, +6.6e-4 at 0.05, a mode in the rows under the lid. As dt falls the
// re-sampling's second-order term (dt/2) a.H.a, the only damping of the fit's advection, falls with
// it, and what is left is forward Euler with the fit's gradient, which next to the walls is not
// skew. So the remeshed step has a smallest stable time step. The increment or hybrid wall rows
// move it: +2.1e-3 / +1.0e-3 at CFL 0.2 (with the wall-normal curvature, which alone gives +4.3e-4
// with the velocity rows): run them with --gtest_also_run_disabled_tests.
TEST(ProjectionSpectrum, RemeshedStepParticlesFromARun) { CheckSet("-eulerian -eulerian_convection remesh -remesh_limit 0", 150); }
// The same step with the last projection's residual removed over tau = the CFL 0.2 step
// (-ppe_divergence_relaxation; the residual is part of the frozen state). The projection's growth
// per unit time no longer depends on dt (rho(P) - 1 = +1.0e-3 / +5.0e-4 at CFL 0.1 / 0.05, against
// +2.0e-3 per step without), but the step stays unstable at Re = 1000: rho(S) - 1 = +2.5e-4 at
// CFL 0.1 and +1.8e-3 at CFL 0.05 (without: +3.1e-4, +6.6e-4). The small-step growth is the
// re-sampling's (above), not the projection's.
TEST(DISABLED_ProjectionSpectrumRemeshed, RelaxedSmallTimeStep) { CheckSet("-eulerian -eulerian_convection remesh -remesh_limit 0 -ppe_divergence_relaxation 0.02", 150, 0.01); }
TEST(DISABLED_ProjectionSpectrumRemeshed, RelaxedSmallerTimeStep) { CheckSet("-eulerian -eulerian_convection remesh -remesh_limit 0 -ppe_divergence_relaxation 0.02", 150, 0.005); }
// Re-sampling fits other than the stored quadratic (-remesh_degree, -remesh_centre). A Taylor fit of
// higher degree about the particle loses the quadratic's damping: rho(S) - 1 = +0.33 (cubic, a
// flip-flop of the particle next to the downstream lid end) and +1.5e-2 (quartic, rows under the
// lid) at Re = 1000. Moving least squares centred at the departure point smooths u_i as well, and
// is stable at every time step measured.
TEST(DISABLED_ProjectionSpectrumRemeshed, CubicAboutTheParticle) { CheckSet("-eulerian -eulerian_convection remesh -remesh_limit 0 -remesh_degree 3", 150); }
TEST(DISABLED_ProjectionSpectrumRemeshed, QuarticAboutTheParticle) { CheckSet("-eulerian -eulerian_convection remesh -remesh_limit 0 -remesh_degree 4", 150); }
TEST(ProjectionSpectrum, RemeshedQuarticAboutTheDeparturePoint) { CheckSet("-eulerian -eulerian_convection remesh -remesh_limit 0 -remesh_centre departure -remesh_degree 4", 150); }
TEST(ProjectionSpectrum, RemeshedQuarticAboutTheDeparturePointSmallTimeStep) { CheckSet("-eulerian -eulerian_convection remesh -remesh_limit 0 -remesh_centre departure -remesh_degree 4", 150, 0.005); }
TEST(DISABLED_ProjectionSpectrumRemeshed, SmallTimeStep) { CheckSet("-eulerian -eulerian_convection remesh -remesh_limit 0", 150, 0.01); }
TEST(DISABLED_ProjectionSpectrumRemeshed, IncrementRows) { CheckSet("-eulerian -eulerian_convection remesh -remesh_limit 0 -ppe_wall_rhs increment -dummy_normal_curvature", 150); }
TEST(DISABLED_ProjectionSpectrumRemeshed, HybridRows) { CheckSet("-eulerian -eulerian_convection remesh -remesh_limit 0 -ppe_wall_rhs hybrid -dummy_normal_curvature", 150); }
TEST(DISABLED_ProjectionSpectrumRemeshed, NormalCurvature) { CheckSet("-eulerian -eulerian_convection remesh -remesh_limit 0 -dummy_normal_curvature", 150); }

// The moving particles' step at small time steps (increment wall rows with the curvature, the
// ramped-lid runs' rows). The projection alone grows by rho(P) - 1 = 2.9e-3 per step on the jittered
// cloud (1.5e-3 on the particles of a run, 5.3e-4 on the lattice), independent of dt, while the
// viscous damping per step falls with dt: at Re = 1000, dx = 0.1, rho(S) - 1 = -9.8e-4 / -5.0e-4 /
// +9.2e-4 / +1.9e-3 at CFL 0.2 / 0.1 / 0.05 / 0.025 on the jittered cloud, and +2.6e-4 at CFL 0.025
// on the particles of a run. At dx = 0.05 both sets are stable at CFL 0.05 (-1.3e-4): the viscous
// damping of the growing modes per step, nu dt / h^2, rises as h falls at a given CFL.
TEST(DISABLED_ProjectionSpectrumSmallStep, JitteredCloud) { CheckSet("-ppe_wall_rhs increment -dummy_normal_curvature -jitter 0.2", 0, 0.005); }
TEST(DISABLED_ProjectionSpectrumSmallStep, ParticlesFromARun) { CheckSet("-ppe_wall_rhs increment -dummy_normal_curvature", 150, 0.0025); }
// -ppe_divergence_relaxation tau removes the divergence the velocity carries in at the rate 1/tau
// instead of 1/dt, so the projection's growth per unit time no longer rises as dt falls. With tau =
// 0.02 (the step of CFL 0.2 here) the same sets are stable at CFL 0.025: rho(S) - 1 = -1.2e-4 on
// both, the viscous decay of the slowest mode; rho(P) - 1 falls with dt / tau (3.7e-4, 1.4e-4).
TEST(ProjectionSpectrum, DivergenceRelaxationSmallStepJitteredCloud) { CheckSet("-ppe_wall_rhs increment -dummy_normal_curvature -jitter 0.2 -ppe_divergence_relaxation 0.02", 0, 0.0025); }
TEST(ProjectionSpectrum, DivergenceRelaxationSmallStepParticlesFromARun) { CheckSet("-ppe_wall_rhs increment -dummy_normal_curvature -ppe_divergence_relaxation 0.02", 150, 0.0025); }

// With theta = dt / tau the fluid rows' source is D (u* - u) / dt + theta D u / dt, so the relaxed
// step is the paper's step plus (1 - theta) of what the paper's projection removes from u:
// S_tau = S_0 + (1 - theta) (I - P_0). Checked on the jittered cloud with the increment wall rows.
namespace {
std::vector<double> FrozenOperator(const char *options, PetscReal dt, bool withTerms, PetscInt *n)
{
  std::vector<double> m;
  EXPECT_EQ(PetscOptionsClear(nullptr), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, "-scene cavity -dx 0.1 -re 1000 -jitter 0.2 -ppe_wall_rhs increment -dummy_normal_curvature -projection_filter 0 -output_dir test_spectrum_output -ppe_ksp_rtol 1e-13 -ppe_warm_start 0"), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, options), 0);
  Simulation<2> sim;
  EXPECT_EQ(sim.setUp(PETSC_COMM_WORLD), 0);
  EXPECT_EQ(sim.frozenStepOperator(dt, withTerms, &m, n), 0);
  EXPECT_EQ(sim.destroy(), 0);
  return m;
}
} // namespace

TEST(DivergenceRelaxation, IsThePaperStepPlusTheUnremovedShareOfItsProjection)
{
  const PetscReal     dt = 0.01, theta = 0.5;
  PetscInt            n0 = 0, np = 0, nt = 0;
  std::vector<double> s0 = FrozenOperator("", dt, true, &n0), p0 = FrozenOperator("", dt, false, &np);
  std::vector<double> st = FrozenOperator("-ppe_divergence_relaxation 0.02", dt, true, &nt);
  ASSERT_GT(n0, 0);
  ASSERT_EQ(n0, np);
  ASSERT_EQ(n0, nt);
  double diff = 0, change = 0;
  for (PetscInt c = 0; c < n0; ++c)
    for (PetscInt r = 0; r < n0; ++r) {
      const size_t k   = static_cast<size_t>(c) * n0 + r;
      const double ref = s0[k] + (1 - theta) * ((r == c ? 1.0 : 0.0) - p0[k]);
      diff             = std::max(diff, std::abs(st[k] - ref));
      change           = std::max(change, std::abs(st[k] - s0[k]));
    }
  EXPECT_GT(change, 1e-3); // the relaxation changes the step
  EXPECT_LE(diff, 1e-9);
}

// A narrower kernel (-h_factor 0.9, two dummy layers), the best moving-particle runs at dx = 0.025
// (docs/cavity_results.md): stable at CFL 0.2 as well, the projection growing by +3.0e-3 / +4.6e-3
// (lattice / jittered) against +2.0e-3 / +3.3e-3 at h = dx.
TEST(ProjectionSpectrum, NarrowKernelRegularLattice) { CheckSet("-h_factor 0.9", 0); }
TEST(ProjectionSpectrum, NarrowKernelJitteredCloud) { CheckSet("-h_factor 0.9 -jitter 0.2", 0); }
TEST(ProjectionSpectrum, NarrowKernelHybridRowsParticlesFromARun) { CheckSet("-h_factor 0.9 -ppe_wall_rhs hybrid -dummy_normal_curvature", 150); }
// The solver's orthogonal projection (-projection orthogonal, fixed particles only): rho(P) = 1 to
// round-off by construction, on the lattice and the jittered cloud, and the step decays. Linearised
// about a flow (150 steps of the remeshed Re = 1000 run) the remeshed step grows (rho(S) - 1 =
// +6.6e-3 at CFL 0.2, +2.5e-3 at dt = 0.005; Re = 100: -1.6e-2): its re-sampling is not damped by
// this projection as it is by the approximate one (-8.1e-4, RemeshedStepParticlesFromARun).
// -projection symmetric (the same pair with the nearest-neighbour Laplacian) likewise: P is
// symmetric with eigenvalues in [0, 1].
void CheckAdjointPair(const char *projection, const char *set, PetscInt steps)
{
  for (const char *re : {"-re 100", "-re 1000"}) {
    const std::string opts = std::string("-scene cavity -dx 0.1 -projection_filter 0 -eulerian -eulerian_convection remesh -remesh_limit 0 -projection ") + projection + " " + re + " " + set;
    const Radii       r    = Measure(opts.c_str(), steps, 0.02);
    EXPECT_LE(r.P, 1 + 1e-12) << opts;
    EXPECT_LE(r.S, 1 + 1e-9) << opts;
  }
}
TEST(ProjectionSpectrum, OrthogonalProjectionRegularLattice) { CheckAdjointPair("orthogonal", "", 0); }
TEST(ProjectionSpectrum, OrthogonalProjectionJitteredCloud) { CheckAdjointPair("orthogonal", "-jitter 0.2", 0); }
TEST(DISABLED_ProjectionSpectrumOrthogonal, RemeshedStepParticlesFromARun) { CheckAdjointPair("orthogonal", "", 150); }
TEST(ProjectionSpectrum, SymmetricProjectionRegularLattice) { CheckAdjointPair("symmetric", "", 0); }
TEST(ProjectionSpectrum, SymmetricProjectionJitteredCloud) { CheckAdjointPair("symmetric", "-jitter 0.2", 0); }
TEST(DISABLED_ProjectionSpectrumSymmetric, RemeshedStepParticlesFromARun) { CheckAdjointPair("symmetric", "", 150); }
// Its variants: the eq. 13 weights in K, and the wall pressures as unknowns with the dummies odd about them.
TEST(ProjectionSpectrum, SymmetricProjectionVariantsRegularLattice)
{
  CheckAdjointPair("symmetric -projection_laplacian kernel", "", 0);
  CheckAdjointPair("symmetric -projection_extension_odd", "", 0);
  CheckAdjointPair("orthogonal -projection_extension_odd", "", 0);
  CheckAdjointPair("symmetric -projection_extension_odd -ppe_divergence_relaxation 1", "", 0); // P = I - (dt/tau) G K^-1 G^T
}
TEST(ProjectionSpectrum, SymmetricProjectionVariantsJitteredCloud)
{
  CheckAdjointPair("symmetric -projection_laplacian kernel -projection_extension_odd", "-jitter 0.2", 0);
  CheckAdjointPair("orthogonal -projection_extension_odd", "-jitter 0.2", 0);
}

// -projection_filter_wall_band 1: the tangential velocity of the first fluid row left unfiltered
// (docs/walls.md, "The filter's wall band"). With eps = 1e-3 the projection stays a contraction on
// the lattice (rho(P) - 1 = -1.1e-5; the remeshed step at CFL 0.2 / 0.1 / 0.05: -2.5e-3 / -8.7e-4 /
// -2.2e-4 at Re = 1000), not with eps = 3e-4 (+3.7e-6), and not on the jittered cloud (+8.1e-5;
// +2.2e-3 with a band of 2 h): next to a disordered wall the tangential velocities carry growing
// modes too. Asserted for the fixed lattice at the smallest of those time steps.
TEST(ProjectionSpectrum, FilterWallBandRemeshedStepSmallTimeStep) { CheckFiltered("-projection_filter_wall_band 1 -eulerian -eulerian_convection remesh -remesh_limit 0", 150, 0.005); }
// The remeshed step whose dummies carry the tangential curvature from the wall's momentum balance,
// nu u_t,nn = dp/dt with the last pressure (-dummy_tangential_curvature_source pressure, the fixed
// case files' wall closure): the pressure is then part of the frozen state, and the clip of that
// curvature enters as its Jacobian in the state the step is linearised about (a clipped dummy
// follows K times the plain mirror's velocity difference). With the default bound K = 0.5 a
// contraction at Re = 100 and 1000 (particles of a run at dx = 0.1: -1.6e-2; -1.2e-3, and -2.3e-3
// with -ppe_divergence_relaxation_cfl 0.2). With K = 1 it grows at Re = 1000 (-1.5e-3 and +0.14 at
// dx = 0.1; the case file's configuration at dx = 0.05: +6.1e-3 after 150 steps, +3.9e-2 after 4000,
// against -2.0e-3 and -6.8e-4 with K = 0.5): a dummy held at K = 1 carries the wall velocity on one
// side of the clip and twice the mirror's difference on the other. DISABLED_ProjectionSpectrumWallBalance
// measures those (docs/cavity_results.md, "The wall balance's clip halved").
void CheckWallBalance(const char *re, const char *extra)
{
  const std::string o = std::string("-scene cavity -dx 0.1 ") + re + " -eulerian -eulerian_convection remesh -remesh_limit 0 -dummy_tangential_curvature_source pressure -projection_filter 0 " + extra;
  const Radii       r = Measure(o.c_str(), 150, 0.02);
  EXPECT_LE(r.S, 1 + 1e-9) << o;
}
TEST(ProjectionSpectrum, WallBalanceRemeshedStepRe100) { CheckWallBalance("-re 100", ""); }
TEST(ProjectionSpectrum, WallBalanceRemeshedStepRe1000)
{
  CheckWallBalance("-re 1000", "");
  CheckWallBalance("-re 1000", "-ppe_divergence_relaxation_cfl 0.2");
}
// The previous bound, K = 1, and the case file's configuration at dx = 0.05 (1 rank: 13.5 min).
TEST(DISABLED_ProjectionSpectrumWallBalance, ClipOneRe1000)
{
  const std::string o = "-scene cavity -dx 0.1 -re 1000 -eulerian -eulerian_convection remesh -remesh_limit 0 -dummy_tangential_curvature_source pressure -projection_filter 0 -dummy_tangential_curvature_clip 1";
  Measure(o.c_str(), 150, 0.02);
  Measure((o + " -ppe_divergence_relaxation_cfl 0.2").c_str(), 150, 0.02);
}
TEST(DISABLED_ProjectionSpectrumWallBalance, FixedCaseFileCoarse)
{
  const std::string o = "-scene cavity -dx 0.05 -eulerian -eulerian_convection remesh -remesh_limit 0 -singular_subtraction -singular_radius 0.2 -singular_taper 0.45"
                        " -dummy_tangential_curvature_source pressure -projection_filter 0 -ppe_divergence_relaxation_cfl 0.2";
  for (const char *k : {"0.5", "1"}) {
    Measure((o + " -re 1000 -dummy_tangential_curvature_clip " + k).c_str(), 150, 0.01);
    Measure((o + " -re 1000 -dummy_tangential_curvature_clip " + k).c_str(), 4000, 0.01);
  }
  Measure((o + " -re 100").c_str(), 150, 0.01);
}
