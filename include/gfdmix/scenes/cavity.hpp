// Lid-driven cavity: unit square, lid y = 1 moving in +x (speed 1, or the regularised profile
// 16 x^2 (1 - x)^2 with -lid_profile regularised, or 1 with C2 ramps at the ends with -lid_profile
// ramped), no-slip walls elsewhere.
// Fluid particles on the lattice (i + 1/2) dx; wall particles on the boundary lines at spacing dx
// and dummy layers behind them, so every fluid and wall stencil has a full kernel support.
#pragma once
#include <gfdmix/scenes/scene.hpp>

namespace gfdmix {

class CavityScene : public Scene<2> {
public:
  const char    *name() const override { return "cavity"; }
  PetscErrorCode setFromOptions(MPI_Comm comm) override;
  Box<2>         domain() const override;
  Box<2>         fluidRegion() const override { return Box<2>(); }
  PetscReal      spacing() const override { return dx_; }
  PetscReal      smoothingLength() const override { return hFactor_ * dx_ * (1 + stretch_); }
  PetscReal      nominalSmoothingLength() const override { return hFactor_ * dx_; }
  PetscReal      referenceSpeed() const override { return 1.0; }
  std::vector<std::string> termNames() const override;
  TermParameters<2>        termParameters() const override;
  PetscErrorCode registerFields(ParticleSet<2> &ps) override;
  PetscErrorCode createParticles(ParticleSet<2> &ps, int rank, int size) override;
  PetscInt       pinnedParticle() const override { return pinned_; }
  PetscErrorCode view(MPI_Comm comm) const override;
  PetscInt       wallLayers() const override { return layers_; }
  // Reflection through the wall line(s) the dummy lies behind (through the corner point for corner dummies).
  bool mirrorPoint(const Point<2> &x, Point<2> *xm) const override
  {
    for (int d = 0; d < 2; ++d) (*xm)[d] = x[d] < 0 ? -x[d] : (x[d] > 1 ? 2 - x[d] : x[d]);
    return true;
  }
  bool singularFlow(const Point<2> &x, SingularFlow<2> *s) const override;
  double lidSpeed(double x) const;
  // Refinement level of the lattice point x (0 outside the refined region: the squares around the
  // lid ends, or the band below the lid).
  int refinementLevel(const Point<2> &x) const;

private:
  PetscReal re_ = 1000, dx_ = 0.05, hFactor_ = 1.0, jitter_ = 0;
  PetscBool movingCorners_ = PETSC_FALSE;
  // The paper's two-phase case (-mixture): solid fraction alpha_left / alpha_right in the two
  // halves at t = 0, the material of its Table 1.
  PetscBool       mixture_ = PETSC_FALSE;
  MixtureMaterial mix_;
  PetscReal       alphaLeft_ = 0.0, alphaRight_ = 0.5;
  Point<2>        gravity_ = Point<2>::Zero();
  enum class LidProfile { Uniform, Regularised, Ramped };
  LidProfile profile_ = LidProfile::Uniform;
  PetscReal  ramp_    = 0.1; // -lid_ramp
  PetscInt  n_ = 20, layers_ = 2, pinned_ = -1;
  // Graded cloud (-refine_levels L, -refine_radius R): level l in 1..L has spacing dx / 2^l in the
  // squares of half-width R / 2^(l-1) centred on the lid ends.
  PetscInt  levels_ = 0;
  PetscReal refineRadius_ = 0.2;
  bool      refineLid_    = false; // -refine_region lid: a band below the whole lid instead
  PetscReal hRamp_        = 0;     // -refine_h_ramp
  // Stretched cloud (-stretch a): every coordinate of the uniform cloud mapped by
  // X(s) = s - a sin(2 pi s) / (2 pi), spacing (1 - a) dx at the walls and (1 + a) dx mid-cavity.
  PetscReal stretch_ = 0;
  Point<2>  stretched(const Point<2> &lattice) const;
  double    refinementDistance(const Point<2> &x) const;
  double    smoothingLengthAt(const Point<2> &lattice, int level) const;
  int       vel_ = -1, p_ = -1, normal_ = -1, layer_ = -1, hField_ = -1;
  void      addFluidLevel(ParticleSet<2> &ps, int level, PetscInt *gid, int rank, int size) const;
  void      addBoundaryLevel(ParticleSet<2> &ps, int level, PetscInt *gid, int rank, int size);
};

} // namespace gfdmix
