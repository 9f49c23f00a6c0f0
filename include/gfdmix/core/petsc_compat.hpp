// Bridges PETSc 3.18 (Debian 12) and later releases.
#pragma once
#include <petscsys.h>
#include <petscversion.h>

#if PETSC_VERSION_LT(3, 19, 0)
  #define PETSC_SUCCESS 0 // named success code arrived in 3.19
#endif
