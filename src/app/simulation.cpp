// The time loop of the incompressible GFD projection scheme (paper eqs. 20-22).
#include <gfdmix/app/simulation.hpp>
#include <gfdmix/core/log_events.hpp>
#include <gfdmix/core/options.hpp>
#include <gfdmix/gfd/kernel.hpp>
#include <gfdmix/parallel/migrate.hpp>
#include <gfdmix/solver/remesh.hpp>
#include <gfdmix/solver/wall_jump.hpp>
#include <gfdmix/io/snapshot_reader.hpp>
#include <cmath>
#include <cstdio>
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
  PetscOptionsBegin(comm, nullptr, "gfdmix run control", "gfdmix");
  PetscCall(PetscOptionsString("-scene", "Scene to run", "gfdmix", opt_.scene, opt_.scene, sizeof(opt_.scene), nullptr));
  PetscCall(PetscOptionsString("-restart", "Continue from this snapshot file, or from the newest snapshot of this output folder", "gfdmix", opt_.restart, opt_.restart, sizeof(opt_.restart), nullptr));
  PetscCall(PetscOptionsString("-output_dir", "Folder for snapshots and the XDMF series", "gfdmix", opt_.outputDir, opt_.outputDir, sizeof(opt_.outputDir), nullptr));
  PetscCall(GfdOptionsRangeReal("-t_end", "Simulated end time [s]", &opt_.tEnd, 0, Bound::Closed, 1e9, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-output_interval", "Simulated time between snapshots [s]", &opt_.outputInterval, 0, Bound::Open, 1e9, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeInt("-max_steps", "Stop after this many steps (-1: no limit)", &opt_.maxSteps, -1, PETSC_MAX_INT, nullptr));
  PetscCall(GfdOptionsRangeInt("-monitor_interval", "Steps between progress lines", &opt_.monitorInterval, 1, PETSC_MAX_INT, nullptr));
  PetscCall(GfdOptionsRangeInt("-rebalance_interval", "Neighbour rebuilds between METIS repartitions", &opt_.rebalanceInterval, 1, PETSC_MAX_INT, nullptr));
  PetscCall(GfdOptionsRangeReal("-skin", "Neighbour-list skin in units of h (lists are rebuilt after a move of skin/2)", &opt_.skin, 0, Bound::Closed, 3, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-wall_gap", "Closest approach of a fluid particle to a wall, in units of dx", &opt_.wallGap, 0, Bound::Closed, 0.5, Bound::Open, nullptr));
  PetscCall(GfdOptionsRangeReal("-speed_limit", "Stop when a particle is faster than this many reference speeds", &opt_.speedLimit, 1, Bound::Open, 1e6, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-max_wall_time", "Stop with a snapshot before this many seconds of wall time, leaving room for one more step and snapshot (0: no limit)", &opt_.maxWallTime, 0, Bound::Closed, 1e9, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-steady_tol", "Stop when |dKE/dt|/KE over the last second falls below this (0: never)", &opt_.steadyTol, 0, Bound::Closed, 1, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeInt("-gfd_order", "Consistency order of the GFD operators: 1 (the paper's renormalised eqs. 9-13) or 2 (least-squares quadratic fit)", &opt_.gfdOrder, 1, 2, nullptr));
  {
    const char *grads[] = {"renormalised", "fit"};
    PetscInt    grad    = opt_.projectionFit ? 1 : 0;
    PetscCall(PetscOptionsEList("-projection_gradient", "Gradient of the projection (velocity correction, PPE divergence and wall rows): renormalised (eq. 9) or from the quadratic least-squares fit; the PPE Laplacian stays eq. 13", "gfdmix", grads, 2, grads[grad], &grad, nullptr));
    opt_.projectionFit = grad == 1 ? PETSC_TRUE : PETSC_FALSE;
  }
  {
    const char *laps[] = {"paper", "fit"};
    PetscInt    lap    = opt_.viscousFit ? 1 : 0;
    PetscCall(PetscOptionsEList("-viscous_laplacian", "Laplacian of the viscous term: the paper's eq. 13 or the quadratic least-squares fit's (exact for quadratics on any cloud); the PPE keeps eq. 13", "gfdmix", laps, 2, laps[lap], &lap, nullptr));
    opt_.viscousFit = lap == 1 ? PETSC_TRUE : PETSC_FALSE;
  }
  PetscCall(GfdOptionsRangeReal("-pressure_increment", "Share theta of the previous pressure gradient in the predictor; the PPE then solves for the increment and p = theta p_old + phi (0: the paper's non-incremental projection, 1: incremental)", &opt_.pressureIncrement, 0, Bound::Closed, 1, Bound::Closed, nullptr));
  {
    const char *kinds[] = {"velocity", "increment", "hybrid"};
    PetscCall(PetscOptionsEList("-ppe_wall_rhs", "Source of the wall and inner-dummy PPE rows: the fluid-neighbour divergence of u* (velocity), of the predictor's change u* - u (increment), or increment except where the support holds a jump of the wall velocity (hybrid)", "gfdmix", kinds, 3, kinds[opt_.wallRhs], &opt_.wallRhs, nullptr));
  }
  PetscCall(GfdOptionsRangeReal("-ppe_divergence_relaxation", "Time [s] over which the fluid rows remove the divergence the velocity carries into a step (on a moving cloud, the divergence it has on the moved stencils); the predictor's change is projected in full. 0: all of it in each step, the paper's projection", &opt_.divergenceRelaxation, 0, Bound::Closed, 1e9, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeInt("-ppe_passes", "Projections per step: each further pass projects the corrected velocity again with the same PPE matrix", &opt_.ppePasses, 1, 5, nullptr));
  {
    const char *upd[] = {"new", "trapezoid"};
    PetscInt    k     = opt_.trapezoid ? 1 : 0;
    PetscCall(PetscOptionsEList("-position_update", "Velocity that moves the particles over a step: the projected new velocity u^{n+1} (the paper) or the trapezoid (u^n + u^{n+1}) / 2, second order in the positions", "gfdmix", upd, 2, upd[k], &k, nullptr));
    opt_.trapezoid = k == 1 ? PETSC_TRUE : PETSC_FALSE;
  }
  PetscCall(PetscOptionsBool("-eulerian", "Hold the particles fixed and add the convective term (a diagnostic frame; the paper's scheme is Lagrangian)", "gfdmix", opt_.eulerian, &opt_.eulerian, nullptr));
  {
    const char *conv[] = {"central", "remesh"};
    PetscInt    c      = opt_.remesh ? 1 : 0;
    PetscCall(PetscOptionsEList("-eulerian_convection", "Convection on fixed particles: central (-(u . grad) u as a term, forward Euler: unstable at Re = 1000) or remesh (the Lagrangian step, then the velocity re-sampled at the nodes from the quadratic fit at the departure points x - dt u: moving the particles and shifting them back)", "gfdmix", conv, 2, conv[c], &c, nullptr));
    opt_.remesh = c == 1 ? PETSC_TRUE : PETSC_FALSE;
  }
  {
    const char *centre[] = {"particle", "departure"};
    PetscInt    c        = remeshAboutDeparture_ ? 1 : 0;
    PetscCall(PetscOptionsEList("-remesh_centre", "With -eulerian_convection remesh: the fit that re-samples the velocity is centred at the particle (Taylor from u_i) or at the departure point (moving least squares)", "gfdmix", centre, 2, centre[c], &c, nullptr));
    remeshAboutDeparture_ = c == 1;
  }
  PetscCall(GfdOptionsRangeInt("-remesh_degree", "With -eulerian_convection remesh: degree of that fit (particle: 2 the stored quadratic, 3-4 refitted at every step; departure: 1-4)", &remeshDegree_, 1, 4, nullptr));
  PetscCall(PetscOptionsBool("-remesh_limit", "With -eulerian_convection remesh: clip each re-sampled velocity to the range of the neighbours near its departure point", "gfdmix", remeshLimit_, &remeshLimit_, nullptr));
  PetscOptionsEnd();

  PetscCall(CreateScene<Dim>(opt_.scene, &scene_));
  PetscCall(scene_->setFromOptions(comm));
  h_       = scene_->smoothingLength();
  support_ = kKernelSupport * h_;
  PetscCall(scene_->registerFields(ps_));
  PetscCall(mirror_.setFromOptions(comm));
  PetscCall(mirror_.registerFields(ps_));
  vel_    = ps_.fieldIndex("velocity");
  p_      = ps_.fieldIndex("pressure");
  normal_ = ps_.fieldIndex("normal");
  PetscCall(ps_.registerField("divergence", 1, true, &div_)); // after projection: a user's first check
  if (opt_.pressureIncrement > 0) PetscCall(ps_.registerField("pressure_increment", 1, false, &phi_)); // the PPE's unknown, kept for its warm start
  PetscCheck(vel_ >= 0 && p_ >= 0, comm, PETSC_ERR_PLIB, "Scene %s must register 'velocity' and 'pressure'", scene_->name());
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
  PetscCheck(!(opt_.pressureIncrement > 0 && gravity_.norm() > 0), comm, PETSC_ERR_SUP,
             "-pressure_increment %g with -gravity: the old pressure travels with the particles, but its hydrostatic part belongs to the old positions; use -pressure_increment 0",
             (double)opt_.pressureIncrement);
  PetscCheck(!(opt_.eulerian && opt_.trapezoid), comm, PETSC_ERR_ARG_INCOMP, "-position_update trapezoid moves particles, and -eulerian holds them fixed; use -position_update new");
  PetscCheck(opt_.eulerian || !opt_.remesh, comm, PETSC_ERR_ARG_INCOMP, "-eulerian_convection remesh needs -eulerian: moving particles are convected by moving them");
  PetscCheck(opt_.remesh || (remeshDegree_ == 2 && !remeshAboutDeparture_), comm, PETSC_ERR_ARG_INCOMP, "-remesh_degree and -remesh_centre need -eulerian_convection remesh");
  PetscCheck(remeshAboutDeparture_ || remeshDegree_ >= 2, comm, PETSC_ERR_ARG_OUTOFRANGE, "-remesh_degree %" PetscInt_FMT " with -remesh_centre particle: accepted 2 to 4 (a Taylor step from u_i needs the curvature)", remeshDegree_);
  PetscCheck(!(opt_.eulerian && conserved_ >= 0), comm, PETSC_ERR_SUP, "-eulerian holds the particles fixed but does not advect %s's field; run the mixture in the Lagrangian frame", conservedName_);
  PetscCall(timeStep_.setFromOptions(comm));
  PetscCall(shifting_.setFromOptions(comm));
  PetscCall(ppe_.setUp(comm));
  PetscCall(exact_.setFromOptions(comm));
  PetscCall(corner_.setFromOptions(comm));
  PetscCall(corner_.setUp(comm, *scene_, mirror_, scene_->termParameters().nu));
  PetscCall(orth_.setFromOptions(comm, scene_->spacing()));
  PetscCheck(!orth_.active() || opt_.eulerian, comm, PETSC_ERR_ARG_INCOMP,
             "-projection %s needs -eulerian: its divergence -G^T is consistent on a lattice, not on the disordered cloud of moving particles (docs/walls.md)", orth_.name());
  PetscCheck(!orth_.active() || !(exact_.active() || corner_.active() || weightTerm_ || opt_.ppePasses > 1 || opt_.pressureIncrement > 0),
             comm, PETSC_ERR_SUP,
             "-projection %s replaces the PPE: it does not combine with -ppe_exact_rows, -singular_subtraction, -ppe_passes > 1, -pressure_increment > 0 or a mixture; use -projection approximate", orth_.name());
  PetscCheck(!(opt_.divergenceRelaxation > 0 && (corner_.active() || exact_.active())), comm, PETSC_ERR_SUP,
             "-ppe_divergence_relaxation %g with -singular_subtraction or -ppe_exact_rows: their corner divergence is removed in each step; use -ppe_divergence_relaxation 0",
             (double)opt_.divergenceRelaxation);
  PetscCheck(!(weightTerm_ && corner_.active()), comm, PETSC_ERR_SUP, "-singular_subtraction is single-phase only (the subtracted Stokes flow has one viscosity)");
  wallVel_ = ps_.fieldIndex("wall_velocity");
  PetscCheck(!exact_.active() || wallVel_ >= 0, comm, PETSC_ERR_PLIB, "-ppe_exact_rows needs the 'wall_velocity' field");
  PetscCheck(opt_.wallRhs != 2 || wallVel_ >= 0, comm, PETSC_ERR_SUP, "-ppe_wall_rhs hybrid needs the wall velocities of the mirror (-dummy_mirror 1)");
  if (ps_.fieldIndex("wall_layer") >= 0) ppe_.setWallLayers(ps_.fieldIndex("wall_layer"), scene_->wallLayers());
  PetscCall(EnsureOutputDir(comm, opt_.outputDir));

  PetscCall(scene_->createParticles(ps_, rank_, size_));
  PetscCall(setUpResolution());
  PetscCheck(!orth_.active() || hField_ < 0, comm, PETSC_ERR_SUP, "-projection %s takes every particle's volume equal: not on a graded cloud (-refine_levels 0)", orth_.name());
  PetscCall(mirror_.setUp(comm, *scene_, ps_, vel_, h_, hField_ >= 0 ? ps_.data(hField_) : nullptr));
  if (opt_.restart[0]) PetscCall(restart());
  PetscCall(decomp_.setUp(comm, scene_->domain(), support_ * (1 + opt_.skin / kKernelSupport)));
  PetscCall(decomp_.balance(ps_));
  PetscCall(Migrate(decomp_, ps_));

  PetscCall(scene_->view(comm));
  PetscInt counts[3];
  PetscCall(countParticles(counts));
  PetscCall(PetscPrintf(comm, "Particles: %" PetscInt_FMT " fluid, %" PetscInt_FMT " wall, %" PetscInt_FMT " dummy on %d rank(s)\n", counts[0], counts[1], counts[2], size_));
  PetscCall(PetscPrintf(comm, "Physics terms built:"));
  for (const auto &t : terms_) PetscCall(PetscPrintf(comm, " %s", t->name()));
  PetscCall(PetscPrintf(comm, "\nFields allocated:"));
  for (int f = 0; f < ps_.numFields(); ++f) PetscCall(PetscPrintf(comm, " %s(%d)", ps_.field(f).name.c_str(), ps_.field(f).ncomp));
  KSPType kt;
  PC      pc;
  PCType  pt;
  PetscCall(KSPGetType(ppe_.ksp(), &kt));
  PetscCall(KSPGetPC(ppe_.ksp(), &pc));
  PetscCall(PCGetType(pc, &pt));
  PetscCall(PetscPrintf(comm, "\nPPE solver: KSP %s, PC %s, warm start %s; output to %s\n", kt, pt, ppe_.warmStart() ? "on" : "off", opt_.outputDir));
  wallStart_ = MPI_Wtime(); // run() restarts the clock; this covers steps driven without it
  PetscCall(PetscLogStagePop());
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

// Wall values of the fields the terms extend, then each term's beginStep.
template <int Dim>
PetscErrorCode Simulation<Dim>::beginTermStep()
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->termState, 0, 0, 0, 0));
  for (int f : wallExtended_) PetscCall(mirror_.applyEven(ps_, halo_, st_, ps_.data(f)));
  GfdOperators<Dim> op(ps_, st_);
  for (const auto &term : terms_) PetscCall(term->beginStep(termContext(op, 0)));
  PetscCall(PetscLogEventEnd(ev->termState, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Each term's endStep, after the projection and before the particles move.
template <int Dim>
PetscErrorCode Simulation<Dim>::endTermStep(PetscReal dt)
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->termState, 0, 0, 0, 0));
  GfdOperators<Dim> op(ps_, st_);
  for (const auto &term : terms_) PetscCall(term->endStep(termContext(op, dt), good_.data(vel_)));
  PetscCall(PetscLogEventEnd(ev->termState, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
TermContext<Dim> Simulation<Dim>::termContext(const GfdOperators<Dim> &op, PetscReal dt)
{
  return TermContext<Dim>{ps_, op, t_, dt, [this](double *a, int nc) { return halo_.refreshReals(a, nc); }};
}

// Total of the conserved scalar (volume fraction times particle volume) over the fluid, against its
// first value, and how many values the terms clipped since the last report.
template <int Dim>
PetscErrorCode Simulation<Dim>::reportConserved()
{
  PetscFunctionBeginUser;
  if (conserved_ < 0) PetscFunctionReturn(PETSC_SUCCESS);
  const double vol = std::pow(scene_->spacing(), Dim);
  double       loc[2] = {0, 0}, glob[2];
  for (PetscInt i = 0; i < ps_.numOwned(); ++i)
    if (isFluid(ps_.kind[i])) loc[0] += ps_.data(conserved_)[i] * vol;
  for (auto &t : terms_) loc[1] += static_cast<double>(t->takeLimitedCount());
  PetscCallMPI(MPI_Allreduce(loc, glob, 2, MPI_DOUBLE, MPI_SUM, comm_));
  if (conserved0_ < 0) conserved0_ = glob[0];
  limitedTotal_ += static_cast<PetscInt>(glob[1]);
  PetscCall(PetscPrintf(comm_, "t %9.4f %s %.10e (%+.3e relative to t = %g); values clipped to the admissible range: %" PetscInt_FMT " since the last report, %" PetscInt_FMT " in all\n",
                        (double)t_, conservedName_, glob[0], conserved0_ > 0 ? glob[0] / conserved0_ - 1 : 0.0, (double)tStart_, (PetscInt)glob[1], limitedTotal_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Simulation<Dim>::countParticles(PetscInt counts[3]) const
{
  PetscFunctionBeginUser;
  PetscInt local[3] = {0, 0, 0};
  for (PetscInt i = 0; i < ps_.numOwned(); ++i) local[ps_.kind[i]]++;
  PetscCallMPI(MPI_Allreduce(local, counts, 3, MPIU_INT, MPI_SUM, comm_));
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

template <int Dim>
double Simulation<Dim>::volumeAt(PetscInt i) const
{
  return std::pow(scene_->spacing() * hAt(i) / scene_->nominalSmoothingLength(), Dim);
}

// Verlet-style lists: migrate, rebuild the halo and the lists only after some particle moved more
// than half the skin; otherwise refresh ghost positions and fields through the existing plan.
template <int Dim>
PetscErrorCode Simulation<Dim>::updateNeighbours()
{
  PetscFunctionBeginUser;
  PetscReal moved = 0, movedAll = 0;
  if (xBuilt_.size() == static_cast<size_t>(ps_.numOwned()))
    for (PetscInt i = 0; i < ps_.numOwned(); ++i) moved = std::max(moved, (ps_.x[i] - xBuilt_[i]).norm());
  else moved = PETSC_MAX_REAL;
  PetscCallMPI(MPI_Allreduce(&moved, &movedAll, 1, MPIU_REAL, MPI_MAX, comm_));
  rebuilt_ = movedAll > 0.5 * opt_.skin * h_;
  const PetscReal radius = support_ + opt_.skin * h_;
  if (rebuilt_) {
    if (rebuilds_ > 0 && rebuilds_ % opt_.rebalanceInterval == 0) PetscCall(decomp_.balance(ps_));
    PetscCall(Migrate(decomp_, ps_));
    PetscCall(checkParticleCount());
    PetscCall(halo_.build(decomp_, ps_, radius));
    PetscCall(BuildNeighborList(ps_, radius, &nl_));
    if (hField_ >= 0) PruneNeighborList(ps_, ps_.data(hField_), h_, &nl_);
    xBuilt_.assign(ps_.x.begin(), ps_.x.begin() + ps_.numOwned());
    PetscCall(halo_.globalIndices(comm_, &rowIndex_));
    if (opt_.wallRhs > 0) markWallJumpRows(); // walls do not move: the rows change with the local order only
    ++rebuilds_;
  } else {
    PetscCall(halo_.refreshPositions(ps_));
    std::vector<int> changing;
    for (int f = 0; f < ps_.numFields(); ++f)
      if (!ps_.field(f).constant) changing.push_back(f);
    PetscCall(halo_.refresh(ps_, changing));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Simulation<Dim>::buildStencils()
{
  PetscFunctionBeginUser;
  PetscCall(BuildStencils(ps_, nl_, h_, &st_, static_cast<int>(opt_.gfdOrder), shifting_.needsQuadraticFit() || opt_.projectionFit || opt_.viscousFit || opt_.remesh,
                          hField_ >= 0 ? ps_.data(hField_) : nullptr));
  st_.gradientFromFit  = st_.gradientFromFit || opt_.projectionFit;
  st_.laplacianFromFit = st_.laplacianFromFit || opt_.viscousFit;
  PetscCall(checkStencils());
  PetscFunctionReturn(PETSC_SUCCESS);
}

// u* = u + dt * (sum of the terms' accelerations), eq. 20; wall and dummy particles keep their
// prescribed velocity.
template <int Dim>
PetscErrorCode Simulation<Dim>::predict(PetscReal dt)
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->predictor, 0, 0, 0, 0));
  const PetscInt    n = ps_.numOwned();
  GfdOperators<Dim> op(ps_, st_);
  TermContext<Dim>  ctx = termContext(op, dt);
  acc_.assign(static_cast<size_t>(n) * Dim, 0.0);
  for (auto &term : terms_) PetscCall(term->addAcceleration(ctx, ps_.data(vel_), acc_.data()));
  if (corner_.active() && !homogeneous_) corner_.addViscous(ps_, op, acc_.data());
  ustar_.assign(ps_.data(vel_), ps_.data(vel_) + ps_.numTotal() * Dim);
  // A uniform body force moves walls and dummies in u* too: u* is only read by the PPE's right-hand
  // side, and a uniform field must not look like a source on the wall rows' one-sided stencils. The
  // walls' pressure rows then carry n . gamma grad p = n . g (hydrostatic).
  for (PetscInt i = 0; i < n; ++i)
    for (int d = 0; d < Dim; ++d) ustar_[i * Dim + d] += dt * (isFluid(ps_.kind[i]) ? acc_[i * Dim + d] : gravity_[d]);
  PetscCall(subtractOldPressureGradient(dt));
  PetscCall(PetscLogEventEnd(ev->predictor, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// With -ppe_wall_rhs hybrid: the non-fluid rows whose support holds a jump of the wall velocity
// (the lid ends) keep the velocity form.
template <int Dim>
void Simulation<Dim>::markWallJumpRows()
{
  const PetscInt n = ps_.numOwned();
  jumpRow_.assign(n, 0);
  if (opt_.wallRhs != 2 || wallVel_ < 0) return;
  for (PetscInt i = 0; i < n; ++i) jumpRow_[i] = !isFluid(ps_.kind[i]) && SupportHoldsWallJump(ps_, nl_, i, hAt(i), ps_.data(wallVel_));
}

// u* -= theta dt grad p_old on fluid particles (-pressure_increment), then u* on the ghosts.
template <int Dim>
PetscErrorCode Simulation<Dim>::subtractOldPressureGradient(PetscReal dt)
{
  PetscFunctionBeginUser;
  const PetscInt n = ps_.numOwned();
  if (opt_.pressureIncrement > 0) {
    PetscCall(halo_.refreshReals(ps_.data(p_), 1));
    GfdOperators<Dim> op(ps_, st_);
    work_.resize(static_cast<size_t>(n) * Dim);
    op.weightedGradient(ps_.data(p_), pressureWeight(), work_.data());
    for (PetscInt i = 0; i < n; ++i)
      if (isFluid(ps_.kind[i]))
        for (int d = 0; d < Dim; ++d) ustar_[i * Dim + d] -= opt_.pressureIncrement * dt * work_[i * Dim + d];
  }
  PetscCall(halo_.refreshReals(ustar_.data(), Dim));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Right-hand side div(u*)/dt on Laplacian rows. Wall rows see only their fluid neighbours: the
// velocity jump between a moving lid and a fixed corner would otherwise act as a 1/dx source. With
// -ppe_wall_rhs increment (hybrid: away from wall-velocity jumps) they take the divergence of u* - u,
// so that they ask nothing of the velocity itself (docs/walls.md).
template <int Dim>
void Simulation<Dim>::ppeRightHandSide(PetscReal dt, const GfdOperators<Dim> &op, bool bodyForce)
{
  const PetscInt n = ps_.numOwned();
  rhs_.resize(n);
  work_.resize(n);
  const double *ud = ustar_.data();
  if (mirror_.mirrored() && !mirror_.mirroredInPpe()) { // the divergence sees dummies at the wall velocity
    uppe_.assign(ustar_.begin(), ustar_.end());
    mirror_.wallValues(ps_, uppe_.data(), homogeneous_);
    ud = uppe_.data();
  }
  op.divergence(ud, rhs_.data());
  if (opt_.wallRhs != 1) op.divergence(ud, work_.data(), true); // the velocity form, where rows keep it
  if (opt_.wallRhs > 0) {
    uppe_.assign(ustar_.begin(), ustar_.end());
    for (size_t k = 0; k < uppe_.size(); ++k) uppe_[k] -= ps_.data(vel_)[k];
    tau_.resize(n);
    op.divergence(uppe_.data(), tau_.data(), true);
    for (PetscInt i = 0; i < n; ++i)
      if (!jumpRow_[i]) work_[i] = tau_[i];
  }
  const Point<Dim> g = homogeneous_ || !bodyForce ? Point<Dim>::Zero() : gravity_; // -pressure_increment with gravity is refused
  for (PetscInt i = 0; i < n; ++i) {
    const bool lap = ppe_.laplacianRow(ps_, i);
    double     ng  = 0; // n . g on a Neumann row, scaled by 1/h as the row is
    for (int d = 0; !lap && d < Dim; ++d) ng += ps_.data(normal_)[i * Dim + d] * g[d] / hAt(i);
    rhs_[i] = !lap ? ng : (isFluid(ps_.kind[i]) ? rhs_[i] : work_[i]) / dt;
  }
  if (exact_.active() && exact_.singular() && !homogeneous_) {
    exact_.singularDivergence(ps_, st_, op, *scene_, ps_.data(wallVel_), &tau_);
    for (PetscInt i = 0; i < n; ++i) rhs_[i] -= tau_[i] / dt;
  }
  if (corner_.active() && !homogeneous_)
    for (PetscInt i = 0; i < n; ++i) rhs_[i] -= corner_.divergence()[i] / dt;
  relaxCarriedDivergence(dt, op, ud);
}

// -ppe_divergence_relaxation tau: the fluid rows' source D u* / dt becomes
// D (u* - u) / dt + D u / max(tau, dt). The velocity form removes, in every step, the divergence
// that u^n has on the stencils of the moved cloud. That is mostly the last projection's residual,
// which falls only as dt^0.55, so the correction per unit time grows as dt falls
// (docs/cavity_results.md, "What the projection carries from step to step"). With tau it is removed
// at a rate that does not depend on the step.
template <int Dim>
void Simulation<Dim>::relaxCarriedDivergence(PetscReal dt, const GfdOperators<Dim> &op, const double *ud)
{
  const PetscReal tau = opt_.divergenceRelaxation;
  if (tau <= dt) return; // 0 or a time no longer than the step: the paper's projection
  const PetscInt n = ps_.numOwned();
  const double  *u = ps_.data(vel_);
  carried_.resize(ps_.numTotal() * Dim);
  for (size_t k = 0; k < carried_.size(); ++k) carried_[k] = ud[k] - ustar_[k] + u[k]; // u, with u*'s wall values
  tau_.resize(n);
  op.divergence(carried_.data(), tau_.data());
  for (PetscInt i = 0; i < n; ++i)
    if (isFluid(ps_.kind[i]) && ppe_.laplacianRow(ps_, i)) rhs_[i] -= (1 / dt - 1 / tau) * tau_[i];
}

// PPE (eqs. 21-22) and velocity correction u = u* - dt grad p.
template <int Dim>
PetscErrorCode Simulation<Dim>::project(PetscReal dt)
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  const PetscInt    n = ps_.numOwned();
  GfdOperators<Dim> op(ps_, st_);
  if (orth_.active()) PetscCall(orth_.build(ps_, st_, op, mirror_, rowIndex_, rebuilt_)); // replaces the PPE; its source is u* itself
  else {
    if (exact_.active()) {
      PetscCall(PetscLogEventBegin(ev->ppeAssembly, 0, 0, 0, 0));
      PetscCall(exact_.build(ps_, st_, op, rowIndex_, ps_.data(wallVel_), rebuilt_));
      PetscCall(PetscLogEventEnd(ev->ppeAssembly, 0, 0, 0, 0));
      if (stepCount_ == 0 && rebuilt_) PetscCall(PetscPrintf(comm_, "PPE exact rows (divergence times gradient): %" PetscInt_FMT "\n", exact_.count()));
    }
    PetscCall(ppe_.assemble(ps_, st_, op, rowIndex_, normal_, pressureWeight(), scene_->pinnedParticle(), rebuilt_, &exact_));
    ppeRightHandSide(dt, op);
  }
  double *phi = phi_ >= 0 ? ps_.data(phi_) : ps_.data(p_); // the unknown: the increment, or p itself
  PetscCall(solvePpe(dt, phi, &report_.ppe));
  if (phi_ >= 0) {
    double *p = ps_.data(p_);
    for (PetscInt i = 0; i < n; ++i) p[i] = opt_.pressureIncrement * p[i] + phi[i];
    PetscCall(halo_.refreshReals(p, 1));
  }
  PetscReal amax = 0;
  PetscCall(correctVelocity(dt, op, phi, &amax));
  PetscCallMPI(MPI_Allreduce(&amax, &amax_, 1, MPIU_REAL, MPI_MAX, comm_));
  for (PetscInt pass = 1; pass < opt_.ppePasses; ++pass) PetscCall(projectAgain(dt, op));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Solves the assembled PPE for rhs_ (with -projection orthogonal: its normal equations for u*) into
// x (warm start from x), counts fallbacks, and stops the run with the solver's reason if it
// diverged; then x on the ghosts.
template <int Dim>
PetscErrorCode Simulation<Dim>::solvePpe(PetscReal dt, double *x, SolveStats *stats)
{
  PetscFunctionBeginUser;
  if (orth_.active()) PetscCall(orth_.solve(ustar_.data(), ps_.data(vel_), dt, opt_.divergenceRelaxation, ppe_.warmStart(), x, stats));
  else PetscCall(ppe_.solve(rhs_.data(), x, stats));
  fallbacks_ += stats->fallbacks;
  if (stats->reason < 0) {
    PetscCall(PetscPrintf(comm_, "PPE solve failed at step %" PetscInt_FMT ": KSPConvergedReason %s after %" PetscInt_FMT " iterations, residual %g\n", stepCount_,
                          KSPConvergedReasons[stats->reason], stats->iterations, (double)stats->residual));
    PetscCall(fail(-1, "the PPE solve diverged (see -ppe_ksp_converged_reason, -ppe_ksp_monitor)"));
  }
  PetscCall(halo_.refreshReals(x, 1));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// u = u* - dt grad(phi) on fluid particles, then u on the ghosts; amax: the largest |u - u_old| / dt.
template <int Dim>
PetscErrorCode Simulation<Dim>::correctVelocity(PetscReal dt, const GfdOperators<Dim> &op, const double *phi, PetscReal *amax)
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->correction, 0, 0, 0, 0));
  const PetscInt n = ps_.numOwned();
  work_.resize(static_cast<size_t>(n) * Dim);
  op.weightedGradient(phi, pressureWeight(), work_.data()); // gamma grad p (eq. 14); plain grad p for one phase
  double *u = ps_.data(vel_);
  for (PetscInt i = 0; i < n; ++i) {
    if (!isFluid(ps_.kind[i])) continue;
    Point<Dim> du;
    for (int d = 0; d < Dim; ++d) {
      const double unew = ustar_[i * Dim + d] - dt * work_[i * Dim + d];
      du[d]             = unew - u[i * Dim + d];
      u[i * Dim + d]    = unew;
    }
    *amax = std::max(*amax, du.norm() / dt);
  }
  PetscCall(halo_.refreshReals(u, Dim));
  PetscCall(PetscLogEventEnd(ev->correction, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// -ppe_passes: the projection applied once more to its own result. Because the PPE Laplacian
// (eq. 13) is not D G, one pass leaves the divergence dt (L - D G) p; the next pass removes its
// smooth part with the same matrix. Its increment joins the pressure; the acceleration limit keeps
// the first pass's value. The dummies keep the mirror of the velocity before the step, as in the
// first pass, whose near-wall rows read the unmirrored change of the fluid velocity as the wall's
// normal acceleration; mirroring them again from the corrected velocity was measured worse
// (docs/cavity_results.md, "Five more variants").
template <int Dim>
PetscErrorCode Simulation<Dim>::projectAgain(PetscReal dt, const GfdOperators<Dim> &op)
{
  PetscFunctionBeginUser;
  ustar_.assign(ps_.data(vel_), ps_.data(vel_) + ps_.numTotal() * Dim);
  ppeRightHandSide(dt, op, false); // the first pass took the hydrostatic part
  again_.assign(ps_.numTotal(), 0.0);
  SolveStats stats;
  PetscCall(solvePpe(dt, again_.data(), &stats));
  report_.ppe.iterations += stats.iterations;
  report_.ppe.fallbacks += stats.fallbacks;
  double *p = ps_.data(p_);
  for (PetscInt i = 0; i < ps_.numTotal(); ++i) p[i] += again_[i];
  PetscReal unused = 0;
  PetscCall(correctVelocity(dt, op, again_.data(), &unused));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Divergence and kinetic energy over fluid particles. At the start of a step (before the
// predictor) the divergence is the one u^n carries onto the new stencils, reported against the last
// projection's, which the field `divergence` keeps; after the projection it replaces that field.
template <int Dim>
PetscErrorCode Simulation<Dim>::diagnose(bool afterProjection)
{
  PetscFunctionBeginUser;
  const PetscInt    n = ps_.numOwned();
  GfdOperators<Dim> op(ps_, st_);
  work_.resize(n);
  op.divergence(ps_.data(vel_), work_.data());
  if (corner_.active() && !homogeneous_) // the corner flow's share of D(u) is not a divergence of the flow
    for (PetscInt i = 0; i < n; ++i) work_[i] -= corner_.divergence()[i];
  if (afterProjection) std::copy(work_.begin(), work_.end(), ps_.data(div_));
  else PetscCall(reportCarried(work_.data()));
  double       loc[4] = {0, 0, 0, 0}, glob[4]; // sum div^2, count, kinetic, max |u|
  double       dmax = 0, gmax[2];
  for (PetscInt i = 0; i < n; ++i) {
    if (!isFluid(ps_.kind[i])) continue;
    dmax = std::max(dmax, std::abs(work_[i]));
    loc[0] += work_[i] * work_[i];
    loc[1] += 1;
    double u2 = 0;
    for (int d = 0; d < Dim; ++d) u2 += ps_.data(vel_)[i * Dim + d] * ps_.data(vel_)[i * Dim + d];
    loc[2] += 0.5 * u2 * volumeAt(i);
    loc[3] = std::max(loc[3], std::sqrt(u2));
  }
  double lmax[2] = {dmax, loc[3]};
  PetscCallMPI(MPI_Allreduce(loc, glob, 3, MPI_DOUBLE, MPI_SUM, comm_));
  PetscCallMPI(MPI_Allreduce(lmax, gmax, 2, MPI_DOUBLE, MPI_MAX, comm_));
  report_.divMax  = gmax[0];
  report_.divRms  = glob[1] > 0 ? std::sqrt(glob[0] / glob[1]) : 0;
  report_.kinetic = glob[2];
  report_.umax    = gmax[1];
  PetscFunctionReturn(PETSC_SUCCESS);
}

// rms over fluid particles of the divergence u^n has on the step's stencils and of its change since
// the last projection (field `divergence`): what the PPE is asked to remove besides the predictor's change.
template <int Dim>
PetscErrorCode Simulation<Dim>::reportCarried(const double *carried)
{
  PetscFunctionBeginUser;
  const double *old = ps_.data(div_);
  double        loc[3] = {0, 0, 0}, glob[3];
  for (PetscInt i = 0; i < ps_.numOwned(); ++i) {
    if (!isFluid(ps_.kind[i])) continue;
    loc[0] += carried[i] * carried[i];
    loc[1] += (carried[i] - old[i]) * (carried[i] - old[i]);
    loc[2] += 1;
  }
  PetscCallMPI(MPI_Allreduce(loc, glob, 3, MPI_DOUBLE, MPI_SUM, comm_));
  report_.carriedRms = glob[2] > 0 ? std::sqrt(glob[0] / glob[2]) : 0;
  report_.movedRms   = glob[2] > 0 ? std::sqrt(glob[1] / glob[2]) : 0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

// -eulerian_convection remesh (solver/remesh.hpp): the dummies are mirrored from the new velocity
// first, since the fit about a particle next to a wall reads them.
template <int Dim>
PetscErrorCode Simulation<Dim>::remeshVelocity(PetscReal dt)
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->shifting, 0, 0, 0, 0));
  PetscCall(mirror_.apply(ps_, halo_, ps_.data(vel_), false));
  // With the subtraction the fit re-samples the smooth part only, and the corner flow is taken at
  // the departure point exactly: u(x) = u_r(x_d) + chi u_s(x_d).
  const double *advecting = nullptr; // u itself
  if (corner_.active()) {
    advect_.assign(ps_.data(vel_), ps_.data(vel_) + ps_.numOwned() * Dim);
    advecting = advect_.data();
    corner_.removeFrom(ps_, *scene_, ps_.data(vel_));
  }
  PetscCall(RemeshVelocity(ps_, st_, dt, remeshLimit_, static_cast<int>(remeshDegree_), remeshAboutDeparture_, ps_.data(vel_), advecting, shift_, work_));
  if (corner_.active()) corner_.restoreTo(ps_, *scene_, ps_.data(vel_), shift_.data());
  PetscCall(halo_.refreshReals(ps_.data(vel_), Dim));
  PetscCall(PetscLogEventEnd(ev->shifting, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// x += dt u for fluid particles, then shifting with the Taylor correction of the velocity. With
// the trapezoid, u is the mean of the step's old velocity (kept in good_, same order) and new one.
template <int Dim>
PetscErrorCode Simulation<Dim>::advectAndShift(PetscReal dt)
{
  PetscFunctionBeginUser;
  const double  *u = ps_.data(vel_);
  if (opt_.trapezoid) {
    PetscCheck(good_.numOwned() == ps_.numOwned(), comm_, PETSC_ERR_PLIB, "the step's start state holds %" PetscInt_FMT " particles, the step %" PetscInt_FMT, good_.numOwned(), ps_.numOwned());
    const double *uOld = good_.data(vel_);
    advect_.resize(ps_.numOwned() * Dim);
    for (PetscInt k = 0; k < ps_.numOwned() * Dim; ++k) advect_[k] = 0.5 * (uOld[k] + u[k]);
    u = advect_.data();
  }
  const Box<Dim> fluid = scene_->fluidRegion();
  const double   gap   = opt_.wallGap * scene_->spacing();
  PetscInt       limited = 0;
  for (PetscInt i = 0; i < ps_.numOwned(); ++i) {
    if (!isFluid(ps_.kind[i])) continue;
    for (int d = 0; d < Dim; ++d) {
      // Kinematic non-penetration: a particle approaching a wall covers at most half of its
      // remaining distance to the gap per step, so it slows down to the wall instead of crossing.
      double       step = dt * u[i * Dim + d];
      const double x = ps_.x[i][d], lo = fluid.lo[d] + gap, hi = fluid.hi[d] - gap;
      if (step < 0 && x + step < lo + 0.5 * (x - lo)) {
        step = std::min(0.0, -0.5 * (x - lo));
        ++limited;
      } else if (step > 0 && x + step > hi - 0.5 * (hi - x)) {
        step = std::max(0.0, 0.5 * (hi - x));
        ++limited;
      }
      ps_.x[i][d] += step;
    }
  }
  PetscCallMPI(MPI_Allreduce(&limited, &report_.wallLimited, 1, MPIU_INT, MPI_SUM, comm_));
  if (shifting_.enabled()) {
    PetscCall(halo_.refreshPositions(ps_)); // the shift sees its neighbours where they moved to
    GfdOperators<Dim>   op(ps_, st_);
    const PetscReal     umax = std::max(report_.umax, scene_->referenceSpeed());
    shifting_.compute(ps_, st_, ps_.data(vel_), umax, dt, fluid, gap, shift_);
    if (corner_.active()) corner_.removeFrom(ps_, *scene_, ps_.data(vel_)); // the fit corrects the smooth part only
    std::vector<int> carried{vel_};
    if (phi_ >= 0) carried.insert(carried.end(), {p_, phi_}); // the predictor reads p_old at the new position
    PetscCall(shifting_.apply(ps_, op, carried, shift_, shifted_));
    if (corner_.active()) corner_.restoreTo(ps_, *scene_, ps_.data(vel_));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Stops on a non-finite value or a fluid particle outside the fluid region.
template <int Dim>
PetscErrorCode Simulation<Dim>::checkHealth(PetscReal)
{
  PetscFunctionBeginUser;
  PetscInt     badNaN = PETSC_MAX_INT, badOut = PETSC_MAX_INT;
  const Box<Dim> fluid = scene_->fluidRegion();
  for (PetscInt i = 0; i < ps_.numOwned(); ++i) {
    bool finite = ps_.x[i].allFinite() && std::isfinite(ps_.data(p_)[i]);
    for (int d = 0; d < Dim; ++d) finite = finite && std::isfinite(ps_.data(vel_)[i * Dim + d]);
    if (!finite) badNaN = std::min(badNaN, ps_.gid[i]);
    else if (isFluid(ps_.kind[i]) && !fluid.contains(ps_.x[i])) badOut = std::min(badOut, ps_.gid[i]);
  }
  PetscInt badFast = PETSC_MAX_INT;
  const double limit = opt_.speedLimit * scene_->referenceSpeed();
  for (PetscInt i = 0; i < ps_.numOwned(); ++i) {
    double u2 = 0;
    for (int d = 0; d < Dim; ++d) u2 += ps_.data(vel_)[i * Dim + d] * ps_.data(vel_)[i * Dim + d];
    if (u2 > limit * limit) badFast = std::min(badFast, ps_.gid[i]);
  }
  PetscInt bad[3] = {badNaN, badOut, badFast}, all[3];
  PetscCallMPI(MPI_Allreduce(bad, all, 3, MPIU_INT, MPI_MIN, comm_));
  if (all[2] != PETSC_MAX_INT) PetscCall(fail(all[2], "a speed above -speed_limit times the reference speed (the scheme is blowing up)"));
  if (all[0] != PETSC_MAX_INT) PetscCall(fail(all[0], "a non-finite velocity, pressure or position"));
  if (all[1] != PETSC_MAX_INT) PetscCall(fail(all[1], "a fluid particle leaving the fluid region (through a wall)"));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The global number of particles of each kind is checked after every migration, not assumed.
template <int Dim>
PetscErrorCode Simulation<Dim>::checkParticleCount()
{
  PetscInt counts[3];
  PetscFunctionBeginUser;
  PetscCall(countParticles(counts));
  if (initialCount_[0] < 0) std::copy(counts, counts + 3, initialCount_);
  for (int k = 0; k < 3; ++k)
    PetscCheck(counts[k] == initialCount_[k], comm_, PETSC_ERR_PLIB, "Particle count of kind %d changed from %" PetscInt_FMT " to %" PetscInt_FMT " at step %" PetscInt_FMT,
               k, initialCount_[k], counts[k], stepCount_);
  PetscFunctionReturn(PETSC_SUCCESS);
}

// A Laplacian row on a one-sided stencil (eq. 13 not positive) means the particles have become too
// disordered or have piled up against a wall: stop with a diagnosis rather than assemble garbage.
template <int Dim>
PetscErrorCode Simulation<Dim>::checkStencils()
{
  PetscFunctionBeginUser;
  PetscInt bad = PETSC_MAX_INT, all;
  for (PetscInt i = 0; i < ps_.numOwned(); ++i)
    if (ppe_.laplacianRow(ps_, i) && !st_.hasLaplacian(i)) bad = std::min(bad, ps_.gid[i]);
  PetscCallMPI(MPI_Allreduce(&bad, &all, 1, MPIU_INT, MPI_MIN, comm_));
  if (all != PETSC_MAX_INT) PetscCall(fail(all, "a one-sided GFD stencil where the PPE needs a Laplacian (particles too disordered; try a smaller -dt or -cfl)"));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Writes the last good state, names the cause, the step and the particle, and returns an error.
template <int Dim>
PetscErrorCode Simulation<Dim>::fail(PetscInt gid, const char *what)
{
  PetscFunctionBeginUser;
  double where[Dim + 1] = {0}, all[Dim + 1];
  for (PetscInt i = 0; i < ps_.numOwned(); ++i)
    if (ps_.gid[i] == gid) {
      for (int d = 0; d < Dim; ++d) where[d] = ps_.x[i][d];
      where[Dim] = rank_;
    }
  PetscCallMPI(MPI_Allreduce(where, all, Dim + 1, MPI_DOUBLE, MPI_SUM, comm_));
  ps_ = good_;
  t_  = goodT_;
  PetscCall(writeOutput());
  // For logs that a restart continues: the time this segment ran (tools/cavity_study.py sums them).
  PetscCall(PetscPrintf(comm_, "Run failed: wall time %.1f s\n", MPI_Wtime() - wallStart_));
  if (gid >= 0)
    SETERRQ(comm_, PETSC_ERR_NOT_CONVERGED,
            "Run stopped at step %" PetscInt_FMT " (t = %g): %s at particle gid %" PetscInt_FMT " on rank %d near (%g, %g); the last good state (t = %g) was written to %s",
            stepCount_, (double)report_.t, what, gid, (int)all[Dim], all[0], all[1], (double)goodT_, opt_.outputDir);
  SETERRQ(comm_, PETSC_ERR_NOT_CONVERGED, "Run stopped at step %" PetscInt_FMT " (t = %g): %s; the last good state (t = %g) was written to %s", stepCount_,
          (double)report_.t, what, (double)goodT_, opt_.outputDir);
}

template <int Dim>
PetscErrorCode Simulation<Dim>::step()
{
  const char *limiter;
  PetscReal   dt, numax = 0;
  PetscFunctionBeginUser;
  PetscCall(updateNeighbours());
  good_     = ps_;
  goodT_    = t_;
  PetscCall(buildStencils());
  PetscCall(mirror_.apply(ps_, halo_, ps_.data(vel_), false)); // dummies from the current fluid velocities
  if (corner_.active()) PetscCall(corner_.sample(ps_, halo_, *scene_, mirror_, GfdOperators<Dim>(ps_, st_)));
  PetscCall(beginTermStep());
  for (const auto &term : terms_) numax = std::max(numax, term->maxViscosity(ps_));
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &numax, 1, MPIU_REAL, MPI_MAX, comm_));
  PetscCall(diagnose(false));
  PetscCall(timeStep_.compute(hMin_, std::max(report_.umax, scene_->referenceSpeed()), numax, amax_, &dt, &limiter));
  dt = std::min(dt, std::max(opt_.tEnd - t_, 1e-12 * dt)); // land on t_end
  PetscCall(predict(dt));
  PetscCall(project(dt));
  PetscCall(diagnose(true));
  PetscCall(endTermStep(dt));
  if (!opt_.eulerian) PetscCall(advectAndShift(dt));
  else if (opt_.remesh) PetscCall(remeshVelocity(dt));
  t_ += dt;
  ++stepCount_;
  report_.step    = stepCount_;
  report_.t       = t_;
  report_.dt      = dt;
  report_.limiter = limiter;
  PetscCall(checkHealth(dt));
  keHistory_.emplace_back(t_, report_.kinetic);
  while (keHistory_.size() > 2 && keHistory_.front().first < t_ - 1.0) keHistory_.pop_front();
  const auto &old = keHistory_.front();
  report_.keRate  = (t_ - old.first) > 0.5 && report_.kinetic > 0 ? std::abs(report_.kinetic - old.second) / report_.kinetic / (t_ - old.first) : -1;
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Simulation<Dim>::writeOutput()
{
  const LogEvents *ev;
  SnapshotInfo     info;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogStagePush(ev->output));
  const PetscReal t0 = MPI_Wtime();
  PetscCall(WriteSnapshot(comm_, opt_.outputDir, stepCount_, t_, ps_, &info));
  lastWrite_ = MPI_Wtime() - t0;
  PetscCall(xdmf_.append(comm_, opt_.outputDir, t_, info));
  PetscCall(reportConserved());
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Simulation<Dim>::monitor(bool force)
{
  PetscFunctionBeginUser;
  if (!force && stepCount_ % opt_.monitorInterval) PetscFunctionReturn(PETSC_SUCCESS);
  const PetscReal elapsed = MPI_Wtime() - wallStart_;
  const PetscReal eta     = t_ > tStart_ ? elapsed * (opt_.tEnd - t_) / (t_ - tStart_) : 0;
  char            rate[32] = "-";
  if (report_.keRate >= 0) PetscCall(PetscSNPrintf(rate, sizeof(rate), "%.2e", (double)report_.keRate));
  PetscCall(PetscPrintf(comm_,
                        "step %6" PetscInt_FMT " t %9.4f dt %.3e [%s] ppe %3" PetscInt_FMT " it res %.2e src %.1e fallbacks %" PetscInt_FMT " | div max %.2e rms %.2e carried %.2e moved %.2e | KE %.5e dKE/KE/s %s | near-wall %" PetscInt_FMT " | wall %.1f s eta %.0f s\n",
                        stepCount_, (double)t_, (double)report_.dt, report_.limiter, report_.ppe.iterations, (double)report_.ppe.residual, (double)(report_.ppe.source * report_.dt), fallbacks_, (double)report_.divMax,
                        (double)report_.divRms, (double)report_.carriedRms, (double)report_.movedRms, (double)report_.kinetic, rate, report_.wallLimited, (double)elapsed, (double)eta));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Simulation<Dim>::run()
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  // Refused here rather than at set-up, so that the frozen-step spectrum can still be measured.
  PetscCheck(!(opt_.remesh && opt_.wallRhs > 0), comm_, PETSC_ERR_SUP,
             "-eulerian_convection remesh with -ppe_wall_rhs %s: that step is linearly unstable under the lid (frozen-particle spectral radius 1.002 at Re = 1000, dx = 0.1, CFL 0.2, "
             "test DISABLED_ProjectionSpectrumRemeshed.IncrementRows; 32 %% off Botella at dx = 0.05 with the limiter); use -ppe_wall_rhs velocity",
             opt_.wallRhs == 1 ? "increment" : "hybrid");
  wallStart_  = MPI_Wtime();
  // Output times stay multiples of the interval across a restart.
  nextOutput_ = (std::floor(t_ / opt_.outputInterval * (1 + 1e-12)) + 1) * opt_.outputInterval;
  PetscCall(stop_.install());
  PetscCall(writeOutput());
  PetscCall(PetscLogStagePush(ev->timeLoop));
  std::string why = "t_end reached";
  while (t_ < opt_.tEnd * (1 - 1e-12)) {
    if (opt_.maxSteps >= 0 && stepCount_ >= opt_.maxSteps) {
      why = "max_steps reached";
      break;
    }
    const PetscReal t0 = MPI_Wtime();
    PetscCall(step());
    slowestStep_ = std::max(slowestStep_, MPI_Wtime() - t0);
    PetscCall(monitor(false));
    if (t_ >= nextOutput_ * (1 - 1e-12)) {
      PetscCall(writeOutput());
      nextOutput_ += opt_.outputInterval;
    }
    if (opt_.steadyTol > 0 && report_.keRate >= 0 && report_.keRate < opt_.steadyTol) {
      why = "steady state reached (-steady_tol)";
      break;
    }
    std::string stop;
    PetscCall(checkStop(&stop));
    if (!stop.empty()) {
      why = stop;
      break;
    }
  }
  PetscCall(PetscLogStagePop());
  if (stepCount_ % opt_.monitorInterval) PetscCall(monitor(true));
  if (xdmf_.entries().empty() || xdmf_.entries().back().step != stepCount_) PetscCall(writeOutput());
  PetscCall(stop_.restore());
  PetscCall(PetscPrintf(comm_, "Run finished: %s at step %" PetscInt_FMT ", t = %g, wall time %.1f s, %" PetscInt_FMT " neighbour rebuilds\n", why.c_str(), stepCount_, (double)t_,
                        MPI_Wtime() - wallStart_, rebuilds_));
  PetscCall(reportMemory());
  if (t_ < opt_.tEnd * (1 - 1e-12)) PetscCall(PetscPrintf(comm_, "The last snapshot (step %" PetscInt_FMT ") is a restart point: add -restart %s to continue\n", stepCount_, opt_.outputDir));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Resident memory of all ranks together, and per particle (fluid, wall and dummy).
template <int Dim>
PetscErrorCode Simulation<Dim>::reportMemory()
{
  PetscLogDouble mine, all;
  PetscInt       counts[3];
  PetscFunctionBeginUser;
  PetscCall(PetscMemoryGetCurrentUsage(&mine));
  PetscCallMPI(MPI_Allreduce(&mine, &all, 1, MPI_DOUBLE, MPI_SUM, comm_));
  PetscCall(countParticles(counts));
  const double n = static_cast<double>(counts[0] + counts[1] + counts[2]);
  PetscCall(PetscPrintf(comm_, "Memory: %.1f MB resident on %d rank(s), %.0f bytes per particle (%.0f particles)\n", all / 1048576.0, size_, all / n, n));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// A caught SIGTERM/SIGUSR1 on any rank, or a wall time that leaves no room for the slowest step so
// far and one more snapshot before -max_wall_time, stops every rank at the same step.
template <int Dim>
PetscErrorCode Simulation<Dim>::checkStop(std::string *why)
{
  PetscFunctionBeginUser;
  // The margin: the slowest step so far and the last write, each three times (a loaded node's steps
  // vary), and 1 % of the limit for what follows the loop.
  double loc[2] = {static_cast<double>(stop_.pending()), MPI_Wtime() - wallStart_ + 3 * slowestStep_ + 3 * lastWrite_ + 0.01 * opt_.maxWallTime}, glob[2];
  PetscCallMPI(MPI_Allreduce(loc, glob, 2, MPI_DOUBLE, MPI_MAX, comm_));
  char msg[160] = "";
  if (glob[0] > 0) std::snprintf(msg, sizeof(msg), "stopped by %s", SignalName(static_cast<int>(glob[0])));
  else if (opt_.maxWallTime > 0 && glob[1] > opt_.maxWallTime) std::snprintf(msg, sizeof(msg), "-max_wall_time %g s reached (with room for a step and a snapshot)", (double)opt_.maxWallTime);
  *why = msg;
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Simulation<Dim>::gatherState(std::vector<double> *state, const char *field) const
{
  PetscFunctionBeginUser;
  const int f = field ? ps_.fieldIndex(field) : -1;
  PetscCheck(!field || f >= 0, comm_, PETSC_ERR_ARG_WRONG, "gatherState: no field '%s'", field);
  const int           nc  = f >= 0 ? ps_.field(f).ncomp : 0;
  const int           rec = f >= 0 ? 1 + nc : 2 + 2 * Dim; // gid, then the field or position, velocity, pressure
  std::vector<double> mine;
  for (PetscInt i = 0; i < ps_.numOwned(); ++i) {
    if (!isFluid(ps_.kind[i])) continue;
    mine.push_back(static_cast<double>(ps_.gid[i]));
    if (f >= 0) {
      for (int c = 0; c < nc; ++c) mine.push_back(ps_.data(f)[i * nc + c]);
      continue;
    }
    for (int d = 0; d < Dim; ++d) mine.push_back(ps_.x[i][d]);
    for (int d = 0; d < Dim; ++d) mine.push_back(ps_.data(vel_)[i * Dim + d]);
    mine.push_back(ps_.data(p_)[i]);
  }
  int              count = static_cast<int>(mine.size());
  std::vector<int> counts(size_), displ(size_ + 1, 0);
  PetscCallMPI(MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm_));
  for (int r = 0; r < size_; ++r) displ[r + 1] = displ[r] + counts[r];
  std::vector<double> all(displ[size_]);
  PetscCallMPI(MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), displ.data(), MPI_DOUBLE, comm_));
  // Sort records by gid.
  const size_t             nrec = all.size() / rec;
  std::vector<size_t>      order(nrec);
  for (size_t k = 0; k < nrec; ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return all[a * rec] < all[b * rec]; });
  state->resize(all.size());
  for (size_t k = 0; k < nrec; ++k) std::copy(&all[order[k] * rec], &all[order[k] * rec] + rec, &(*state)[k * rec]);
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Simulation<Dim>::destroy()
{
  PetscFunctionBeginUser;
  PetscCall(ppe_.destroy());
  PetscCall(exact_.destroy());
  PetscCall(orth_.destroy());
  PetscCall(halo_.destroy());
  PetscFunctionReturn(PETSC_SUCCESS);
}

template class Simulation<2>;

} // namespace gfdmix
