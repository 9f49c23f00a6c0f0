// Viscous acceleration nu * laplacian(u) at fluid particles.
#include <gfdmix/physics/viscosity.hpp>

namespace gfdmix {

template <int Dim>
PetscErrorCode Viscosity<Dim>::addAcceleration(const TermContext<Dim> &ctx, const double *u, double *acc)
{
  PetscFunctionBeginUser;
  const PetscInt n = ctx.ps.numOwned();
  lap_.resize(static_cast<size_t>(n) * Dim);
  ctx.op.laplacian(u, Dim, lap_.data());
  for (PetscInt i = 0; i < n; ++i)
    if (isFluid(ctx.ps.kind[i]))
      for (int d = 0; d < Dim; ++d) acc[i * Dim + d] += nu_ * lap_[i * Dim + d];
  PetscFunctionReturn(PETSC_SUCCESS);
}

template class Viscosity<2>;
template class Viscosity<3>;

} // namespace gfdmix
