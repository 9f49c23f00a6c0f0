// Bounded option readers with messages that name the option, the value and the accepted range.
#include <gfdmix/core/options.hpp>

namespace gfdmix {

PetscErrorCode OptionsRangeReal(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], PetscReal *value,
                                PetscReal lo, Bound loKind, PetscReal hi, Bound hiKind, PetscBool *set)
{
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsReal(opt, text, man, *value, value, set));
  const bool okLo = loKind == Bound::Open ? *value > lo : *value >= lo;
  const bool okHi = hiKind == Bound::Open ? *value < hi : *value <= hi;
  const char *pre = PetscOptionsObject->prefix ? PetscOptionsObject->prefix : "";
  PetscCheck(okLo && okHi, PetscOptionsObject->comm, PETSC_ERR_ARG_OUTOFRANGE, "Option -%s%s = %g is out of range: accepted %s%g, %g%s", pre, opt + 1,
             (double)*value, loKind == Bound::Open ? "(" : "[", (double)lo, (double)hi, hiKind == Bound::Open ? ")" : "]");
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OptionsRangeInt(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], PetscInt *value, PetscInt lo,
                               PetscInt hi, PetscBool *set)
{
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsInt(opt, text, man, *value, value, set));
  const char *pre = PetscOptionsObject->prefix ? PetscOptionsObject->prefix : "";
  PetscCheck(*value >= lo && *value <= hi, PetscOptionsObject->comm, PETSC_ERR_ARG_OUTOFRANGE,
             "Option -%s%s = %" PetscInt_FMT " is out of range: accepted [%" PetscInt_FMT ", %" PetscInt_FMT "]", pre, opt + 1, *value, lo, hi);
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode OptionsTwoWay(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], const char off[], const char on[],
                             PetscBool *flag)
{
  const char *names[] = {off, on};
  PetscInt    k       = *flag ? 1 : 0;
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsEList(opt, text, man, names, 2, names[k], &k, nullptr));
  *flag = k == 1 ? PETSC_TRUE : PETSC_FALSE;
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace gfdmix
