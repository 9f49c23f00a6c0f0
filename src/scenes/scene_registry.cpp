// Name -> scene factory: -scene picks one; only that scene is constructed.
#include <gfdmix/scenes/cavity.hpp>

namespace gfdmix {

const char *KnownSceneNames() { return "cavity"; }

template <>
PetscErrorCode CreateScene<2>(const std::string &name, std::unique_ptr<Scene<2>> *scene)
{
  PetscFunctionBeginUser;
  if (name == "cavity") *scene = std::make_unique<CavityScene>();
  else SETERRQ(PETSC_COMM_WORLD, PETSC_ERR_ARG_UNKNOWN_TYPE, "Option -scene %s is not a known scene; known: %s", name.c_str(), KnownSceneNames());
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace gfdmix
