// Projections with the adjoint pair (G, -G^T), G the gradient of evenly extended pressures:
// orthogonal, G^T G p = G^T u*/dt; symmetric, K p = G^T u*/dt with K a compact Laplacian.
#include <gfdmix/core/log_events.hpp>
#include <gfdmix/solver/gradient_matrix.hpp>
#include <gfdmix/core/options.hpp>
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
  PetscCall(GfdOptionsTwoWay("-projection_laplacian", "Laplacian of -projection symmetric: nearest (pairs closer than 1.3 dx, weight 1/r^2) or kernel (the eq. 13 weights, symmetrised)", "nearest", "kernel",
                             &kernelLaplacian_));
  PetscCall(PetscOptionsBool("-projection_extension_odd", "Orthogonal and symmetric projections: dummy pressures 2 p_wall - p(x_mirror) with the wall pressures as unknowns (the adjoint of the odd velocity mirror: the divergence sees flow into a wall), instead of the even extension",
                             "gfdmix", oddExtension_, &oddExtension_, nullptr));
  PetscOptionsEnd();
  kind_ = static_cast<Variant>(kind);
  PetscFunctionReturn(PETSC_SUCCESS);
}

// For every owned dummy, the wall particle (owned or ghost) at the foot of its mirror line, the
// midpoint of the dummy and its mirror point (a corner block's: the corner).
template <int Dim>
PetscErrorCode OrthogonalProjection<Dim>::feet(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const WallMirror<Dim> &mirror, std::vector<PetscInt> *foot) const
{
  PetscFunctionBeginUser;
  const NeighborList &nl = *st.nl;
  for (PetscInt i = 0; i < n_; ++i) {
    if (ps.kind[i] != static_cast<int>(Kind::Dummy)) continue;
    const Point<Dim> xf = 0.5 * (ps.x[i] + mirror.mirrorPoint(ps.gid[i]));
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k)
      if (ps.kind[nl.index[k]] == static_cast<int>(Kind::Wall) && (ps.x[nl.index[k]] - xf).norm() < 1e-6 * spacing_) (*foot)[i] = nl.index[k];
    PetscCheck((*foot)[i] >= 0, PETSC_COMM_SELF, PETSC_ERR_SUP, "-projection_extension_odd: no wall particle at the foot of dummy gid %" PetscInt_FMT "'s mirror line", ps.gid[i]);
  }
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
  std::vector<PetscInt> dnz(n_, 0), onz(n_, 0), foot(n_, -1);
  if (oddExtension_) PetscCall(feet(ps, st, mirror, &foot));
  for (PetscInt i = 0; i < n_; ++i) {
    if (unknown(ps, i)) dnz[i] = 1;
    else if (ps.kind[i] == static_cast<int>(Kind::Wall))
      for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k)
        if (isFluid(ps.kind[nl.index[k]])) (nl.index[k] < n_ ? dnz[i] : onz[i])++;
  }
  for (size_t s = 0; s < nd; ++s)
    if (slotRow[s] >= lo && slotRow[s] < lo + n_) {
      dnz[slotRow[s] - lo] = mine[s];
      onz[slotRow[s] - lo] = total[s] - mine[s];
    }
  for (PetscInt i = 0; i < n_; ++i)
    if (foot[i] >= 0) (foot[i] < n_ ? dnz[i] : onz[i])++;
  Mat Y;
  PetscCall(MatCreateAIJ(comm_, n_, n_, PETSC_DETERMINE, PETSC_DETERMINE, 0, dnz.data(), 0, onz.data(), &Y));
  PetscCall(MatSetOption(Y, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  const double sign = oddExtension_ ? -1.0 : 1.0; // dummies: 2 p_foot - p(x_m), or p(x_m)
  for (PetscInt i = 0; i < n_; ++i) {
    if (unknown(ps, i)) PetscCall(MatSetValue(Y, rowIndex[i], rowIndex[i], 1.0, ADD_VALUES));
    if (foot[i] >= 0) PetscCall(MatSetValue(Y, rowIndex[i], rowIndex[foot[i]], 2.0, ADD_VALUES));
    if (oddExtension_ || ps.kind[i] != static_cast<int>(Kind::Wall)) continue;
    double sw = 0;
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k)
      if (isFluid(ps.kind[nl.index[k]])) sw += st.w[k];
    PetscCheck(sw > 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Wall particle gid %" PetscInt_FMT " has no fluid neighbour to take a pressure from", ps.gid[i]);
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k)
      if (isFluid(ps.kind[nl.index[k]])) PetscCall(MatSetValue(Y, rowIndex[i], rowIndex[nl.index[k]], st.w[k] / sw, ADD_VALUES));
  }
  for (const auto &e : fw) PetscCall(MatSetValue(Y, slotRow[static_cast<size_t>(e.slot)], rowIndex[e.j], sign * e.c, ADD_VALUES));
  PetscCall(MatAssemblyBegin(Y, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(Y, MAT_FINAL_ASSEMBLY));
  PetscCall(MatDestroy(&X_));
  PetscCall(MatMatMult(Y, Y, MAT_INITIAL_MATRIX, PETSC_DEFAULT, &X_)); // dummies' fits read the walls' averages
  PetscCall(MatDestroy(&Y));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// K = sum over pairs of pressure unknowns (fluid particles; with the odd extension, walls too) of
// c_ij (p_i - p_j)^2, no pair reaching a dummy (Neumann):
// nearest, c_ij = 1 / r_ij^2 for r_ij < compactRadius_ dx (the five-point Laplacian, times -1, on the
// lattice); kernel, c_ij the mean of the two eq. 13 row weights (the PPE's Laplacian on the lattice's
// interior). Each rank adds its owned particles' half of every pair, so K is symmetric across ranks.
// The identity on the rows of walls and dummies.
template <int Dim>
PetscErrorCode OrthogonalProjection<Dim>::compactLaplacian(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const GfdOperators<Dim> &op, const std::vector<PetscInt> &rowIndex)
{
  PetscFunctionBeginUser;
  const NeighborList   &nl = *st.nl;
  const double          rc = compactRadius_ * spacing_;
  PetscCheck(!kernelLaplacian_ || st.order == 1, comm_, PETSC_ERR_SUP, "-projection_laplacian kernel takes the weights of eq. 13, which -gfd_order %d does not build; use -gfd_order 1 or -projection_laplacian nearest", st.order);
  std::vector<PetscInt> dnz(n_, 1), onz(n_, 0);
  auto paired = [&](PetscInt i, PetscInt j) { return j != i && unknown(ps, j) && (kernelLaplacian_ || (ps.x[j] - ps.x[i]).norm() < rc); };
  for (PetscInt i = 0; i < n_; ++i)
    if (unknown(ps, i))
      for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k)
        if (paired(i, nl.index[k])) (nl.index[k] < n_ ? dnz[i] : onz[i])++;
  PetscCall(MatCreateAIJ(comm_, n_, n_, PETSC_DETERMINE, PETSC_DETERMINE, 0, dnz.data(), 0, onz.data(), &N_));
  PetscCall(MatSetOption(N_, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  std::vector<double> c;
  for (PetscInt i = 0; i < n_; ++i) {
    if (!unknown(ps, i)) {
      PetscCall(MatSetValue(N_, rowIndex[i], rowIndex[i], 1.0, ADD_VALUES));
      continue;
    }
    if (kernelLaplacian_) op.laplacianRow(i, nullptr, c);
    bool any = false;
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const PetscInt j = nl.index[k];
      if (!paired(i, j)) continue;
      const double   half = 0.5 * (kernelLaplacian_ ? c[k - nl.offset[i]] : 1.0 / (ps.x[j] - ps.x[i]).squaredNorm());
      const PetscInt r[2] = {rowIndex[i], rowIndex[j]};
      const double   v[4] = {half, -half, -half, half};
      PetscCall(MatSetValues(N_, 2, r, 2, r, v, ADD_VALUES));
      any = true;
    }
    PetscCheck(any, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-projection symmetric: particle gid %" PetscInt_FMT " has no other pressure unknown within %g dx (use -projection_laplacian kernel on so disordered a cloud)", ps.gid[i], (double)compactRadius_);
  }
  PetscCall(MatAssemblyBegin(N_, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(N_, MAT_FINAL_ASSEMBLY));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// N = G_e^T G_e (orthogonal) or K (symmetric), the identity on the rows of walls and dummies (their
// pressure is the extension), and the fluid constant as null space.
template <int Dim>
PetscErrorCode OrthogonalProjection<Dim>::normalMatrix(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const GfdOperators<Dim> &op, const std::vector<PetscInt> &rowIndex)
{
  PetscFunctionBeginUser;
  PetscCall(MatDestroy(&N_));
  if (kind_ == Variant::Symmetric) PetscCall(compactLaplacian(ps, st, op, rowIndex));
  else {
    PetscCall(MatTransposeMatMult(Ge_, Ge_, MAT_INITIAL_MATRIX, PETSC_DEFAULT, &N_));
    Mat      I;
    PetscInt lo, hi;
    PetscCall(MatCreateAIJ(comm_, n_, n_, PETSC_DETERMINE, PETSC_DETERMINE, 1, nullptr, 0, nullptr, &I));
    PetscCall(MatGetOwnershipRange(I, &lo, &hi));
    for (PetscInt i = 0; i < n_; ++i)
      if (!unknown(ps, i)) PetscCall(MatSetValue(I, lo + i, lo + i, 1.0, INSERT_VALUES));
    PetscCall(MatAssemblyBegin(I, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(I, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAXPY(N_, 1.0, I, DIFFERENT_NONZERO_PATTERN));
    PetscCall(MatDestroy(&I));
  }
  Vec          z;
  PetscScalar *a;
  PetscCall(MatCreateVecs(N_, &z, nullptr));
  PetscCall(VecGetArrayWrite(z, &a));
  for (PetscInt i = 0; i < n_; ++i) a[i] = unknown(ps, i) ? 1.0 : 0.0;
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
  PetscCall(normalMatrix(ps, st, op, rowIndex));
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
PetscErrorCode OrthogonalProjection<Dim>::solve(const double *ustar, const double *u, PetscReal dt, PetscReal tau, PetscBool warmStart, double *p, SolveStats *stats)
{
  const LogEvents *ev;
  PetscScalar     *a;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->ppeSolve, 0, 0, 0, 0));
  *stats = SolveStats();
  PetscCall(VecGetArrayWrite(u_, &a));
  const double slow = tau > dt ? 1 / dt - 1 / tau : 0; // the share of u's own divergence left for later steps
  for (PetscInt k = 0; k < Dim * n_; ++k) a[k] = ustar[k] / dt - slow * u[k];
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
