// Time-step control (method notes section 4): the smallest of the advective (CFL), viscous and
// acceleration limits, or a fixed -dt; reports which limit is active.
#pragma once
#include <gfdmix/core/petsc_compat.hpp>

namespace gfdmix {

class TimeStep {
public:
  PetscErrorCode setFromOptions(MPI_Comm comm);
  // umax, numax, amax are global maxima. Fails if the step falls below the floor -dt_min.
  PetscErrorCode compute(PetscReal h, PetscReal umax, PetscReal numax, PetscReal amax, PetscReal *dt, const char **limiter) const;
  PetscReal      fixed() const { return dtFixed_; }

private:
  PetscReal cfl_ = 0.2, viscous_ = 0.125, accel_ = 0.25, dtFixed_ = 0, dtMin_ = 1e-9, dtMax_ = 1e30;
};

} // namespace gfdmix
