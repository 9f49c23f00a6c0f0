// -frozen_spectrum: whether the step a run ends with is a contraction where the run stands, at the
// run's own spacing, without the dense operator (one projection per unknown): Arnoldi on the frozen
// projection P and step S (frozen_step_operator.cpp), linearised about the final state.
#include <gfdmix/app/simulation.hpp>
#include <gfdmix/core/arnoldi.hpp>
#include <gfdmix/core/log_events.hpp>

namespace gfdmix {

template <int Dim>
PetscErrorCode Simulation<Dim>::reportFrozenSpectrum()
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  const PetscReal dt = opt_.spectrumDt > 0 ? opt_.spectrumDt : report_.dt;
  PetscCheck(dt > 0, comm_, PETSC_ERR_ARG_WRONG, "-frozen_spectrum %" PetscInt_FMT ": the run took no step, so there is no time step to probe with; give -frozen_spectrum_dt > 0 (and let the run take a step: the wall balance's clip pattern is that of the last step)", opt_.spectrumSteps);
  PetscCall(PetscLogStagePush(ev->spectrum));
  const char *what[2] = {"projection P", "step S"};
  for (int terms = 0; terms < 2; ++terms) {
    const double t0 = MPI_Wtime();
    PetscInt     n  = 0;
    PetscCall(frozenStepBegin(dt, terms == 1, &n));
    ArnoldiEstimate est;
    // A progress line at every check of the Ritz values: a probe at dx = 0.0125 takes many minutes.
    const ArnoldiMonitor progress = [&](const ArnoldiEstimate &e) {
      return PetscPrintf(comm_, "  Arnoldi step %4" PetscInt_FMT ": |lambda| - 1 = %+.4e, residual %.2e, %.1f s\n", e.steps, std::abs(e.value) - 1, e.residual, MPI_Wtime() - t0);
    };
    PetscCall(ArnoldiOutermost([this](const double *x, double *y) { return frozenStepApply(x, y); }, n, ArnoldiSettings{opt_.spectrumSteps, 25, opt_.spectrumBasis, opt_.spectrumTol}, &est, progress));
    PetscCall(frozenStepEnd());
    PetscCall(PetscPrintf(comm_, "Frozen %s at t = %g, dt = %g (%" PetscInt_FMT " unknowns): outermost Ritz value %.10f %+.10fi, |lambda| - 1 = %.4e, residual %.2e after %" PetscInt_FMT " Arnoldi steps (%s), %.1f s\n",
                          what[terms], (double)t_, (double)dt, n, est.value.real(), est.value.imag(), std::abs(est.value) - 1, est.residual, est.steps,
                          est.confirmed ? "confirmed" : "NOT confirmed: raise -frozen_spectrum", MPI_Wtime() - t0));
  }
  PetscCall(PetscLogStagePop());
  PetscFunctionReturn(PETSC_SUCCESS);
}

template PetscErrorCode Simulation<2>::reportFrozenSpectrum();

} // namespace gfdmix
