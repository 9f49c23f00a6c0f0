// Uniform body force at fluid particles.
#include <gfdmix/physics/body_force.hpp>

namespace gfdmix {

template <int Dim>
PetscErrorCode BodyForce<Dim>::addAcceleration(const TermContext<Dim> &ctx, const double *, double *acc)
{
  PetscFunctionBeginUser;
  for (PetscInt i = 0; i < ctx.ps.numOwned(); ++i)
    if (isFluid(ctx.ps.kind[i]))
      for (int d = 0; d < Dim; ++d) acc[i * Dim + d] += g_[d];
  PetscFunctionReturn(PETSC_SUCCESS);
}

template class BodyForce<2>;
template class BodyForce<3>;

} // namespace gfdmix
