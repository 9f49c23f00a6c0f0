// Quintic spline kernel of Morris et al. (1997), paper eq. (8); support radius 3h.
#pragma once
#include <gfdmix/core/petsc_compat.hpp>

namespace gfdmix {

constexpr PetscReal kKernelSupport = 3.0; // support radius in units of h

// Un-normalised W(q), q = |r|/h. The constant cancels in every renormalised GFD operator.
PetscReal QuinticKernel(PetscReal q);
// dW/dq of the same, for plain kernel sums (e.g. a Fickian shifting gradient).
PetscReal QuinticKernelDerivative(PetscReal q);
// Normalisation so that the integral of W(|r|/h)/h^dim over space is 1.
PetscReal QuinticKernelNormalisation(int dim);

} // namespace gfdmix
