// The time loop of the incompressible GFD projection scheme (paper eqs. 20-22).
#include <gfdmix/app/simulation.hpp>
#include <gfdmix/core/log_events.hpp>
#include <gfdmix/gfd/kernel.hpp>
#include <gfdmix/parallel/migrate.hpp>
#include <gfdmix/solver/remesh.hpp>
#include <cmath>
#include <string>

namespace gfdmix {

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

template <int Dim>
PetscErrorCode Simulation<Dim>::countParticles(PetscInt counts[3]) const
{
  PetscFunctionBeginUser;
  PetscInt local[3] = {0, 0, 0};
  for (PetscInt i = 0; i < ps_.numOwned(); ++i) local[ps_.kind[i]]++;
  PetscCallMPI(MPI_Allreduce(local, counts, 3, MPIU_INT, MPI_SUM, comm_));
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

// The fits depend on the positions alone (the lists, h and the kinds change only with a rebuild of
// the lists): while no particle has moved at all, on any rank, they are kept as they are.
template <int Dim>
PetscErrorCode Simulation<Dim>::fitsCurrent(bool *current)
{
  PetscFunctionBeginUser;
  const PetscInt n    = ps_.numOwned();
  PetscInt       mine = opt_.reuseOperators && !rebuilt_ && xFitted_.size() == static_cast<size_t>(n) && std::equal(xFitted_.begin(), xFitted_.end(), ps_.x.begin());
  PetscInt       all  = 0;
  PetscCallMPI(MPI_Allreduce(&mine, &all, 1, MPIU_INT, MPI_MIN, comm_));
  *current = all != 0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Simulation<Dim>::buildStencils()
{
  bool current;
  PetscFunctionBeginUser;
  PetscCall(fitsCurrent(&current));
  if (current) PetscFunctionReturn(PETSC_SUCCESS);
  // A fit that the neighbours no longer determine is a failure of the run (a cloud torn apart by a
  // time step beyond the limits), diagnosed like the others, on every rank together.
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, nullptr));
  const PetscErrorCode ierr = BuildStencils(ps_, nl_, h_, &st_, static_cast<int>(opt_.gfdOrder), shifting_.needsQuadraticFit() || opt_.projectionFit || opt_.viscousFit || opt_.remesh,
                                            hField_ >= 0 ? ps_.data(hField_) : nullptr);
  PetscCall(PetscPopErrorHandler());
  PetscInt failed = ierr != 0, any = 0;
  PetscCallMPI(MPI_Allreduce(&failed, &any, 1, MPIU_INT, MPI_MAX, comm_));
  if (any) {
    if (failed) {
      char *why = nullptr;
      PetscCall(PetscErrorMessage(ierr, nullptr, &why));
      PetscCall(PetscPrintf(PETSC_COMM_SELF, "[rank %d] %s\n", rank_, why ? why : "stencil fit failed"));
    }
    PetscCall(fail(-1, "a GFD fit could not be built (the message above names the particle): its neighbours no longer span the polynomial, the cloud is too disordered; try a smaller -dt or -cfl"));
  }
  st_.gradientFromFit  = st_.gradientFromFit || opt_.projectionFit;
  st_.laplacianFromFit = st_.laplacianFromFit || opt_.viscousFit;
  PetscCall(checkStencils());
  xFitted_.assign(ps_.x.begin(), ps_.x.begin() + ps_.numOwned());
  stencilsChanged_ = true;
  ++stencilBuilds_;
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

// -eulerian_convection remesh (solver/remesh.hpp): the dummies are mirrored from the new velocity
// first, since the fit about a particle next to a wall reads them.
template <int Dim>
PetscErrorCode Simulation<Dim>::remeshVelocity(PetscReal dt)
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->shifting, 0, 0, 0, 0));
  const double *advecting;
  PetscCall(remeshAdvecting(dt, &advecting));
  PetscCall(RemeshVelocity(ps_, st_, dt, remeshLimitReach(), static_cast<int>(remeshDegree_), remeshAboutDeparture_, ps_.data(vel_), advecting, shift_, work_, remeshLimitedMask()));
  if (corner_.active()) corner_.restoreTo(ps_, *scene_, ps_.data(vel_), shift_.data());
  PetscCall(halo_.refreshReals(ps_.data(vel_), Dim));
  PetscCall(PetscLogEventEnd(ev->shifting, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// -remesh_limit_radius R: the limiter clips only the fluid particles within R of a singular corner
// (the velocity jumps it is there for); null (every particle) without it.
template <int Dim>
const char *Simulation<Dim>::remeshLimitedMask()
{
  if (remeshLimitRadius_ <= 0) return nullptr;
  remeshLimited_.assign(ps_.numOwned(), 0);
  for (PetscInt i = 0; i < ps_.numOwned(); ++i) {
    SingularFlow<Dim> sf;
    remeshLimited_[i] = scene_->singularFlow(ps_.x[i], &sf) && (ps_.x[i] - sf.corner).norm() < remeshLimitRadius_;
  }
  return remeshLimited_.data();
}

// What the remeshed step re-samples and with which velocity (*a, null for u itself): the dummies
// mirrored from the current velocity. With the subtraction vel_ is left holding the smooth part,
// which the fit re-samples, the full u (kept in advect_) advects, and the corner flow is taken at
// the departure point exactly: u(x) = u_r(x_d) + chi u_s(x_d). With -remesh_departure midpoint the
// advecting velocity is that at the path's midpoint (solver/remesh.hpp), its corner flow taken
// there exactly.
template <int Dim>
PetscErrorCode Simulation<Dim>::remeshAdvecting(PetscReal dt, const double **a)
{
  PetscFunctionBeginUser;
  PetscCall(mirror_.apply(ps_, halo_, ps_.data(vel_), false));
  *a = nullptr;
  if (corner_.active()) {
    advect_.assign(ps_.data(vel_), ps_.data(vel_) + ps_.numOwned() * Dim);
    *a = advect_.data();
    corner_.removeFrom(ps_, *scene_, ps_.data(vel_));
  }
  if (remeshMidpoint_) {
    PetscCall(MidpointVelocity(ps_, st_, dt, remeshLimitReach(), ps_.data(vel_), *a, shift_, work_, midpoint_, remeshLimitedMask()));
    if (corner_.active()) corner_.restoreTo(ps_, *scene_, midpoint_.data(), shift_.data());
    *a = midpoint_.data();
  }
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
PetscErrorCode Simulation<Dim>::run()
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  // Refused here rather than at set-up, so that the frozen-step spectrum can still be measured.
  // With the projection filter that step is stable (ProjectionSpectrum.FilteredRemeshedStepHybridRows).
  PetscCheck(!(opt_.remesh && opt_.wallRhs > 0 && !filter_.active()), comm_, PETSC_ERR_SUP,
             "-eulerian_convection remesh with -ppe_wall_rhs %s and -projection_filter 0: that step is linearly unstable under the lid (frozen-particle spectral radius 1.002 at Re = 1000, dx = 0.1, CFL 0.2, "
             "test DISABLED_ProjectionSpectrumRemeshed.IncrementRows; 32 %% off Botella at dx = 0.05 with the limiter); use -ppe_wall_rhs velocity or -projection_filter > 0",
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
  if (opt_.spectrumSteps > 0) PetscCall(reportFrozenSpectrum());
  if (t_ < opt_.tEnd * (1 - 1e-12)) PetscCall(PetscPrintf(comm_, "The last snapshot (step %" PetscInt_FMT ") is a restart point: add -restart %s to continue\n", stepCount_, opt_.outputDir));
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
