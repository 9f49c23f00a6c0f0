// Registration of gfdmix's PetscLog stages and events.
#include <gfdmix/core/log_events.hpp>

namespace gfdmix {

PetscErrorCode GetLogEvents(const LogEvents **events)
{
  static LogEvents ev;
  static bool      registered = false;
  PetscFunctionBeginUser;
  if (!registered) {
    PetscCall(PetscClassIdRegister("gfdmix", &ev.classId));
    PetscCall(PetscLogStageRegister("Setup", &ev.setup));
    PetscCall(PetscLogStageRegister("TimeLoop", &ev.timeLoop));
    PetscCall(PetscLogStageRegister("Output", &ev.output));
    PetscCall(PetscLogStageRegister("FrozenSpectrum", &ev.spectrum));
    PetscCall(PetscLogEventRegister("GFDMigrate", ev.classId, &ev.migrate));
    PetscCall(PetscLogEventRegister("GFDHalo", ev.classId, &ev.halo));
    PetscCall(PetscLogEventRegister("GFDNeighbors", ev.classId, &ev.neighbors));
    PetscCall(PetscLogEventRegister("GFDStencils", ev.classId, &ev.stencils));
    PetscCall(PetscLogEventRegister("GFDPredictor", ev.classId, &ev.predictor));
    PetscCall(PetscLogEventRegister("GFDPPEAssembly", ev.classId, &ev.ppeAssembly));
    PetscCall(PetscLogEventRegister("GFDPPESolve", ev.classId, &ev.ppeSolve));
    PetscCall(PetscLogEventRegister("GFDCorrection", ev.classId, &ev.correction));
    PetscCall(PetscLogEventRegister("GFDFilter", ev.classId, &ev.filter));
    PetscCall(PetscLogEventRegister("GFDShifting", ev.classId, &ev.shifting));
    PetscCall(PetscLogEventRegister("GFDWrite", ev.classId, &ev.write));
    PetscCall(PetscLogEventRegister("GFDTermState", ev.classId, &ev.termState));
    registered = true;
  }
  *events = &ev;
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace gfdmix
