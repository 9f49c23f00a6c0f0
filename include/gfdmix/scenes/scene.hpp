// A scene: the geometry, initial particles, boundary data and the physics terms a case needs.
#pragma once
#include <gfdmix/physics/term.hpp>
#include <memory>
#include <string>
#include <vector>

namespace gfdmix {

// Leading term of the flow next to a discontinuity of the wall velocity (a lid end): a Stokes
// solution u, p (div u = 0, nu lap u = grad p) that meets the wall velocities of both walls, and the
// singular point it belongs to.
template <int Dim>
struct SingularFlow {
  Point<Dim> u = Point<Dim>::Zero();
  PetscReal  p = 0;
  Point<Dim> corner = Point<Dim>::Zero();
};

template <int Dim>
class Scene {
public:
  virtual ~Scene() = default;
  virtual const char    *name() const = 0;
  virtual PetscErrorCode setFromOptions(MPI_Comm comm) = 0;
  // Box holding every particle (walls and dummies too) for the whole run.
  virtual Box<Dim> domain() const = 0;
  // Region fluid particles must stay in; leaving it stops the run.
  virtual Box<Dim>  fluidRegion() const = 0;
  virtual PetscReal spacing() const = 0;          // initial particle spacing dx
  virtual PetscReal smoothingLength() const = 0;  // h (the largest, on a graded or stretched cloud)
  // h of a particle whose cell is spacing() wide: h_i / this is the particle's own spacing.
  virtual PetscReal nominalSmoothingLength() const { return smoothingLength(); }
  virtual PetscReal referenceSpeed() const = 0;   // for the CFL limit (e.g. the lid speed)
  virtual std::vector<std::string> termNames() const = 0;
  virtual TermParameters<Dim>      termParameters() const = 0;
  // Registers the scene's own fields (velocity, pressure, normal...).
  virtual PetscErrorCode registerFields(ParticleSet<Dim> &ps) = 0;
  // Creates this rank's share of the initial particles (by global id; migration sorts them out).
  virtual PetscErrorCode createParticles(ParticleSet<Dim> &ps, int rank, int size) = 0;
  // Global id of the particle whose pressure is pinned to 0, or -1 for none.
  virtual PetscInt pinnedParticle() const = 0;
  // Number of dummy layers behind the walls (0 without walls).
  virtual PetscInt wallLayers() const { return 0; }
  // Mirror image inside the fluid of the dummy particle at x, for mirrored (antisymmetric)
  // no-slip dummy velocities; false if the scene has none.
  virtual bool mirrorPoint(const Point<Dim> &, Point<Dim> *) const { return false; }
  // The singular flow of the nearest wall-velocity discontinuity at x (-ppe_exact_singular,
  // -singular_subtraction); false if the scene has none.
  virtual bool singularFlow(const Point<Dim> &, SingularFlow<Dim> *) const { return false; }
  virtual PetscErrorCode view(MPI_Comm comm) const = 0;
};

template <int Dim>
PetscErrorCode CreateScene(const std::string &name, std::unique_ptr<Scene<Dim>> *scene);
const char *KnownSceneNames();

} // namespace gfdmix
