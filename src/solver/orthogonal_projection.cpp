// Projections with the adjoint pair (G, -G^T), G the gradient of evenly extended pressures:
// orthogonal, G^T G p = G^T u*/dt; symmetric, K p = G^T u*/dt with K a compact Laplacian.
#include <gfdmix/core/log_events.hpp>
#include <gfdmix/solver/gradient_matrix.hpp>
#include <gfdmix/solver/orthogonal_projection.hpp>

namespace gfdmix {

template <int Dim>
PetscErrorCode OrthogonalProjection<Dim>::setFromOptions(MPI_Comm comm, PetscReal spacing)
{
  const char *kinds[] = {"approximate", "orthogonal", "symmetric"};
  PetscInt    kind    = static_cast<PetscInt>(kind_);
  PetscFunctionBeginUser;
  comm_    = comm;
  spacing_ = spacing;
  PetscOptionsBegin(comm, nullptr, "Projection", "gfdmix");
  PetscCall(PetscOptionsEList("-projection",
                              "Projection: approximate (the paper's PPE with the Laplacian of eq. 13), orthogonal (G^T G p = G^T u*/dt: rho(P) = 1, consistent on a lattice only; needs -eulerian) or symmetric (K p = G^T u*/dt, K the nearest-neighbour Laplacian: P symmetric with eigenvalues in [0, 1]; needs -eulerian)",
                              "gfdmix", kinds, 3, kinds[kind], &kind, nullptr));
  PetscOptionsEnd();
  kind_ = static_cast<Variant>(kind);
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Y: identity on fluid rows, the fluid-neighbour average on wall rows (weights of the stencil), the
// mirror fit's weights over fluid and wall particles on dummy rows; X = Y Y.
template <int Dim>
PetscErrorCode OrthogonalProjection<Dim>::extension(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const WallMirror<Dim> &mirror, const std::vector<PetscInt> &rowIndex, PetscInt lo)
{
  PetscFunctionBeginUser;
  const NeighborList &nl = *st.nl;
  std::vector<typename WallMirror<Dim>::FitWeight> fw;
  std::vector<PetscInt>                            slotRow;
  PetscCall(mirror.fitWeights(ps, &fw));
  PetscCall(mirror.slotRows(ps, rowIndex, &slotRow));
  const size_t          nd = slotRow.size();
  std::vector<PetscInt> mine(nd, 0), total(nd, 0);
  for (const auto &e : fw) mine[static_cast<size_t>(e.slot)]++;
  PetscCallMPI(MPI_Allreduce(mine.data(), total.data(), static_cast<int>(nd), MPIU_INT, MPI_SUM, comm_));
  std::vector<PetscInt> dnz(n_, 0), onz(n_, 0);
  for (PetscInt i = 0; i < n_; ++i) {
    if (isFluid(ps.kind[i])) dnz[i] = 1;
    else if (ps.kind[i] == static_cast<int>(Kind::Wall))
      for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k)
        if (isFluid(ps.kind[nl.index[k]])) (nl.index[k] < n_ ? dnz[i] : onz[i])++;
  }
  for (size_t s = 0; s < nd; ++s)
    if (slotRow[s] >= lo && slotRow[s] < lo + n_) {
      dnz[slotRow[s] - lo] = mine[s];
      onz[slotRow[s] - lo] = total[s] - mine[s];
    }
  Mat Y;
  PetscCall(MatCreateAIJ(comm_, n_, n_, PETSC_DETERMINE, PETSC_DETERMINE, 0, dnz.data(), 0, onz.data(), &Y));
  PetscCall(MatSetOption(Y, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  for (PetscInt i = 0; i < n_; ++i) {
    if (isFluid(ps.kind[i])) PetscCall(MatSetValue(Y, rowIndex[i], rowIndex[i], 1.0, ADD_VALUES));
    if (ps.kind[i] != static_cast<int>(Kind::Wall)) continue;
    double sw = 0;
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k)
      if (isFluid(ps.kind[nl.index[k]])) sw += st.w[k];
    PetscCheck(sw > 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Wall particle gid %" PetscInt_FMT " has no fluid neighbour to take a pressure from", ps.gid[i]);
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k)
      if (isFluid(ps.kind[nl.index[k]])) PetscCall(MatSetValue(Y, rowIndex[i], rowIndex[nl.index[k]], st.w[k] / sw, ADD_VALUES));
  }
  for (const auto &e : fw) PetscCall(MatSetValue(Y, slotRow[static_cast<size_t>(e.slot)], rowIndex[e.j], e.c, ADD_VALUES));
  PetscCall(MatAssemblyBegin(Y, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(Y, MAT_FINAL_ASSEMBLY));
  PetscCall(MatDestroy(&X_));
  PetscCall(MatMatMult(Y, Y, MAT_INITIAL_MATRIX, PETSC_DEFAULT, &X_)); // dummies' fits read the walls' averages
  PetscCall(MatDestroy(&Y));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// K: sum over pairs of fluid particles closer than compactRadius_ dx of (p_i - p_j)^2 / r_ij^2,
// the five-point Laplacian (times -1) on the lattice, with no pair across a wall (Neumann); the
// identity on the rows of walls and dummies.
template <int Dim>
PetscErrorCode OrthogonalProjection<Dim>::compactLaplacian(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const std::vector<PetscInt> &rowIndex)
{
  PetscFunctionBeginUser;
  const NeighborList   &nl = *st.nl;
  const double          rc = compactRadius_ * spacing_;
  std::vector<PetscInt> dnz(n_, 1), onz(n_, 0);
  auto                  paired = [&](PetscInt i, PetscInt j) { return j != i && isFluid(ps.kind[j]) && (ps.x[j] - ps.x[i]).norm() < rc; };
  for (PetscInt i = 0; i < n_; ++i)
    if (isFluid(ps.kind[i]))
      for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k)
        if (paired(i, nl.index[k])) (nl.index[k] < n_ ? dnz[i] : onz[i])++;
  PetscCall(MatCreateAIJ(comm_, n_, n_, PETSC_DETERMINE, PETSC_DETERMINE, 0, dnz.data(), 0, onz.data(), &N_));
  PetscCall(MatSetOption(N_, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  for (PetscInt i = 0; i < n_; ++i) {
    if (!isFluid(ps.kind[i])) {
      PetscCall(MatSetValue(N_, rowIndex[i], rowIndex[i], 1.0, INSERT_VALUES));
      continue;
    }
    double diag = 0;
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const PetscInt j = nl.index[k];
      if (!paired(i, j)) continue;
      const double c = 1.0 / (ps.x[j] - ps.x[i]).squaredNorm();
      diag += c;
      PetscCall(MatSetValue(N_, rowIndex[i], rowIndex[j], -c, INSERT_VALUES));
    }
    PetscCheck(diag > 0, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-projection symmetric: fluid particle gid %" PetscInt_FMT " has no fluid neighbour within %g dx", ps.gid[i], (double)compactRadius_);
    PetscCall(MatSetValue(N_, rowIndex[i], rowIndex[i], diag, INSERT_VALUES));
  }
  PetscCall(MatAssemblyBegin(N_, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(N_, MAT_FINAL_ASSEMBLY));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// N = G_e^T G_e (orthogonal) or K (symmetric), the identity on the rows of walls and dummies (their
// pressure is the extension), and the fluid constant as null space.
template <int Dim>
PetscErrorCode OrthogonalProjection<Dim>::normalMatrix(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const std::vector<PetscInt> &rowIndex)
{
  PetscFunctionBeginUser;
  PetscCall(MatDestroy(&N_));
  if (kind_ == Variant::Symmetric) PetscCall(compactLaplacian(ps, st, rowIndex));
  else {
    PetscCall(MatTransposeMatMult(Ge_, Ge_, MAT_INITIAL_MATRIX, PETSC_DEFAULT, &N_));
    Mat      I;
    PetscInt lo, hi;
    PetscCall(MatCreateAIJ(comm_, n_, n_, PETSC_DETERMINE, PETSC_DETERMINE, 1, nullptr, 0, nullptr, &I));
    PetscCall(MatGetOwnershipRange(I, &lo, &hi));
    for (PetscInt i = 0; i < n_; ++i)
      if (!isFluid(ps.kind[i])) PetscCall(MatSetValue(I, lo + i, lo + i, 1.0, INSERT_VALUES));
    PetscCall(MatAssemblyBegin(I, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(I, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAXPY(N_, 1.0, I, DIFFERENT_NONZERO_PATTERN));
    PetscCall(MatDestroy(&I));
  }
  Vec          z;
  PetscScalar *a;
  PetscCall(MatCreateVecs(N_, &z, nullptr));
  PetscCall(VecGetArrayWrite(z, &a));
  for (PetscInt i = 0; i < n_; ++i) a[i] = isFluid(ps.kind[i]) ? 1.0 : 0.0;
  PetscCall(VecRestoreArrayWrite(z, &a));
  PetscCall(VecNormalize(z, nullptr));
  MatNullSpace ns;
  PetscCall(MatNullSpaceCreate(comm_, PETSC_FALSE, 1, &z, &ns));
  PetscCall(MatSetNullSpace(N_, ns));
  PetscCall(MatNullSpaceDestroy(&ns));
  PetscCall(VecDestroy(&z));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode OrthogonalProjection<Dim>::build(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const GfdOperators<Dim> &op, const WallMirror<Dim> &mirror,
                                                const std::vector<PetscInt> &rowIndex, bool structureChanged)
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  if (N_ && !structureChanged) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->ppeAssembly, 0, 0, 0, 0));
  n_ = ps.numOwned();
  PetscInt lo = 0;
  PetscCallMPI(MPI_Exscan(&n_, &lo, 1, MPIU_INT, MPI_SUM, comm_));
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm_, &rank));
  if (rank == 0) lo = 0;
  for (PetscInt i = 0; i < n_; ++i) PetscCheck(rowIndex[i] == lo + i, PETSC_COMM_SELF, PETSC_ERR_PLIB, "PPE rows of owned particles must be contiguous");
  PetscCall(extension(ps, st, mirror, rowIndex, lo));
  Mat G = nullptr;
  PetscCall(FillGradientMatrix(comm_, ps, st, op, rowIndex, true, &G));
  PetscCall(MatDestroy(&Ge_));
  PetscCall(MatMatMult(G, X_, MAT_INITIAL_MATRIX, PETSC_DEFAULT, &Ge_));
  PetscCall(MatDestroy(&G));
  PetscCall(normalMatrix(ps, st, rowIndex));
  for (Vec *v : {&u_, &b_, &x_, &pall_}) PetscCall(VecDestroy(v));
  PetscCall(MatCreateVecs(Ge_, &x_, &u_));
  PetscCall(VecDuplicate(x_, &b_));
  PetscCall(VecDuplicate(x_, &pall_));
  if (!ksp_) {
    PetscCall(KSPCreate(comm_, &ksp_));
    PetscCall(KSPSetOptionsPrefix(ksp_, "ppe_"));
    PetscCall(KSPSetType(ksp_, KSPCG)); // N is symmetric positive semi-definite
    PC pc;
    PetscCall(KSPGetPC(ksp_, &pc));
    PetscCall(PCSetType(pc, PCJACOBI));
    PetscCall(KSPSetOperators(ksp_, N_, N_));
    PetscCall(KSPSetFromOptions(ksp_));
  } else PetscCall(KSPSetOperators(ksp_, N_, N_));
  PetscCall(PetscLogEventEnd(ev->ppeAssembly, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode OrthogonalProjection<Dim>::solve(const double *ustar, PetscReal dt, PetscBool warmStart, double *p, SolveStats *stats)
{
  const LogEvents *ev;
  PetscScalar     *a;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->ppeSolve, 0, 0, 0, 0));
  *stats = SolveStats();
  PetscCall(VecGetArrayWrite(u_, &a));
  for (PetscInt k = 0; k < Dim * n_; ++k) a[k] = ustar[k] / dt;
  PetscCall(VecRestoreArrayWrite(u_, &a));
  PetscCall(MatMultTranspose(Ge_, u_, b_));
  MatNullSpace ns;
  PetscCall(MatGetNullSpace(N_, &ns));
  PetscCall(MatNullSpaceRemove(ns, b_));
  PetscCall(VecGetArrayWrite(x_, &a));
  for (PetscInt i = 0; i < n_; ++i) a[i] = warmStart ? p[i] : 0.0;
  PetscCall(VecRestoreArrayWrite(x_, &a));
  PetscCall(KSPSetInitialGuessNonzero(ksp_, warmStart));
  PetscCall(KSPSolve(ksp_, b_, x_));
  PetscCall(KSPGetIterationNumber(ksp_, &stats->iterations));
  PetscCall(KSPGetResidualNorm(ksp_, &stats->residual));
  PetscCall(KSPGetConvergedReason(ksp_, &stats->reason));
  PetscCall(MatMult(X_, x_, pall_));
  const PetscScalar *r;
  PetscCall(VecGetArrayRead(pall_, &r));
  for (PetscInt i = 0; i < n_; ++i) p[i] = r[i];
  PetscCall(VecRestoreArrayRead(pall_, &r));
  PetscCall(PetscLogEventEnd(ev->ppeSolve, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode OrthogonalProjection<Dim>::destroy()
{
  PetscFunctionBeginUser;
  for (Mat *m : {&X_, &Ge_, &N_}) PetscCall(MatDestroy(m));
  for (Vec *v : {&u_, &b_, &x_, &pall_}) PetscCall(VecDestroy(v));
  PetscCall(KSPDestroy(&ksp_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template class OrthogonalProjection<2>;

} // namespace gfdmix
