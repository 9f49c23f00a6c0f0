// Newtonian viscous term of one phase: nu * laplacian(u) (the single-phase form of eq. 15).
#pragma once
#include <gfdmix/physics/term.hpp>

namespace gfdmix {

template <int Dim>
class Viscosity : public Term<Dim> {
public:
  explicit Viscosity(PetscReal nu) : nu_(nu) {}
  const char *name() const override { return "viscosity"; }
  PetscErrorCode addAcceleration(const TermContext<Dim> &ctx, const double *u, double *acc) override;
  PetscReal maxViscosity(const ParticleSet<Dim> &) const override { return nu_; }

private:
  PetscReal           nu_;
  std::vector<double> lap_;
};

} // namespace gfdmix
