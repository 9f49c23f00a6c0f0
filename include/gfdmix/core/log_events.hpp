// Profiling stages and events, registered once so -log_view splits run time by phase.
#pragma once
#include <gfdmix/core/petsc_compat.hpp>

namespace gfdmix {

struct LogEvents {
  PetscClassId classId = 0;
  PetscLogStage setup = 0, timeLoop = 0, output = 0, spectrum = 0; // spectrum: -frozen_spectrum
  PetscLogEvent migrate = 0, halo = 0, neighbors = 0, stencils = 0, predictor = 0;
  PetscLogEvent ppeAssembly = 0, ppeSolve = 0, correction = 0, filter = 0, shifting = 0, write = 0;
  PetscLogEvent termState = 0; // the terms' own state: wall values, beginStep, endStep (the solid fraction)
};

// Registers on first call; later calls return the same ids.
PetscErrorCode GetLogEvents(const LogEvents **events);

} // namespace gfdmix
