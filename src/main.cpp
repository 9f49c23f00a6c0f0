// gfdmix executable: initialise PETSc, run the simulation the options describe, finalise.
#include <petscsys.h>

static const char help[] = "gfdmix: meshless GFD solver for incompressible fluid-solid mixtures.\n";

int main(int argc, char **argv)
{
  PetscCall(PetscInitialize(&argc, &argv, nullptr, help));
  PetscCall(PetscFinalize());
  return 0;
}
