// Physics terms: units a scene switches on by name. Each registers only the fields it needs and
// adds its acceleration to the projection's predictor (paper eq. 20).
#pragma once
#include <gfdmix/gfd/operators.hpp>
#include <memory>
#include <string>

namespace gfdmix {

template <int Dim>
struct TermContext {
  ParticleSet<Dim>        &ps;
  const GfdOperators<Dim> &op;
  PetscReal                t = 0, dt = 0;
};

// Material and forcing parameters a scene hands to the terms it names.
template <int Dim>
struct TermParameters {
  PetscReal  nu      = 1e-3;                  // kinematic viscosity of a single phase
  Point<Dim> gravity = Point<Dim>::Zero();
};

template <int Dim>
class Term {
public:
  virtual ~Term() = default;
  virtual const char *name() const = 0;
  // Register the fields this term owns (called once, before particles are created).
  virtual PetscErrorCode registerFields(ParticleSet<Dim> &) { return PETSC_SUCCESS; }
  // acc (Dim per owned particle) += this term's acceleration, for fluid particles; u has current
  // ghost values.
  virtual PetscErrorCode addAcceleration(const TermContext<Dim> &ctx, const double *u, double *acc) = 0;
  // Largest kinematic viscosity this term applies (for the viscous time-step limit).
  virtual PetscReal maxViscosity(const ParticleSet<Dim> &) const { return 0; }
};

// Creates the term called `name`; an unknown name is an error that lists the known ones.
template <int Dim>
PetscErrorCode CreateTerm(const std::string &name, const TermParameters<Dim> &params, std::unique_ptr<Term<Dim>> *term);
const char *KnownTermNames();

} // namespace gfdmix
