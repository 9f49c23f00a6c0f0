// Adaptive time step from the CFL, viscous and acceleration limits.
#include <gfdmix/core/options.hpp>
#include <gfdmix/solver/time_step.hpp>
#include <cmath>

namespace gfdmix {

PetscErrorCode TimeStep::setFromOptions(MPI_Comm comm)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, nullptr, "Time step", "gfdmix");
  PetscCall(GfdOptionsRangeReal("-cfl", "Advective limit C_u in dt <= C_u h / U_max", &cfl_, 0, Bound::Open, 1, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-dt_viscous", "Viscous limit factor in dt <= c h^2 / nu_max", &viscous_, 0, Bound::Open, 1, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-dt_accel", "Acceleration limit factor in dt <= c sqrt(h / |a|_max)", &accel_, 0, Bound::Open, 1, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-dt", "Fixed time step [s] (0: adaptive)", &dtFixed_, 0, Bound::Closed, 1e6, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-dt_min", "Floor below which a collapsing time step stops the run [s]", &dtMin_, 0, Bound::Open, 1e6, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-dt_max", "Largest adaptive time step [s]", &dtMax_, 0, Bound::Open, 1e30, Bound::Closed, nullptr));
  PetscOptionsEnd();
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode TimeStep::compute(PetscReal h, PetscReal umax, PetscReal numax, PetscReal amax, PetscReal *dt, const char **limiter) const
{
  PetscFunctionBeginUser;
  if (dtFixed_ > 0) {
    *dt      = dtFixed_;
    *limiter = "fixed";
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  *dt      = dtMax_;
  *limiter = "dt_max";
  auto take = [&](PetscReal v, const char *name) {
    if (v < *dt) {
      *dt      = v;
      *limiter = name;
    }
  };
  if (umax > 0) take(cfl_ * h / umax, "cfl");
  if (numax > 0) take(viscous_ * h * h / numax, "viscous");
  if (amax > 0) take(accel_ * std::sqrt(h / amax), "accel");
  PetscCheck(*dt >= dtMin_, PETSC_COMM_WORLD, PETSC_ERR_NOT_CONVERGED, "Time step collapsed: dt = %g (limited by %s) is below -dt_min %g", (double)*dt, *limiter,
             (double)dtMin_);
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace gfdmix
