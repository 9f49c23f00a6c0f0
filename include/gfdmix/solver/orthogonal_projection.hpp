// The orthogonal projection (-projection orthogonal): u = u* - dt G p with p the least-squares
// solution of G p = u*/dt, i.e. G^T G p = G^T u*/dt, where G is the projection gradient of fluid
// pressures extended evenly to walls and dummies (the extension of WallMirror::applyEven). It is
// the orthogonal projection onto the complement of G's range, so rho(P) = 1 and |P| = 1, and the
// frozen step decays at every time step; its divergence is -G^T, consistent (second order) on a
// lattice but not on a disordered cloud (tests/unit/test_projection_constructions.cpp,
// docs/walls.md). So it is offered for fixed particles (-eulerian) only. It assumes walls without
// normal velocity (the wall velocity enters only through the viscous term).
//
// Matrices (MatMPIAIJ, rows and columns in PPE numbering): Y, the identity on fluid rows, the
// fluid-neighbour average on wall rows and the mirror fit's weights on dummy rows; X = Y Y (the
// extension, with fluid columns only); G_e = G X; N = G_e^T G_e plus the identity on the rows of
// walls and dummies, with the constant on fluid rows as its null space. On fixed particles all of
// them are built once.
//
// -projection symmetric keeps G_e and the source G_e^T u*/dt and replaces G_e^T G_e by K, the
// nearest-neighbour (five-point on a lattice) Laplacian of the fluid pressures with no pair across
// a wall: the cell-centred approximate projection of Almgren, Bell & Szymczak (SIAM J. Sci. Comput.
// 17, 1996) on particles. P = I - G_e K^-1 G_e^T is symmetric and positive semi-definite, and its
// eigenvalues lie in [0, 1] where G_e^T G_e <= 2 K (measured: [0.01, 1] on the cavity's clouds).
// -projection_laplacian kernel takes K's weights from eq. 13 instead of 1/r^2 for the nearest pairs.
//
// -projection_extension_odd: the wall pressures are unknowns too, and a dummy's pressure is
// 2 p_foot - p(x_m) (p_foot the wall particle at the foot of its mirror line, p(x_m) the mirror
// fit), so that the constant on fluid and walls is the null space and G_e^T sees flow into a wall.
// Every variant is a diagnostic: at Re = 1000 none forms the cavity's vortex (docs/walls.md).
#pragma once
#include <gfdmix/gfd/operators.hpp>
#include <gfdmix/solver/projection.hpp>
#include <gfdmix/solver/wall_mirror.hpp>
#include <petscksp.h>

namespace gfdmix {

template <int Dim>
class OrthogonalProjection {
public:
  enum class Variant { Approximate, Orthogonal, Symmetric };
  // spacing: the cloud's dx (the compact Laplacian pairs particles closer than 1.3 dx).
  PetscErrorCode setFromOptions(MPI_Comm comm, PetscReal spacing);
  bool           active() const { return kind_ != Variant::Approximate; }
  const char    *name() const { return kind_ == Variant::Symmetric ? "symmetric" : "orthogonal"; }
  // Forms G_e and N for the current stencils (only when structureChanged or not yet built).
  PetscErrorCode build(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const GfdOperators<Dim> &op, const WallMirror<Dim> &mirror,
                       const std::vector<PetscInt> &rowIndex, bool structureChanged);
  // p on owned particles (fluid: the solution, warm-started from p; walls and dummies: its
  // extension) for the fluid velocities u* (Dim per particle, owned entries read). With tau > dt
  // (-ppe_divergence_relaxation) the source is G_e^T ((u* - u)/dt + u/tau): the predictor's change
  // is projected in full and the divergence u carries in at the rate 1/tau.
  PetscErrorCode solve(const double *ustar, const double *u, PetscReal dt, PetscReal tau, PetscBool warmStart, double *p, SolveStats *stats);
  PetscErrorCode destroy();

private:
  PetscErrorCode extension(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const WallMirror<Dim> &mirror, const std::vector<PetscInt> &rowIndex, PetscInt lo);
  PetscErrorCode feet(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const WallMirror<Dim> &mirror, std::vector<PetscInt> *foot) const;
  // Pressure unknowns: fluid particles, and with the odd extension the wall particles too.
  bool unknown(const ParticleSet<Dim> &ps, PetscInt i) const { return isFluid(ps.kind[i]) || (oddExtension_ && ps.kind[i] == static_cast<int>(Kind::Wall)); }
  PetscErrorCode normalMatrix(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const GfdOperators<Dim> &op, const std::vector<PetscInt> &rowIndex);
  PetscErrorCode compactLaplacian(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const GfdOperators<Dim> &op, const std::vector<PetscInt> &rowIndex);

  MPI_Comm  comm_   = MPI_COMM_NULL;
  Variant   kind_          = Variant::Approximate;
  PetscReal spacing_       = 0;
  PetscReal compactRadius_ = 1.3; // in dx: the four lattice neighbours, not the diagonal ones
  PetscBool kernelLaplacian_ = PETSC_FALSE;
  PetscBool oddExtension_    = PETSC_FALSE;
  PetscInt  n_      = 0; // owned particles (PPE rows of this rank)
  Mat       X_ = nullptr, Ge_ = nullptr, N_ = nullptr;
  Vec       u_ = nullptr, b_ = nullptr, x_ = nullptr, pall_ = nullptr;
  KSP       ksp_ = nullptr;
};

} // namespace gfdmix
