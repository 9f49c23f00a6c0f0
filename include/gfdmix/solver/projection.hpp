// Pressure projection (paper eqs. 20-22): assembles the PPE as a MatMPIAIJ from the neighbour
// lists (exact preallocation, structure reused while the lists are unchanged), solves it with a
// KSP under the prefix ppe_ (BiCGStab + Jacobi by default, warm-started), and corrects velocities.
//
// Rows: fluid and wall particles carry the GFD Laplacian (eq. 22, sign fixed); dummy particles the
// wall condition n . grad p = 0 through the GFD gradient. The closed cavity's PPE matrix A is
// singular (constants) and its right-hand side b is not exactly compatible. By default
// (-ppe_constant source) the solver finds the uniform source lambda on the Laplacian rows (c = 1
// there) that makes A p = b - lambda c solvable, with p = 0 at one reference particle k: two
// solves with A' (A with row k replaced by p_k = 0), A' p1 = b and A' q = c, give
// lambda = (A p1)_k / (A q)_k and p = p1 - lambda q. This equals the bordered system
// [[A, c], [e_k^T, 0]] but keeps a matrix that BiCGStab + Jacobi handle (docs/walls.md); the
// solve for q is warm-started too and converges in a few iterations once the flow develops.
// With -ppe_constant pin, the incompatibility is left at particle k.
#pragma once
#include <gfdmix/solver/exact_rows.hpp>
#include <petscksp.h>

namespace gfdmix {

struct SolveStats {
  PetscInt           iterations = 0;
  PetscReal          residual   = 0; // final residual norm as the KSP reports it
  PetscReal          source     = 0; // lambda: the uniform source that made the system compatible
  PetscInt           fallbacks  = 0; // solves redone with the fallback KSP
  KSPConvergedReason reason     = KSP_CONVERGED_ITERATING;
};

template <int Dim>
class Projection {
public:
  PetscErrorCode setUp(MPI_Comm comm);
  // Builds the matrix for the current stencils. rowIndex: global PPE row of every owned and ghost
  // particle. normal: field index of wall normals (dummy rows). gamma: 1/rho per particle or null.
  // exact: rows taken from the product D_f G instead of eq. 13 (null or inactive: none).
  PetscErrorCode assemble(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const GfdOperators<Dim> &op, const std::vector<PetscInt> &rowIndex,
                          int normal, const double *gamma, PetscInt pinnedGid, bool structureChanged, const ExactRows<Dim> *exact = nullptr);
  // Solves for the pressure of owned particles; p holds the warm start on entry. rhs is ignored on
  // rows that are not Laplacian rows.
  PetscErrorCode solve(const double *rhs, double *p, SolveStats *stats);
  PetscErrorCode destroy();
  KSP            ksp() const { return ksp_; }
  Mat            matrix() const { return A0_; } // the singular PPE matrix A (reference row not pinned)
  PetscBool      warmStart() const { return warmStart_; }
  // Whether particle i carries a Laplacian row (and so a right-hand side): fluid and wall
  // particles, and with -ppe_dummy_rows outer also the inner dummy layers (field wall_layer).
  bool laplacianRow(const ParticleSet<Dim> &ps, PetscInt i) const
  {
    if (ps.kind[i] != static_cast<int>(Kind::Dummy)) return true;
    return layerField_ >= 0 && ps.data(layerField_)[i] < outerLayer_;
  }
  // Tells the projection which field holds the wall-layer index and the outermost layer.
  void setWallLayers(int field, PetscInt outer) { if (innerLaplacian_) { layerField_ = field; outerLayer_ = outer; } }

private:
  PetscErrorCode createMatrix(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const ExactRows<Dim> *exact);
  PetscErrorCode copyExactRow(const ExactRows<Dim> &exact, PetscInt row);
  PetscErrorCode solveWith(Vec rhs, Vec x, SolveStats *stats);
  PetscErrorCode createSolvers();
  PetscErrorCode pinnedRow(const ParticleSet<Dim> &ps, const std::vector<PetscInt> &rowIndex, PetscInt pinnedGid, PetscInt *row) const;
  MPI_Comm    comm_ = MPI_COMM_NULL;
  PetscMPIInt rank_ = 0;
  Mat         A0_ = nullptr, A_ = nullptr; // singular PPE matrix, and with the reference row pinned
  Vec         b_ = nullptr, x_ = nullptr, c_ = nullptr, q_ = nullptr, r_ = nullptr;
  KSP         ksp_  = nullptr, fallback_ = nullptr;
  PetscBool   useFallback_ = PETSC_TRUE, warmStart_ = PETSC_TRUE, sourceMode_ = PETSC_TRUE, innerLaplacian_ = PETSC_TRUE;
  int         layerField_ = -1;
  PetscInt    outerLayer_ = 0;
  PetscInt    nLocal_ = -1, pinned_ = -1;
  bool        pinnedLaplacian_ = false; // whether the reference row is a Laplacian row
};

} // namespace gfdmix
