// Convective acceleration -(u . grad) u, for particles held fixed in space (-eulerian).
// In the Lagrangian frame the particles carry it by moving, so this term is not built there.
#pragma once
#include <gfdmix/physics/term.hpp>

namespace gfdmix {

template <int Dim>
class Convection : public Term<Dim> {
public:
  const char *name() const override { return "convection"; }
  PetscErrorCode addAcceleration(const TermContext<Dim> &ctx, const double *u, double *acc) override;

private:
  std::vector<double> grad_;
};

} // namespace gfdmix
