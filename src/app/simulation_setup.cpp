// Setting up a run: options, scene, particles, physics terms and solvers; restart.
#include <gfdmix/app/simulation.hpp>
#include <gfdmix/core/log_events.hpp>
#include <gfdmix/core/options.hpp>
#include <gfdmix/gfd/kernel.hpp>
#include <gfdmix/parallel/migrate.hpp>
#include <gfdmix/io/snapshot_reader.hpp>
#include <string>

namespace gfdmix {

template <int Dim>
PetscErrorCode Simulation<Dim>::setUp(MPI_Comm comm)
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogStagePush(ev->setup));
  comm_ = comm;
  PetscCallMPI(MPI_Comm_rank(comm, &rank_));
  PetscCallMPI(MPI_Comm_size(comm, &size_));
  PetscCall(readRunOptions());
  PetscCall(buildPhysics());
  PetscCall(setUpSolvers());
  PetscCall(checkOptionCombinations());
  PetscCall(EnsureOutputDir(comm_, opt_.outputDir));
  PetscCall(createCloud());
  PetscCall(printStartUp());
  wallStart_ = MPI_Wtime(); // run() restarts the clock; this covers steps driven without it
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The run-control options (the scene and every solver part read their own).
template <int Dim>
PetscErrorCode Simulation<Dim>::readRunOptions()
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm_, nullptr, "gfdmix run control", "gfdmix");
  PetscCall(PetscOptionsString("-scene", "Scene to run", "gfdmix", opt_.scene, opt_.scene, sizeof(opt_.scene), nullptr));
  PetscCall(PetscOptionsString("-restart", "Continue from this snapshot file, or from the newest snapshot of this output folder", "gfdmix", opt_.restart, opt_.restart, sizeof(opt_.restart), nullptr));
  PetscCall(PetscOptionsString("-output_dir", "Folder for snapshots and the XDMF series", "gfdmix", opt_.outputDir, opt_.outputDir, sizeof(opt_.outputDir), nullptr));
  PetscCall(GfdOptionsRangeReal("-t_end", "Simulated end time [s]", &opt_.tEnd, 0, Bound::Closed, 1e9, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-output_interval", "Simulated time between snapshots [s]", &opt_.outputInterval, 0, Bound::Open, 1e9, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeInt("-max_steps", "Stop after this many steps (-1: no limit)", &opt_.maxSteps, -1, PETSC_MAX_INT, nullptr));
  PetscCall(GfdOptionsRangeInt("-monitor_interval", "Steps between progress lines", &opt_.monitorInterval, 1, PETSC_MAX_INT, nullptr));
  PetscCall(GfdOptionsRangeInt("-rebalance_interval", "Neighbour rebuilds between METIS repartitions", &opt_.rebalanceInterval, 1, PETSC_MAX_INT, nullptr));
  PetscCall(PetscOptionsBool("-reuse_operators", "Keep the GFD fits, and the PPE matrix with its preconditioner when the pressure is not density-weighted, while no particle has moved since they were built (fixed particles); false rebuilds them at every step", "gfdmix", opt_.reuseOperators, &opt_.reuseOperators, nullptr));
  PetscCall(GfdOptionsRangeReal("-skin", "Neighbour-list skin in units of h (lists are rebuilt after a move of skin/2)", &opt_.skin, 0, Bound::Closed, 3, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-wall_gap", "Closest approach of a fluid particle to a wall, in units of dx", &opt_.wallGap, 0, Bound::Closed, 0.5, Bound::Open, nullptr));
  PetscCall(GfdOptionsRangeReal("-speed_limit", "Stop when a particle is faster than this many reference speeds", &opt_.speedLimit, 1, Bound::Open, 1e6, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-max_wall_time", "Stop with a snapshot before this many seconds of wall time, leaving room for one more step and snapshot (0: no limit)", &opt_.maxWallTime, 0, Bound::Closed, 1e9, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-steady_tol", "Stop when |dKE/dt|/KE over the last second falls below this (0: never)", &opt_.steadyTol, 0, Bound::Closed, 1, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeInt("-gfd_order", "Consistency order of the GFD operators: 1 (the paper's renormalised eqs. 9-13) or 2 (least-squares quadratic fit)", &opt_.gfdOrder, 1, 2, nullptr));
  PetscCall(GfdOptionsTwoWay("-projection_gradient", "Gradient of the projection (velocity correction, PPE divergence and wall rows): renormalised (eq. 9) or from the quadratic least-squares fit; the PPE Laplacian stays eq. 13", "renormalised", "fit", &opt_.projectionFit));
  PetscCall(GfdOptionsTwoWay("-viscous_laplacian", "Laplacian of the viscous term: the paper's eq. 13 or the quadratic least-squares fit's (exact for quadratics on any cloud); the PPE keeps eq. 13", "paper", "fit", &opt_.viscousFit));
  PetscCall(GfdOptionsRangeReal("-pressure_increment", "Share theta of the previous pressure gradient in the predictor; the PPE then solves for the increment and p = theta p_old + phi (0: the paper's non-incremental projection, 1: incremental)", &opt_.pressureIncrement, 0, Bound::Closed, 1, Bound::Closed, nullptr));
  {
    const char *kinds[] = {"velocity", "increment", "hybrid"};
    PetscCall(PetscOptionsEList("-ppe_wall_rhs", "Source of the wall and inner-dummy PPE rows: the fluid-neighbour divergence of u* (velocity), of the predictor's change u* - u (increment), or increment except where the support holds a jump of the wall velocity (hybrid)", "gfdmix", kinds, 3, kinds[opt_.wallRhs], &opt_.wallRhs, nullptr));
  }
  PetscCall(GfdOptionsRangeReal("-ppe_divergence_relaxation", "Time [s] over which the fluid rows remove the divergence the velocity carries into a step (on a moving cloud, the divergence it has on the moved stencils); the predictor's change is projected in full. 0: all of it in each step, the paper's projection", &opt_.divergenceRelaxation, 0, Bound::Closed, 1e9, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-ppe_divergence_relaxation_cfl", "-ppe_divergence_relaxation given as C dx / U, the step of CFL number C at the initial spacing and the scene's reference speed, so that it scales with the spacing (0: as given)", &opt_.relaxationCfl, 0, Bound::Closed, 10, Bound::Closed, nullptr));
  PetscCall(GfdOptionsTwoWay("-dummy_tangential_curvature_pressure", "With -dummy_tangential_curvature_source pressure: the pressure the wall's balance reads, the projection's (full) or a second solve's for the predictor's change D(u* - u)/dt alone (predictor), without the part that removes the divergence the velocity carries in, which grows as 1/dt", "full", "predictor", &opt_.balancePredictor));
  PetscCall(GfdOptionsRangeInt("-ppe_passes", "Projections per step: each further pass projects the corrected velocity again with the same PPE matrix", &opt_.ppePasses, 1, 5, nullptr));
  PetscCall(GfdOptionsTwoWay("-position_update", "Velocity that moves the particles over a step: the projected new velocity u^{n+1} (the paper) or the trapezoid (u^n + u^{n+1}) / 2, second order in the positions", "new", "trapezoid", &opt_.trapezoid));
  PetscCall(PetscOptionsBool("-eulerian", "Hold the particles fixed and add the convective term (a diagnostic frame; the paper's scheme is Lagrangian)", "gfdmix", opt_.eulerian, &opt_.eulerian, nullptr));
  PetscCall(GfdOptionsTwoWay("-eulerian_convection", "Convection on fixed particles: central (-(u . grad) u as a term, forward Euler: unstable at Re = 1000) or remesh (the Lagrangian step, then the velocity re-sampled at the nodes from the quadratic fit at the departure points x - dt u: moving the particles and shifting them back)", "central", "remesh", &opt_.remesh));
  PetscCall(GfdOptionsTwoWay("-remesh_centre", "With -eulerian_convection remesh: the fit that re-samples the velocity is centred at the particle (Taylor from u_i) or at the departure point (moving least squares)", "particle", "departure", &remeshAboutDeparture_));
  PetscCall(GfdOptionsRangeInt("-remesh_degree", "With -eulerian_convection remesh: degree of that fit (particle: 2 the stored quadratic, 3-4 refitted at every step; departure: 1-4)", &remeshDegree_, 1, 4, nullptr));
  PetscCall(GfdOptionsRangeReal("-remesh_limit_reach", "With -remesh_limit: radius about the departure point, in units of h, of the neighbours whose range clips the re-sampled velocity", &remeshReach_, 0.5, Bound::Closed, 3.0, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-remesh_limit_radius", "With -remesh_limit: clip only the fluid particles within this distance of a singular corner (0: every particle)", &remeshLimitRadius_, 0.0, Bound::Closed, 10.0, Bound::Closed, nullptr));
  PetscCall(GfdOptionsTwoWay("-remesh_departure", "With -eulerian_convection remesh: departure point x - dt u(x) (euler) or x - dt u(x - dt/2 u(x)) (midpoint, second order in the trajectory; the midpoint velocity from the same fit)", "euler", "midpoint", &remeshMidpoint_));
  PetscCall(PetscOptionsBool("-remesh_limit", "With -eulerian_convection remesh: clip each re-sampled velocity to the range of the neighbours near its departure point", "gfdmix", remeshLimit_, &remeshLimit_, nullptr));
  PetscCall(GfdOptionsRangeInt("-frozen_spectrum", "After the run, estimate the outermost eigenvalues of the frozen-particle projection and step about the final state with this many Arnoldi steps at most (0: no probe)", &opt_.spectrumSteps, 0, 100000, nullptr));
  PetscCall(GfdOptionsRangeReal("-frozen_spectrum_dt", "Time step of that probe (0: the run's last step)", &opt_.spectrumDt, 0, Bound::Closed, 1e9, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeInt("-frozen_spectrum_basis", "Krylov vectors that probe holds before a thick restart keeps half of them (0: never restart, memory and work per step growing with the steps; else at least 4)", &opt_.spectrumBasis, 0, 100000, nullptr));
  PetscCheck(opt_.spectrumBasis == 0 || opt_.spectrumBasis >= 4, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-frozen_spectrum_basis %" PetscInt_FMT ": give 0 (never restart) or at least 4 vectors", opt_.spectrumBasis);
  PetscCall(GfdOptionsRangeReal("-frozen_spectrum_tol", "Stop the probe's Arnoldi iteration once the residual of the outermost Ritz pair is below this", &opt_.spectrumTol, 0, Bound::Open, 1, Bound::Open, nullptr));
  PetscOptionsEnd();
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The scene, its fields and the physics terms it names: nothing else is constructed or allocated.
template <int Dim>
PetscErrorCode Simulation<Dim>::buildPhysics()
{
  PetscFunctionBeginUser;
  PetscCall(CreateScene<Dim>(opt_.scene, &scene_));
  PetscCall(scene_->setFromOptions(comm_));
  if (opt_.relaxationCfl > 0) {
    PetscCheck(opt_.divergenceRelaxation == 0, comm_, PETSC_ERR_ARG_INCOMP, "-ppe_divergence_relaxation %g and -ppe_divergence_relaxation_cfl %g: give one of the two",
               (double)opt_.divergenceRelaxation, (double)opt_.relaxationCfl);
    opt_.divergenceRelaxation = opt_.relaxationCfl * scene_->spacing() / scene_->referenceSpeed();
  }
  h_       = scene_->smoothingLength();
  support_ = kKernelSupport * h_;
  PetscCall(scene_->registerFields(ps_));
  PetscCall(mirror_.setFromOptions(comm_));
  PetscCall(mirror_.registerFields(ps_));
  vel_    = ps_.fieldIndex("velocity");
  p_      = ps_.fieldIndex("pressure");
  normal_ = ps_.fieldIndex("normal");
  PetscCall(ps_.registerField("divergence", 1, true, &div_)); // after projection: a user's first check
  if (opt_.divergenceRelaxation > 0 && opt_.eulerian && opt_.remesh) { // the next step relaxes it: written, so a restart continues exactly
    PetscCall(ps_.registerField("relaxed_divergence", 1, true, &res_));
    ps_.field(res_).restartFrom = "divergence";
  }
  if (opt_.pressureIncrement > 0) PetscCall(ps_.registerField("pressure_increment", 1, false, &phi_)); // the PPE's unknown, kept for its warm start
  if (opt_.balancePredictor && mirror_.balanceFromPressure()) { // the next step's dummies read it: written, so a restart continues exactly
    PetscCall(ps_.registerField("balance_pressure", 1, true, &pb_));
    ps_.field(pb_).restartFrom = "pressure";
  }
  PetscCheck(vel_ >= 0 && p_ >= 0, comm_, PETSC_ERR_PLIB, "Scene %s must register 'velocity' and 'pressure'", scene_->name());
  std::vector<std::string> termNames = scene_->termNames();
  if (opt_.eulerian && !opt_.remesh) termNames.push_back("convection");
  for (const auto &name : termNames) {
    std::unique_ptr<Term<Dim>> term;
    PetscCall(CreateTerm<Dim>(name, scene_->termParameters(), &term));
    PetscCall(term->registerFields(ps_));
    terms_.push_back(std::move(term));
  }
  PetscCall(collectTermHooks());
  gravity_ = scene_->termParameters().gravity;
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Each solver part reads its own options (prefix and all) before the particles exist.
template <int Dim>
PetscErrorCode Simulation<Dim>::setUpSolvers()
{
  PetscFunctionBeginUser;
  PetscCall(timeStep_.setFromOptions(comm_));
  PetscCall(shifting_.setFromOptions(comm_));
  PetscCall(ppe_.setUp(comm_));
  PetscCall(exact_.setFromOptions(comm_));
  PetscCall(corner_.setFromOptions(comm_));
  PetscCall(corner_.setUp(comm_, *scene_, mirror_, scene_->termParameters().nu));
  mirror_.setMomentumBalance(pb_ >= 0 ? pb_ : p_, scene_->termParameters().nu);
  PetscCall(orth_.setFromOptions(comm_, scene_->spacing()));
  PetscCall(filter_.setFromOptions(comm_));
  filter_.setWalls(scene_->fluidRegion());
  wallVel_ = ps_.fieldIndex("wall_velocity");
  if (ps_.fieldIndex("wall_layer") >= 0) ppe_.setWallLayers(ps_.fieldIndex("wall_layer"), scene_->wallLayers());
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Options that cannot be combined, refused before any particle is made.
template <int Dim>
PetscErrorCode Simulation<Dim>::checkOptionCombinations()
{
  PetscFunctionBeginUser;
  PetscCheck(!(opt_.pressureIncrement > 0 && gravity_.norm() > 0), comm_, PETSC_ERR_SUP,
             "-pressure_increment %g with -gravity: the old pressure travels with the particles, but its hydrostatic part belongs to the old positions; use -pressure_increment 0",
             (double)opt_.pressureIncrement);
  PetscCheck(!(opt_.eulerian && opt_.trapezoid), comm_, PETSC_ERR_ARG_INCOMP, "-position_update trapezoid moves particles, and -eulerian holds them fixed; use -position_update new");
  PetscCheck(opt_.eulerian || !opt_.remesh, comm_, PETSC_ERR_ARG_INCOMP, "-eulerian_convection remesh needs -eulerian: moving particles are convected by moving them");
  SingularFlow<Dim> corner;
  PetscCheck(remeshLimitRadius_ == 0 || (opt_.remesh && remeshLimit_ && scene_->singularFlow(scene_->fluidRegion().lo, &corner)), comm_, PETSC_ERR_ARG_INCOMP,
             "-remesh_limit_radius %g needs -eulerian_convection remesh with -remesh_limit and a scene with singular corners (scene %s)", (double)remeshLimitRadius_, scene_->name());
  PetscCheck(opt_.remesh || !remeshMidpoint_, comm_, PETSC_ERR_ARG_INCOMP, "-remesh_departure midpoint needs -eulerian_convection remesh");
  PetscCheck(opt_.remesh || (remeshDegree_ == 2 && !remeshAboutDeparture_), comm_, PETSC_ERR_ARG_INCOMP, "-remesh_degree %" PetscInt_FMT " -remesh_centre %s needs -eulerian_convection remesh", remeshDegree_, remeshAboutDeparture_ ? "departure" : "particle");
  PetscCheck(remeshAboutDeparture_ || remeshDegree_ >= 2, comm_, PETSC_ERR_ARG_OUTOFRANGE, "-remesh_degree %" PetscInt_FMT " with -remesh_centre particle: accepted 2 to 4 (a Taylor step from u_i needs the curvature)", remeshDegree_);
  PetscCheck(!(opt_.eulerian && conserved_ >= 0), comm_, PETSC_ERR_SUP, "-eulerian holds the particles fixed but does not advect %s's field; run the mixture in the Lagrangian frame", conservedName_);
  PetscCheck(!orth_.active() || opt_.eulerian, comm_, PETSC_ERR_ARG_INCOMP,
             "-projection %s needs -eulerian: its divergence -G^T is consistent on a lattice, not on the disordered cloud of moving particles (docs/walls.md)", orth_.name());
  PetscCheck(!orth_.active() || !(exact_.active() || corner_.active() || weightTerm_ || opt_.ppePasses > 1 || opt_.pressureIncrement > 0),
             comm_, PETSC_ERR_SUP,
             "-projection %s replaces the PPE: it does not combine with -ppe_exact_rows, -singular_subtraction, -ppe_passes > 1, -pressure_increment > 0 or a mixture; use -projection approximate", orth_.name());
  PetscCheck(!(opt_.divergenceRelaxation > 0 && exact_.active()), comm_, PETSC_ERR_SUP,
             "-ppe_divergence_relaxation %g with -ppe_exact_rows: their corner divergence is removed in each step; use -ppe_divergence_relaxation 0",
             (double)opt_.divergenceRelaxation);
  PetscCheck(!(weightTerm_ && corner_.active()), comm_, PETSC_ERR_SUP, "-singular_subtraction is single-phase only (the subtracted Stokes flow has one viscosity)");
  PetscCheck(!opt_.balancePredictor || mirror_.balanceFromPressure(), comm_, PETSC_ERR_ARG_INCOMP,
             "-dummy_tangential_curvature_pressure predictor needs -dummy_tangential_curvature_source pressure (it is the pressure that balance reads)");
  PetscCheck(!(opt_.balancePredictor && (orth_.active() || exact_.active() || opt_.pressureIncrement > 0 || opt_.ppePasses > 1)), comm_, PETSC_ERR_SUP,
             "-dummy_tangential_curvature_pressure predictor needs the paper's one-pass projection of p itself: not with -projection orthogonal/symmetric, -ppe_exact_rows, -pressure_increment > 0 or -ppe_passes > 1");
  PetscCheck(!(weightTerm_ && mirror_.balanceFromPressure()), comm_, PETSC_ERR_SUP, "-dummy_tangential_curvature_source pressure is single-phase only (the wall's balance nu u_t,nn = dp/dt has one viscosity); use -dummy_tangential_curvature_source fit");
  PetscCheck(!exact_.active() || wallVel_ >= 0, comm_, PETSC_ERR_PLIB, "-ppe_exact_rows needs the 'wall_velocity' field");
  PetscCheck(opt_.wallRhs != 2 || wallVel_ >= 0, comm_, PETSC_ERR_SUP, "-ppe_wall_rhs hybrid needs the wall velocities of the mirror (-dummy_mirror 1)");
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The scene's particles, the wall mirror, the restart state, and the first decomposition.
template <int Dim>
PetscErrorCode Simulation<Dim>::createCloud()
{
  PetscFunctionBeginUser;
  PetscCall(scene_->createParticles(ps_, rank_, size_));
  PetscCall(setUpResolution());
  PetscCheck(!orth_.active() || hField_ < 0, comm_, PETSC_ERR_SUP, "-projection %s takes every particle's volume equal: not on a graded cloud (-refine_levels 0)", orth_.name());
  PetscCall(mirror_.setUp(comm_, *scene_, ps_, vel_, h_, hField_ >= 0 ? ps_.data(hField_) : nullptr));
  if (opt_.restart[0]) PetscCall(restart());
  PetscCall(decomp_.setUp(comm_, scene_->domain(), support_ * (1 + opt_.skin / kKernelSupport)));
  PetscCall(decomp_.balance(ps_));
  PetscCall(Migrate(decomp_, ps_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// What a user checks at start-up: the scene, the particle counts, the terms and fields built, the PPE solver.
template <int Dim>
PetscErrorCode Simulation<Dim>::printStartUp()
{
  PetscFunctionBeginUser;
  PetscCall(scene_->view(comm_));
  PetscInt counts[3];
  PetscCall(countParticles(counts));
  PetscCall(PetscPrintf(comm_, "Particles: %" PetscInt_FMT " fluid, %" PetscInt_FMT " wall, %" PetscInt_FMT " dummy on %d rank(s)\n", counts[0], counts[1], counts[2], size_));
  PetscCall(PetscPrintf(comm_, "Physics terms built:"));
  for (const auto &t : terms_) PetscCall(PetscPrintf(comm_, " %s", t->name()));
  PetscCall(PetscPrintf(comm_, "\nFields allocated:"));
  for (int f = 0; f < ps_.numFields(); ++f) PetscCall(PetscPrintf(comm_, " %s(%d)", ps_.field(f).name.c_str(), ps_.field(f).ncomp));
  KSPType kt;
  PC      pc;
  PCType  pt;
  PetscCall(KSPGetType(ppe_.ksp(), &kt));
  PetscCall(KSPGetPC(ppe_.ksp(), &pc));
  PetscCall(PCGetType(pc, &pt));
  PetscCall(PetscPrintf(comm_, "\nPPE solver: KSP %s, PC %s, warm start %s; output to %s\n", kt, pt, ppe_.warmStart() ? "on" : "off", opt_.outputDir));
  if (opt_.divergenceRelaxation > 0)
    PetscCall(PetscPrintf(comm_, "PPE divergence relaxation: tau %g s, relaxing %s\n", (double)opt_.divergenceRelaxation,
                          res_ >= 0 ? "what every row left after the last projection" : "the divergence carried onto the moved cloud, on fluid rows"));
  if (filter_.active()) PetscCall(PetscPrintf(comm_, "Projection filter: u -= %g h^4 L(L u) after each projection%s\n", (double)filter_.strength(), filter_.wallBand() > 0 ? "; wall-normal component only near walls" : ""));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Continues a run: the scene has created its particles (walls, dummies and their constant fields);
// the snapshot supplies positions, velocities, pressures, the step and the time. The XDMF series of
// the output folder is reloaded so it goes on from the restart time.
template <int Dim>
PetscErrorCode Simulation<Dim>::restart()
{
  std::string file;
  PetscFunctionBeginUser;
  PetscCall(ResolveRestartFile(opt_.restart, &file));
  PetscCall(ReadSnapshot<Dim>(comm_, file, ps_, &stepCount_, &t_));
  PetscCall(xdmf_.load(opt_.outputDir));
  tStart_ = t_;
  PetscCall(PetscPrintf(comm_, "Restart from %s: step %" PetscInt_FMT ", t = %g\n", file.c_str(), stepCount_, (double)t_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Simulation<Dim>::collectTermHooks()
{
  PetscFunctionBeginUser;
  for (auto &t : terms_) {
    if (t->weightsPressure()) {
      PetscCheck(!weightTerm_, comm_, PETSC_ERR_SUP, "Terms %s and %s both weight the pressure", weightTerm_->name(), t->name());
      weightTerm_ = t.get();
    }
    t->wallExtendedFields(&wallExtended_);
    t->shiftedFields(&shifted_);
    const char *name = "";
    const int   f    = t->conservedField(&name);
    if (f >= 0) conserved_ = f, conservedName_ = name;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

// A graded cloud (the scene registered smoothing_length): the smallest h sets the time step. Only
// fixed particles can keep the grading for now: moving ones would carry fine particles out of the
// refined region, which needs splitting and merging (not built), and the shifting assumes one
// spacing. The mixture, which needs moving particles, is refused with -eulerian already.
template <int Dim>
PetscErrorCode Simulation<Dim>::setUpResolution()
{
  PetscFunctionBeginUser;
  hField_ = ps_.fieldIndex("smoothing_length");
  hMin_   = h_;
  if (hField_ < 0) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCheck(opt_.eulerian, comm_, PETSC_ERR_SUP, "A graded or stretched cloud (scene option -refine_levels > 0 or -stretch > 0) needs -eulerian: moving particles would leave the refined region, and splitting and merging them is not built");
  PetscReal lo = h_;
  for (PetscInt i = 0; i < ps_.numOwned(); ++i) {
    const PetscReal hi = ps_.data(hField_)[i];
    PetscCheck(hi > 0 && hi <= h_ * (1 + 1e-12), PETSC_COMM_SELF, PETSC_ERR_PLIB, "Particle gid %" PetscInt_FMT " has smoothing length %g outside (0, %g]", ps_.gid[i], (double)hi, (double)h_);
    lo = std::min(lo, hi);
  }
  PetscCallMPI(MPI_Allreduce(&lo, &hMin_, 1, MPIU_REAL, MPI_MIN, comm_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template PetscErrorCode Simulation<2>::setUp(MPI_Comm);
template PetscErrorCode Simulation<2>::readRunOptions();
template PetscErrorCode Simulation<2>::buildPhysics();
template PetscErrorCode Simulation<2>::setUpSolvers();
template PetscErrorCode Simulation<2>::checkOptionCombinations();
template PetscErrorCode Simulation<2>::createCloud();
template PetscErrorCode Simulation<2>::printStartUp();
template PetscErrorCode Simulation<2>::restart();
template PetscErrorCode Simulation<2>::collectTermHooks();
template PetscErrorCode Simulation<2>::setUpResolution();

} // namespace gfdmix
