// What a run reports and checks: divergence, energy, conserved totals, health, progress line.
#include <gfdmix/app/simulation.hpp>
#include <gfdmix/core/log_events.hpp>
#include <cmath>

namespace gfdmix {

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

template PetscErrorCode Simulation<2>::reportConserved();
template PetscErrorCode Simulation<2>::diagnose(bool);
template PetscErrorCode Simulation<2>::reportCarried(const double *);
template PetscErrorCode Simulation<2>::checkHealth(PetscReal);
template PetscErrorCode Simulation<2>::checkParticleCount();
template PetscErrorCode Simulation<2>::checkStencils();
template PetscErrorCode Simulation<2>::fail(PetscInt, const char *);
template PetscErrorCode Simulation<2>::monitor(bool);
template PetscErrorCode Simulation<2>::reportMemory();

} // namespace gfdmix
