// Exact-projection PPE rows: E = D_f G through MatMatMult.
#include <gfdmix/gfd/kernel.hpp>
#include <gfdmix/solver/exact_rows.hpp>
#include <gfdmix/solver/gradient_matrix.hpp>
#include <gfdmix/solver/wall_jump.hpp>
#include <algorithm>

namespace gfdmix {

template <int Dim>
PetscErrorCode ExactRows<Dim>::setFromOptions(MPI_Comm comm)
{
  const char *sets[] = {"none", "wall_jumps", "near_wall", "all"};
  PetscInt    set    = static_cast<PetscInt>(set_);
  PetscFunctionBeginUser;
  comm_ = comm;
  PetscOptionsBegin(comm, "ppe_", "Exact PPE rows (diagnostic)", "gfdmix"); // own title: -help prints each title once
  PetscCall(PetscOptionsEList("-exact_rows", "PPE rows set to the product of the projection's divergence and gradient (exact projection there; docs/walls.md)", "gfdmix", sets, 4,
                              sets[set], &set, nullptr));
  PetscCall(PetscOptionsBool("-exact_singular", "Exact rows ask the divergence of the corner singular flow, not zero", "gfdmix", singular_, &singular_, nullptr));
  PetscOptionsEnd();
  set_ = static_cast<ExactRowSet>(set);
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
bool ExactRows<Dim>::wantRow(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, PetscInt i, const double *uw) const
{
  if (!isFluid(ps.kind[i])) return false;
  if (set_ == ExactRowSet::All) return true;
  const NeighborList &nl = *st.nl;
  if (set_ == ExactRowSet::NearWall) {
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const PetscInt j = nl.index[k];
      if (ps.kind[j] == static_cast<int>(Kind::Wall) && (ps.x[j] - ps.x[i]).norm() < kKernelSupport * st.hOf(i)) return true;
    }
    return false;
  }
  return SupportHoldsWallJump(ps, nl, i, st.hOf(i), uw);
}

// D_f: (D_f v)_i = sum_k g_ik . (v_i - v_j(k)) over the fluid entries of v (the corrected
// velocities); row of PPE row i, columns Dim * (PPE row) + d.
template <int Dim>
PetscErrorCode ExactRows<Dim>::fillDivergence(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const GfdOperators<Dim> &op, const std::vector<PetscInt> &rowIndex, bool create)
{
  const NeighborList     &nl = *st.nl;
  const PetscInt          n  = ps.numOwned();
  std::vector<Point<Dim>> g;
  std::vector<PetscInt>   cols;
  std::vector<PetscScalar> vals;
  PetscFunctionBeginUser;
  if (create) {
    std::vector<PetscInt> nd(n, 0), no(n, 0);
    for (PetscInt i = 0; i < n; ++i) {
      if (!sel_[i]) continue;
      nd[i] = Dim;
      for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k)
        if (isFluid(ps.kind[nl.index[k]])) (nl.index[k] < n ? nd[i] : no[i]) += Dim;
    }
    PetscCall(MatDestroy(&D_));
    PetscCall(MatCreateAIJ(comm_, n, Dim * n, PETSC_DETERMINE, PETSC_DETERMINE, 0, nd.data(), 0, no.data(), &D_));
    PetscCall(MatSetOption(D_, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  }
  for (PetscInt i = 0; i < n; ++i) {
    if (!sel_[i]) continue;
    op.gradientRow(i, nullptr, g);
    Point<Dim> self = Point<Dim>::Zero();
    cols.clear();
    vals.clear();
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const PetscInt j = nl.index[k];
      self += g[k - nl.offset[i]];
      if (!isFluid(ps.kind[j])) continue;
      for (int d = 0; d < Dim; ++d) {
        cols.push_back(Dim * rowIndex[j] + d);
        vals.push_back(-g[k - nl.offset[i]][d]);
      }
    }
    for (int d = 0; d < Dim; ++d) {
      cols.push_back(Dim * rowIndex[i] + d);
      vals.push_back(self[d]);
    }
    PetscCall(MatSetValues(D_, 1, &rowIndex[i], static_cast<PetscInt>(cols.size()), cols.data(), vals.data(), INSERT_VALUES));
  }
  PetscCall(MatAssemblyBegin(D_, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(D_, MAT_FINAL_ASSEMBLY));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode ExactRows<Dim>::build(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const GfdOperators<Dim> &op, const std::vector<PetscInt> &rowIndex,
                                     const double *wallVelocity, bool structureChanged)
{
  PetscFunctionBeginUser;
  if (!active()) PetscFunctionReturn(PETSC_SUCCESS);
  const bool create = structureChanged || !E_ || static_cast<PetscInt>(sel_.size()) != ps.numOwned();
  if (create) {
    sel_.assign(ps.numOwned(), 0);
    PetscInt mine = 0;
    for (PetscInt i = 0; i < ps.numOwned(); ++i) mine += (sel_[i] = wantRow(ps, st, i, wallVelocity));
    PetscCallMPI(MPI_Allreduce(&mine, &count_, 1, MPIU_INT, MPI_SUM, comm_));
  }
  PetscCall(fillDivergence(ps, st, op, rowIndex, create));
  PetscCall(FillGradientMatrix(comm_, ps, st, op, rowIndex, create, &G_));
  if (create) {
    PetscCall(MatDestroy(&E_));
    PetscCall(MatMatMult(D_, G_, MAT_INITIAL_MATRIX, PETSC_DEFAULT, &E_));
  } else PetscCall(MatMatMult(D_, G_, MAT_REUSE_MATRIX, PETSC_DEFAULT, &E_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
void ExactRows<Dim>::singularDivergence(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const GfdOperators<Dim> &op, const Scene<Dim> &scene, const double *uw,
                                        std::vector<double> *tau) const
{
  const NeighborList     &nl = *st.nl;
  std::vector<Point<Dim>> g;
  auto us = [&](PetscInt j) {
    SingularFlow<Dim> sf;
    Point<Dim>        xm;
    if (ps.kind[j] == static_cast<int>(Kind::Wall)) return Point<Dim>(uw + j * Dim);
    if (isFluid(ps.kind[j])) {
      scene.singularFlow(ps.x[j], &sf);
      return sf.u;
    }
    if (scene.mirrorPoint(ps.x[j], &xm) && scene.singularFlow(xm, &sf)) return Point<Dim>(2 * Point<Dim>(uw + j * Dim) - sf.u);
    return Point<Dim>(uw + j * Dim);
  };
  tau->assign(ps.numOwned(), 0.0);
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    if (!selected(i)) continue;
    op.gradientRow(i, nullptr, g);
    const Point<Dim> ui = us(i);
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) (*tau)[i] += g[k - nl.offset[i]].dot(ui - us(nl.index[k]));
  }
}

template <int Dim>
PetscErrorCode ExactRows<Dim>::destroy()
{
  PetscFunctionBeginUser;
  PetscCall(MatDestroy(&D_));
  PetscCall(MatDestroy(&G_));
  PetscCall(MatDestroy(&E_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template class ExactRows<2>;
template class ExactRows<3>;

} // namespace gfdmix
