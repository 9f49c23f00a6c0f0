// -(u . grad) u with the GFD gradient tensor (eq. 9 applied per component).
#include <gfdmix/physics/convection.hpp>

namespace gfdmix {

template <int Dim>
PetscErrorCode Convection<Dim>::addAcceleration(const TermContext<Dim> &ctx, const double *u, double *acc)
{
  PetscFunctionBeginUser;
  const PetscInt n = ctx.ps.numOwned();
  grad_.resize(static_cast<size_t>(n) * Dim * Dim);
  ctx.op.gradientTensor(u, grad_.data());
  for (PetscInt i = 0; i < n; ++i) {
    if (!isFluid(ctx.ps.kind[i])) continue;
    for (int b = 0; b < Dim; ++b) {
      double c = 0;
      for (int a = 0; a < Dim; ++a) c += u[i * Dim + a] * grad_[(i * Dim + a) * Dim + b];
      acc[i * Dim + b] -= c;
    }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

template class Convection<2>;
template class Convection<3>;

} // namespace gfdmix
