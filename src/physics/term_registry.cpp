// Name -> term factory. A scene names its terms; only those are constructed.
#include <gfdmix/physics/body_force.hpp>
#include <gfdmix/physics/convection.hpp>
#include <gfdmix/physics/viscosity.hpp>

namespace gfdmix {

const char *KnownTermNames() { return "viscosity, body_force, convection"; }

template <int Dim>
PetscErrorCode CreateTerm(const std::string &name, const TermParameters<Dim> &params, std::unique_ptr<Term<Dim>> *term)
{
  PetscFunctionBeginUser;
  if (name == "viscosity") *term = std::make_unique<Viscosity<Dim>>(params.nu);
  else if (name == "convection") *term = std::make_unique<Convection<Dim>>();
  else if (name == "body_force") *term = std::make_unique<BodyForce<Dim>>(params.gravity);
  else SETERRQ(PETSC_COMM_WORLD, PETSC_ERR_ARG_UNKNOWN_TYPE, "Unknown physics term '%s'; known terms: %s", name.c_str(), KnownTermNames());
  PetscFunctionReturn(PETSC_SUCCESS);
}

template PetscErrorCode CreateTerm<2>(const std::string &, const TermParameters<2> &, std::unique_ptr<Term<2>> *);
template PetscErrorCode CreateTerm<3>(const std::string &, const TermParameters<3> &, std::unique_ptr<Term<3>> *);

} // namespace gfdmix
