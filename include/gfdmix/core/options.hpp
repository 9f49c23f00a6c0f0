// Bounded option readers: an out-of-range value stops with the option's name, its value and the
// accepted range (PETSc 3.18 has bounded readers for integers only).
#pragma once
#include <gfdmix/core/petsc_compat.hpp>

namespace gfdmix {

enum class Bound { Closed, Open };

PetscErrorCode OptionsRangeReal(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], PetscReal *value,
                                PetscReal lo, Bound loKind, PetscReal hi, Bound hiKind, PetscBool *set);
PetscErrorCode OptionsRangeInt(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], PetscInt *value, PetscInt lo,
                               PetscInt hi, PetscBool *set);
// A choice between two named values: *flag is PETSC_TRUE for `on`, PETSC_FALSE for `off`.
PetscErrorCode OptionsTwoWay(PetscOptionItems *PetscOptionsObject, const char opt[], const char text[], const char man[], const char off[], const char on[],
                             PetscBool *flag);

} // namespace gfdmix

// Use inside a PetscOptionsBegin/End block; *value holds the default on entry.
#define GfdOptionsRangeReal(opt, text, value, lo, loKind, hi, hiKind, set) \
  gfdmix::OptionsRangeReal(PetscOptionsObject, opt, text, "gfdmix", value, lo, loKind, hi, hiKind, set)
#define GfdOptionsRangeInt(opt, text, value, lo, hi, set) gfdmix::OptionsRangeInt(PetscOptionsObject, opt, text, "gfdmix", value, lo, hi, set)
#define GfdOptionsTwoWay(opt, text, off, on, flag)        gfdmix::OptionsTwoWay(PetscOptionsObject, opt, text, "gfdmix", off, on, flag)
