// The projection of a step: PPE right-hand side, solve, velocity correction (paper eqs. 21-22).
#include <gfdmix/app/simulation.hpp>
#include <gfdmix/core/log_events.hpp>
#include <gfdmix/solver/wall_jump.hpp>
#include <cmath>

namespace gfdmix {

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
  const double *ud = ppeVelocity(ustar_.data(), uppe_);
  op.divergence(ud, rhs_.data());
  if (opt_.wallRhs != 1) op.divergence(ud, work_.data(), true); // the velocity form, where rows keep it
  if (opt_.wallRhs > 0) { // into increment_: ud may be uppe_, which the relaxation reads below
    increment_.assign(ustar_.begin(), ustar_.end());
    for (size_t k = 0; k < increment_.size(); ++k) increment_[k] -= ps_.data(vel_)[k];
    tau_.resize(n);
    op.divergence(increment_.data(), tau_.data(), true);
    for (PetscInt i = 0; i < n; ++i)
      if (!wallRowKeepsVelocityForm(i)) work_[i] = tau_[i];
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

// u as the PPE's divergence sees it: with dummies at the wall velocity unless they are mirrored in
// the PPE (then u itself); copy holds the changed values.
template <int Dim>
const double *Simulation<Dim>::ppeVelocity(const double *u, std::vector<double> &copy)
{
  if (!mirror_.mirrored() || mirror_.mirroredInPpe()) return u;
  copy.assign(u, u + ps_.numTotal() * Dim);
  mirror_.wallValues(ps_, copy.data(), homogeneous_);
  return copy.data();
}

// -ppe_divergence_relaxation tau: the fluid rows' source D u* / dt becomes
// D (u* - u) / dt + D u / max(tau, dt). The velocity form removes, in every step, the divergence
// that u^n has on the stencils of the moved cloud. That is mostly the last projection's residual,
// which falls only as dt^0.55, so the correction per unit time grows as dt falls
// (docs/cavity_results.md, "What the projection carries from step to step"). With tau it is removed
// at a rate that does not depend on the step. With -singular_subtraction the corner flow's share of
// D u is not a divergence of the flow: it stays removed in full, and only the rest is relaxed.
// In the remeshed step the velocity arrives re-sampled at the departure points and with its dummies
// mirrored anew: those are this step's own changes and are removed in full. Only what each row
// left after the last projection (field `relaxed_divergence`, on the same fixed stencils) is
// relaxed, on the wall rows of the velocity form too: then the steady state satisfies
// D u = tau (L - D G) p on every row, whatever the step. Relaxing the re-sampling's divergence as
// well would leave tau D((u.grad)u) in that constraint; leaving the wall rows out keeps dt there.
template <int Dim>
void Simulation<Dim>::relaxCarriedDivergence(PetscReal dt, const GfdOperators<Dim> &op, const double *ud)
{
  const PetscReal tau = opt_.divergenceRelaxation;
  if (tau <= dt) return; // 0 or a time no longer than the step: the paper's projection
  const PetscInt n = ps_.numOwned();
  if (res_ >= 0) {
    const double *res = ps_.data(res_);
    for (PetscInt i = 0; i < n; ++i) rhs_[i] -= (1 / dt - 1 / tau) * res[i];
    return;
  }
  carriedDivergence(op, ud, tau_);
  for (PetscInt i = 0; i < n; ++i)
    if (isFluid(ps_.kind[i]) && ppe_.laplacianRow(ps_, i)) rhs_[i] -= (1 / dt - 1 / tau) * tau_[i];
}

// The remeshed step's relaxation: what each Laplacian row's own source would be for the projected
// velocity (fluid rows: D u less the corner flow's share; wall rows in the velocity form: their
// fluid neighbours' divergence; 0 on rows that take the increment form or are no Laplacian rows).
template <int Dim>
void Simulation<Dim>::storeRowResidual(const GfdOperators<Dim> &op)
{
  if (res_ < 0 || orth_.active()) return; // the orthogonal projections relax in their own solve
  const PetscInt n  = ps_.numOwned();
  const double  *ud = ppeVelocity(ps_.data(vel_), uppe_);
  double        *res = ps_.data(res_);
  work_.resize(n);
  tau_.resize(n);
  op.divergence(ud, work_.data());
  op.divergence(ud, tau_.data(), true);
  for (PetscInt i = 0; i < n; ++i) {
    if (!ppe_.laplacianRow(ps_, i)) res[i] = 0;
    else if (isFluid(ps_.kind[i])) res[i] = work_[i] - (corner_.active() && !homogeneous_ ? corner_.divergence()[i] : 0.0);
    else res[i] = wallRowKeepsVelocityForm(i) ? tau_[i] : 0.0;
  }
}

// D u^n on the PPE's stencils (u with u*'s wall values, as the source sees them), less the corner
// flow's share with -singular_subtraction, which is not a divergence of the flow and stays removed
// in full.
template <int Dim>
void Simulation<Dim>::carriedDivergence(const GfdOperators<Dim> &op, const double *ud, std::vector<double> &out)
{
  const PetscInt n = ps_.numOwned();
  const double  *u = ps_.data(vel_);
  carried_.resize(ps_.numTotal() * Dim);
  for (size_t k = 0; k < carried_.size(); ++k) carried_[k] = ud[k] - ustar_[k] + u[k];
  out.resize(n);
  op.divergence(carried_.data(), out.data());
  if (corner_.active() && !homogeneous_)
    for (PetscInt i = 0; i < n; ++i) out[i] -= corner_.divergence()[i];
}

// -dummy_tangential_curvature_pressure predictor: a second solve with the same matrix, for the
// pressure of the predictor's change alone: every Laplacian row takes its source from u* - u
// (fluid rows all neighbours, wall rows their fluid ones), the wall-normal rows keep theirs. The
// projection's own pressure also removes the divergence u^n carries in, a part that grows as 1/dt
// and is no pressure of the flow; the next step's wall balance reads this one.
template <int Dim>
PetscErrorCode Simulation<Dim>::solveBalancePressure(PetscReal dt, const GfdOperators<Dim> &op)
{
  PetscFunctionBeginUser;
  if (pb_ < 0) PetscFunctionReturn(PETSC_SUCCESS);
  const PetscInt n = ps_.numOwned();
  const double  *u = ps_.data(vel_);
  increment_.resize(ps_.numTotal() * Dim);
  for (size_t k = 0; k < increment_.size(); ++k) increment_[k] = ustar_[k] - u[k];
  balanceRhs_.resize(n);
  tau_.resize(n);
  op.divergence(increment_.data(), balanceRhs_.data());
  op.divergence(increment_.data(), tau_.data(), true);
  // The corner flow's share, removed from the fluid rows of rhs_, is not in u* - u; the wall-normal
  // rows (no fluid particle has one) keep rhs_ as it is.
  for (PetscInt i = 0; i < n; ++i)
    balanceRhs_[i] = !ppe_.laplacianRow(ps_, i) ? rhs_[i] : (isFluid(ps_.kind[i]) ? balanceRhs_[i] : tau_[i]) / dt;
  std::swap(rhs_, balanceRhs_);
  SolveStats           stats;
  const PetscErrorCode ierr = solvePpe(dt, ps_.data(pb_), &stats);
  std::swap(rhs_, balanceRhs_);
  PetscCall(ierr);
  PetscFunctionReturn(PETSC_SUCCESS);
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
    // The matrix depends on the fits and, with several phases, on gamma. Kept, the KSP keeps its
    // preconditioner (or factorisation) too. A frozen-step probe holds gamma as well as the fits.
    const bool keep = ppeAssemblies_ > 0 && !stencilsChanged_ && (frozen_.active || !pressureWeight());
    if (!keep) {
      if (exact_.active()) {
        PetscCall(PetscLogEventBegin(ev->ppeAssembly, 0, 0, 0, 0));
        PetscCall(exact_.build(ps_, st_, op, rowIndex_, ps_.data(wallVel_), rebuilt_));
        PetscCall(PetscLogEventEnd(ev->ppeAssembly, 0, 0, 0, 0));
        if (stepCount_ == 0 && rebuilt_) PetscCall(PetscPrintf(comm_, "PPE exact rows (divergence times gradient): %" PetscInt_FMT "\n", exact_.count()));
      }
      PetscCall(ppe_.assemble(ps_, st_, op, rowIndex_, normal_, pressureWeight(), scene_->pinnedParticle(), rebuilt_, &exact_));
      stencilsChanged_ = false;
      ++ppeAssemblies_;
    }
    ppeRightHandSide(dt, op);
  }
  double *phi = phi_ >= 0 ? ps_.data(phi_) : ps_.data(p_); // the unknown: the increment, or p itself
  PetscCall(solvePpe(dt, phi, &report_.ppe));
  if (!orth_.active()) PetscCall(solveBalancePressure(dt, op));
  if (phi_ >= 0) {
    double *p = ps_.data(p_);
    for (PetscInt i = 0; i < n; ++i) p[i] = opt_.pressureIncrement * p[i] + phi[i];
    PetscCall(halo_.refreshReals(p, 1));
  }
  PetscReal amax = 0;
  PetscCall(correctVelocity(dt, op, phi, &amax));
  PetscCallMPI(MPI_Allreduce(&amax, &amax_, 1, MPIU_REAL, MPI_MAX, comm_));
  for (PetscInt pass = 1; pass < opt_.ppePasses; ++pass) PetscCall(projectAgain(dt, op));
  if (filter_.active()) PetscCall(filterVelocity());
  storeRowResidual(op);
  PetscFunctionReturn(PETSC_SUCCESS);
}

// -projection_filter: u -= eps h^4 L(L u) after the projection. With -singular_subtraction it acts
// on the smooth part u - r, as the other operators do, whose dummies mirror about u_w - r_w.
template <int Dim>
PetscErrorCode Simulation<Dim>::filterVelocity()
{
  PetscFunctionBeginUser;
  const double *uw    = homogeneous_ ? nullptr : ps_.data(wallVel_);
  const bool    split = corner_.active() && !homogeneous_;
  if (split) {
    corner_.removeFrom(ps_, *scene_, ps_.data(vel_));
    filterWall_.assign(uw, uw + static_cast<size_t>(ps_.numTotal()) * Dim);
    for (size_t k = 0; k < filterWall_.size(); ++k) filterWall_[k] -= corner_.wallShare()[k];
    uw = filterWall_.data();
  }
  PetscCall(filter_.apply(ps_, halo_, mirror_, st_, uw, h_, hField_ >= 0 ? ps_.data(hField_) : nullptr, ps_.data(vel_)));
  if (split) corner_.restoreTo(ps_, *scene_, ps_.data(vel_));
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

template void Simulation<2>::markWallJumpRows();
template PetscErrorCode Simulation<2>::subtractOldPressureGradient(PetscReal);
template void Simulation<2>::ppeRightHandSide(PetscReal, const GfdOperators<2> &, bool);
template void Simulation<2>::relaxCarriedDivergence(PetscReal, const GfdOperators<2> &, const double *);
template void Simulation<2>::storeRowResidual(const GfdOperators<2> &);
template PetscErrorCode Simulation<2>::project(PetscReal);
template PetscErrorCode Simulation<2>::filterVelocity();
template PetscErrorCode Simulation<2>::solvePpe(PetscReal, double *, SolveStats *);
template PetscErrorCode Simulation<2>::correctVelocity(PetscReal, const GfdOperators<2> &, const double *, PetscReal *);
template PetscErrorCode Simulation<2>::projectAgain(PetscReal, const GfdOperators<2> &);

} // namespace gfdmix
