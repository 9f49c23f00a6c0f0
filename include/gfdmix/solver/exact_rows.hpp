// PPE rows built as the product of the projection's own divergence and gradient (an exact
// projection on those rows). The PPE Laplacian (eq. 13) is not D G, so after the velocity
// correction D u = D u* - dt D G p keeps a residual wherever the two differ. Next to a lid corner
// the GFD divergence reads the jump between the moving lid and the resting side wall as a source of
// order 1/dx, and that residual is a mass source/sink pair of strength about 0.22 dx: the
// first-order error of the cavity (docs/cavity_results.md). On the rows chosen here the PPE is
// D_f G p = D u*/dt, with D_f the divergence restricted to the corrected (fluid) velocities, so
// the divergence after the correction vanishes there to the solver tolerance.
//
// E = D_f G is formed with MatMatMult, which reaches the gradient rows of neighbours on other ranks
// (the rows have two-hop support) without ghost stencils; its symbolic product is reused while the
// neighbour lists are unchanged.
//
// Which rows (-ppe_exact_rows): none (default); wall_jumps (fluid particles whose support holds wall
// particles with different prescribed velocities, i.e. the ends of a moving lid); near_wall (every
// fluid particle that sees a wall particle); all (every fluid particle; D G has the checkerboard
// null modes of a central difference on a lattice, kept in check only by the Laplacian rows at
// the walls).
//
// Measured on the cavity, it is not the fix it looks like (docs/walls.md): the corner divergence
// goes, but the lid jump the divergence reads there is no real source, and forcing it to zero
// makes the system far less compatible (a 60 times larger uniform source), overdrives the vortex
// (Re = 100: 13 % off Ghia instead of 1.2 % on the fixed lattice) and blows up at Re = 1000. Asking
// instead for the divergence the stencil reads from the scene's singular corner flow
// (-ppe_exact_singular) is the most accurate variant on the fixed lattice, but rows mixing eq. 13
// and D G are not a projection: on a disordered cloud the frozen step amplifies (rho(S) - 1 up to
// +0.1), so on moving particles it is unstable. Off by default; kept as a diagnostic.
#pragma once
#include <gfdmix/gfd/operators.hpp>
#include <gfdmix/scenes/scene.hpp>
#include <petscmat.h>

namespace gfdmix {

enum class ExactRowSet : int { None = 0, WallJumps = 1, NearWall = 2, All = 3 };

template <int Dim>
class ExactRows {
public:
  PetscErrorCode setFromOptions(MPI_Comm comm);
  bool           active() const { return set_ != ExactRowSet::None; }
  // Selects the rows and forms E for the current stencils. wallVelocity: the prescribed velocity
  // of every owned and ghost particle (Dim per particle). rowIndex: global PPE row of every owned
  // and ghost particle. structureChanged: the neighbour lists were rebuilt.
  PetscErrorCode build(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const GfdOperators<Dim> &op, const std::vector<PetscInt> &rowIndex,
                       const double *wallVelocity, bool structureChanged);
  bool     selected(PetscInt i) const { return i < static_cast<PetscInt>(sel_.size()) && sel_[i]; }
  PetscInt count() const { return count_; } // selected rows, over all ranks
  Mat      product() const { return E_; }   // rows of E follow the PPE rows; only selected rows are filled
  bool     singular() const { return singular_; }
  // With -ppe_exact_singular: tau_i = D(u_s)_i on the selected rows (0 elsewhere), the divergence the
  // stencil reads from the scene's singular corner flow u_s, which has none; dummies take the
  // mirrored 2 u_w - u_s(x_m). The exact rows then ask D u = tau instead of D u = 0.
  void     singularDivergence(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const GfdOperators<Dim> &op, const Scene<Dim> &scene, const double *wallVelocity,
                              std::vector<double> *tau) const;
  PetscErrorCode destroy();

private:
  bool           wantRow(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, PetscInt i, const double *wallVelocity) const;
  PetscErrorCode fillDivergence(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const GfdOperators<Dim> &op, const std::vector<PetscInt> &rowIndex, bool create);

  MPI_Comm          comm_ = MPI_COMM_NULL;
  ExactRowSet       set_  = ExactRowSet::None;
  PetscBool         singular_ = PETSC_FALSE;
  std::vector<char> sel_;
  PetscInt          count_ = 0;
  Mat               D_ = nullptr, G_ = nullptr, E_ = nullptr;
};

} // namespace gfdmix
