// Uniform body force g (paper eq. 4).
#pragma once
#include <gfdmix/physics/term.hpp>

namespace gfdmix {

template <int Dim>
class BodyForce : public Term<Dim> {
public:
  explicit BodyForce(const Point<Dim> &g) : g_(g) {}
  const char *name() const override { return "body_force"; }
  PetscErrorCode addAcceleration(const TermContext<Dim> &ctx, const double *u, double *acc) override;

private:
  Point<Dim> g_;
};

} // namespace gfdmix
