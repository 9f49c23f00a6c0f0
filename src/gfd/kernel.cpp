// Quintic spline kernel and its derivative.
#include <gfdmix/gfd/kernel.hpp>
#include <cmath>

namespace gfdmix {

static inline PetscReal Pow5(PetscReal a) { return a * a * a * a * a; }
static inline PetscReal Pow4(PetscReal a) { return a * a * a * a; }

PetscReal QuinticKernel(PetscReal q)
{
  if (q < 0 || q >= 3) return 0;
  PetscReal w = Pow5(3 - q);
  if (q < 2) w -= 6 * Pow5(2 - q);
  if (q < 1) w += 15 * Pow5(1 - q);
  return w;
}

PetscReal QuinticKernelDerivative(PetscReal q)
{
  if (q < 0 || q >= 3) return 0;
  PetscReal dw = -5 * Pow4(3 - q);
  if (q < 2) dw += 30 * Pow4(2 - q);
  if (q < 1) dw -= 75 * Pow4(1 - q);
  return dw;
}

// Morris, Fox & Zhu (1997): 1/120 (1D), 7/(478 pi) (2D), 1/(120 pi) (3D), over h^dim.
PetscReal QuinticKernelNormalisation(int dim)
{
  switch (dim) {
  case 1: return 1.0 / 120.0;
  case 2: return 7.0 / (478.0 * M_PI);
  default: return 1.0 / (120.0 * M_PI);
  }
}

} // namespace gfdmix
