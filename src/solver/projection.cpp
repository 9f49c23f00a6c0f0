// PPE assembly and solve, with the compatibility source or a pinned pressure.
#include <gfdmix/core/log_events.hpp>
#include <gfdmix/solver/projection.hpp>
#include <algorithm>

namespace gfdmix {

template <int Dim>
PetscErrorCode Projection<Dim>::setUp(MPI_Comm comm)
{
  const char *modes[] = {"source", "pin"};
  PetscInt    mode    = 0;
  PetscBool   useFallback = PETSC_TRUE;
  PetscFunctionBeginUser;
  comm_ = comm;
  PetscCallMPI(MPI_Comm_rank(comm, &rank_));
  PetscOptionsBegin(comm, "ppe_", "Pressure Poisson equation", "gfdmix");
  PetscCall(PetscOptionsBool("-warm_start", "Start each PPE solve from the previous pressure", "gfdmix", warmStart_, &warmStart_, nullptr));
  PetscCall(PetscOptionsBool("-inner_dummy_laplacian", "Laplacian rows on dummy layers inside the outermost one (Neumann only there)", "gfdmix", innerLaplacian_, &innerLaplacian_, nullptr));
  PetscCall(PetscOptionsBool("-fallback", "Re-solve with GMRES (prefix ppe_fallback_) when the PPE KSP fails", "gfdmix", useFallback, &useFallback, nullptr));
  PetscCall(PetscOptionsEList("-constant", "How the singular pure-Neumann PPE is closed", "gfdmix", modes, 2, modes[mode], &mode, nullptr));
  PetscOptionsEnd();
  sourceMode_ = mode == 0 ? PETSC_TRUE : PETSC_FALSE;
  useFallback_ = useFallback;
  PetscCall(createSolvers());
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Creates the KSP (and its fallback) from the options. Called again when migration changes the
// local size: some preconditioners (GAMG) keep sized coarse levels that a KSPReset does not clear.
template <int Dim>
PetscErrorCode Projection<Dim>::createSolvers()
{
  PC pc;
  PetscFunctionBeginUser;
  PetscCall(KSPDestroy(&ksp_));
  PetscCall(KSPDestroy(&fallback_));
  PetscCall(KSPCreate(comm_, &ksp_));
  PetscCall(PetscObjectSetName((PetscObject)ksp_, "ppe"));
  PetscCall(KSPSetOptionsPrefix(ksp_, "ppe_"));
  PetscCall(KSPSetType(ksp_, KSPBCGS));
  PetscCall(KSPGetPC(ksp_, &pc));
  PetscCall(PCSetType(pc, PCJACOBI));
  PetscCall(KSPSetTolerances(ksp_, 1e-8, 1e-50, PETSC_DEFAULT, 10000));
  PetscCall(KSPSetFromOptions(ksp_));
  // A direct solve (-ppe_ksp_type preonly -ppe_pc_type lu) takes no initial guess.
  PetscBool preonly;
  PetscCall(PetscObjectTypeCompare((PetscObject)ksp_, KSPPREONLY, &preonly));
  if (preonly) warmStart_ = PETSC_FALSE;
  PetscCall(KSPSetInitialGuessNonzero(ksp_, warmStart_));
  if (useFallback_) {
    PetscCall(KSPCreate(comm_, &fallback_));
    PetscCall(PetscObjectSetName((PetscObject)fallback_, "ppe_fallback"));
    PetscCall(KSPSetOptionsPrefix(fallback_, "ppe_fallback_"));
    PetscCall(KSPSetType(fallback_, KSPGMRES));
    PetscCall(KSPGMRESSetRestart(fallback_, 200));
    // GAMG unless -ppe_fallback_pc_type says otherwise: the fallback gets the systems the main
    // solve could not do, and with Jacobi behind it GMRES broke down too on the first step of the
    // Re = 1000 cavity at dx = 0.0125 and 0.01 (BiCGStab + Jacobi: DIVERGED_DTOL).
    PC fpc;
    PetscCall(KSPGetPC(fallback_, &fpc));
    PetscCall(PCSetType(fpc, PCGAMG));
    PetscReal rtol, abstol, dtol;
    PetscInt  maxit;
    PetscCall(KSPGetTolerances(ksp_, &rtol, &abstol, &dtol, &maxit));
    PetscCall(KSPSetTolerances(fallback_, rtol, abstol, dtol, maxit));
    PetscCall(KSPSetFromOptions(fallback_));
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Global row of the particle that fixes the constant (a collective lookup: it may be a ghost or
// live on another rank).
template <int Dim>
PetscErrorCode Projection<Dim>::pinnedRow(const ParticleSet<Dim> &ps, const std::vector<PetscInt> &rowIndex, PetscInt pinnedGid, PetscInt *row) const
{
  PetscFunctionBeginUser;
  PetscInt mine = -1;
  for (PetscInt i = 0; i < ps.numOwned(); ++i)
    if (ps.gid[i] == pinnedGid) mine = rowIndex[i];
  PetscCallMPI(MPI_Allreduce(&mine, row, 1, MPIU_INT, MPI_MAX, comm_));
  PetscCheck(*row >= 0, comm_, PETSC_ERR_ARG_WRONG, "The pressure reference particle gid %" PetscInt_FMT " does not exist", pinnedGid);
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Projection<Dim>::createMatrix(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const ExactRows<Dim> *exact)
{
  PetscFunctionBeginUser;
  PetscCall(MatDestroy(&A0_));
  PetscCall(MatDestroy(&A_));
  for (Vec *v : {&b_, &x_, &c_, &q_, &r_}) PetscCall(VecDestroy(v));
  const PetscInt        n = ps.numOwned();
  std::vector<PetscInt> nd, no;
  st.nl->countOwnedGhost(n, nd, no);
  for (auto &v : nd) v += 1; // the diagonal
  if (exact) {
    // Exact rows have the two-hop structure of E (which holds the diagonal).
    Mat      E = exact->product();
    PetscInt rlo, rhi, lo, hi, ncols;
    const PetscInt *cols;
    PetscCall(MatGetOwnershipRange(E, &rlo, &rhi));
    PetscCall(MatGetOwnershipRangeColumn(E, &lo, &hi));
    for (PetscInt i = 0; i < n; ++i) {
      if (!exact->selected(i)) continue;
      const PetscInt row = rlo + i;
      PetscCall(MatGetRow(E, row, &ncols, &cols, nullptr));
      nd[i] = no[i] = 0;
      for (PetscInt c = 0; c < ncols; ++c) (cols[c] >= lo && cols[c] < hi ? nd[i] : no[i])++;
      PetscCall(MatRestoreRow(E, row, &ncols, &cols, nullptr));
    }
  }
  PetscCall(MatCreate(comm_, &A0_));
  PetscCall(PetscObjectSetName((PetscObject)A0_, "ppe_matrix"));
  PetscCall(MatSetSizes(A0_, n, n, PETSC_DETERMINE, PETSC_DETERMINE));
  PetscCall(MatSetType(A0_, MATAIJ));
  PetscCall(MatSeqAIJSetPreallocation(A0_, 0, nd.data()));
  PetscCall(MatMPIAIJSetPreallocation(A0_, 0, nd.data(), 0, no.data()));
  PetscCall(MatSetOption(A0_, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  PetscCall(MatCreateVecs(A0_, &x_, &b_));
  for (Vec *v : {&c_, &q_, &r_}) PetscCall(VecDuplicate(b_, v));
  nLocal_ = n;
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Projection<Dim>::assemble(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const GfdOperators<Dim> &op, const std::vector<PetscInt> &rowIndex,
                                         int normal, const double *gamma, PetscInt pinnedGid, bool structureChanged, const ExactRows<Dim> *exact)
{
  const LogEvents *ev;
  PetscInt         pinned;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  PetscCheck(!(gamma && st.order == 2), comm_, PETSC_ERR_SUP, "-gfd_order 2 has no density-weighted PPE operator (eq. 22) yet; use -gfd_order 1");
  if (exact && !exact->active()) exact = nullptr;
  PetscCheck(!(gamma && exact), comm_, PETSC_ERR_SUP, "-ppe_exact_rows has no density-weighted form yet; use -ppe_exact_rows none");
  PetscCall(PetscLogEventBegin(ev->ppeAssembly, 0, 0, 0, 0));
  PetscCall(pinnedRow(ps, rowIndex, pinnedGid, &pinned));
  const bool fresh = structureChanged || !A0_ || nLocal_ != ps.numOwned();
  if (A0_ && nLocal_ != ps.numOwned()) PetscCall(createSolvers()); // migration changed the local size
  if (fresh) PetscCall(createMatrix(ps, st, exact));
  const NeighborList      &nl = *st.nl;
  std::vector<PetscInt>    cols;
  std::vector<PetscScalar> vals;
  std::vector<double>      c;
  std::vector<Point<Dim>>  g;
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    if (exact && exact->selected(i)) {
      PetscCall(copyExactRow(*exact, rowIndex[i]));
      continue;
    }
    const PetscInt m = nl.rowSize(i);
    cols.assign(m + 1, 0);
    vals.assign(m + 1, 0.0);
    cols[0] = rowIndex[i];
    for (PetscInt k = 0; k < m; ++k) cols[k + 1] = rowIndex[nl.index[nl.offset[i] + k]];
    if (!laplacianRow(ps, i)) {
      // n . grad p = sum_k (n . g_k) (p_i - p_j), scaled by 1/h to match the Laplacian rows.
      PetscCheck(normal >= 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONGSTATE, "Dummy particles need a 'normal' field");
      op.gradientRow(i, gamma, g);
      Point<Dim> nrm;
      for (int d = 0; d < Dim; ++d) nrm[d] = ps.data(normal)[i * Dim + d];
      for (PetscInt k = 0; k < m; ++k) {
        const double a = nrm.dot(g[k]) / st.hOf(i);
        vals[0] += a;
        vals[k + 1] = -a;
      }
    } else {
      PetscCheck(st.hasLaplacian(i), PETSC_COMM_SELF, PETSC_ERR_ARG_WRONGSTATE,
                 "Particle gid %" PetscInt_FMT " (kind %d) needs a PPE Laplacian row but its stencil is one-sided (eq. 13 not positive): add wall layers",
                 ps.gid[i], ps.kind[i]);
      op.laplacianRow(i, gamma, c);
      for (PetscInt k = 0; k < m; ++k) {
        vals[0] -= c[k];
        vals[k + 1] = c[k];
      }
    }
    PetscCall(MatSetValues(A0_, 1, &cols[0], m + 1, cols.data(), vals.data(), INSERT_VALUES));
  }
  PetscCall(MatAssemblyBegin(A0_, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(A0_, MAT_FINAL_ASSEMBLY));
  // A' = A with the reference row replaced by p_k = 0 (same structure, so the KSP reuses it).
  if (fresh) {
    PetscCall(MatDestroy(&A_));
    PetscCall(MatDuplicate(A0_, MAT_COPY_VALUES, &A_));
    PetscCall(PetscObjectSetName((PetscObject)A_, "ppe_matrix_pinned"));
    PetscCall(MatSetOption(A_, MAT_KEEP_NONZERO_PATTERN, PETSC_TRUE));
  } else PetscCall(MatCopy(A0_, A_, SAME_NONZERO_PATTERN));
  PetscCall(MatZeroRows(A_, 1, &pinned, 1.0, nullptr, nullptr));
  pinned_ = pinned;
  // c: 1 on Laplacian rows (not on the reference row of A').
  PetscScalar *cv;
  PetscCall(VecGetArrayWrite(c_, &cv));
  pinnedLaplacian_ = false;
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    cv[i] = laplacianRow(ps, i) && rowIndex[i] != pinned ? 1.0 : 0.0;
    if (rowIndex[i] == pinned) pinnedLaplacian_ = laplacianRow(ps, i);
  }
  PetscCall(VecRestoreArrayWrite(c_, &cv));
  if (fresh) PetscCall(VecZeroEntries(q_));
  PetscCall(KSPSetOperators(ksp_, A_, A_));
  PetscCall(PetscLogEventEnd(ev->ppeAssembly, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Projection<Dim>::copyExactRow(const ExactRows<Dim> &exact, PetscInt row)
{
  PetscInt           ncols;
  const PetscInt    *cols;
  const PetscScalar *vals;
  PetscFunctionBeginUser;
  PetscCall(MatGetRow(exact.product(), row, &ncols, &cols, &vals));
  PetscCall(MatSetValues(A0_, 1, &row, ncols, cols, vals, INSERT_VALUES));
  PetscCall(MatRestoreRow(exact.product(), row, &ncols, &cols, &vals));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Projection<Dim>::solveWith(Vec rhs, Vec x, SolveStats *stats)
{
  SolveStats one;
  PetscFunctionBeginUser;
  PetscCall(KSPSolve(ksp_, rhs, x));
  PetscCall(KSPGetIterationNumber(ksp_, &one.iterations));
  PetscCall(KSPGetResidualNorm(ksp_, &one.residual));
  PetscCall(KSPGetConvergedReason(ksp_, &one.reason));
  if (one.reason < 0 && fallback_) {
    // BiCGStab can break down (rho -> 0) on this non-symmetric matrix; GMRES cannot. Re-solve
    // this system with the fallback KSP (prefix ppe_fallback_) and count it.
    PetscCall(PetscInfo(ksp_, "PPE: %s after %" PetscInt_FMT " iterations, re-solving with the fallback KSP\n", KSPConvergedReasons[one.reason], one.iterations));
    PetscCall(KSPSetOperators(fallback_, A_, A_));
    PetscCall(KSPSolve(fallback_, rhs, x));
    PetscInt its;
    PetscCall(KSPGetIterationNumber(fallback_, &its));
    one.iterations += its;
    PetscCall(KSPGetResidualNorm(fallback_, &one.residual));
    PetscCall(KSPGetConvergedReason(fallback_, &one.reason));
    stats->fallbacks++;
  }
  stats->iterations += one.iterations;
  stats->residual = std::max(stats->residual, one.residual);
  if (one.reason < 0 || stats->reason >= 0) stats->reason = one.reason;
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Projection<Dim>::solve(const double *rhs, double *p, SolveStats *stats)
{
  const LogEvents *ev;
  PetscScalar     *a;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->ppeSolve, 0, 0, 0, 0));
  *stats = SolveStats();
  PetscCall(VecGetArrayWrite(b_, &a));
  for (PetscInt i = 0; i < nLocal_; ++i) a[i] = rhs[i];
  PetscCall(VecRestoreArrayWrite(b_, &a));
  // The reference row becomes p_k = 0; its own equation is checked below through lambda.
  PetscInt    lo, hi;
  PetscScalar bk = 0, ck = 0;
  PetscCall(VecGetOwnershipRange(b_, &lo, &hi));
  if (pinned_ >= lo && pinned_ < hi) {
    bk = rhs[pinned_ - lo];
    ck = pinnedLaplacian_ ? 1.0 : 0.0;
  }
  PetscCall(VecSetValue(b_, pinned_, 0.0, INSERT_VALUES));
  PetscCall(VecAssemblyBegin(b_));
  PetscCall(VecAssemblyEnd(b_));
  PetscCall(VecGetArrayWrite(x_, &a));
  for (PetscInt i = 0; i < nLocal_; ++i) a[i] = warmStart_ ? p[i] : 0.0;
  PetscCall(VecRestoreArrayWrite(x_, &a));
  PetscCall(solveWith(b_, x_, stats));
  if (sourceMode_ && stats->reason >= 0) {
    if (!warmStart_) PetscCall(VecZeroEntries(q_));
    PetscCall(solveWith(c_, q_, stats));
    // Row k of A p = b - lambda c: (A p1)_k - lambda (A q)_k = b_k - lambda c_k.
    PetscScalar loc[4] = {0, 0, bk, ck}, glob[4];
    PetscCall(MatMult(A0_, x_, r_));
    if (pinned_ >= lo && pinned_ < hi) PetscCall(VecGetValues(r_, 1, &pinned_, &loc[0]));
    PetscCall(MatMult(A0_, q_, r_));
    if (pinned_ >= lo && pinned_ < hi) PetscCall(VecGetValues(r_, 1, &pinned_, &loc[1]));
    PetscCallMPI(MPI_Allreduce(loc, glob, 4, MPIU_SCALAR, MPI_SUM, comm_));
    const PetscScalar den = glob[1] - glob[3];
    PetscCheck(den != 0, comm_, PETSC_ERR_NOT_CONVERGED, "PPE compatibility source: the uniform source does not reach the reference row");
    stats->source = (glob[0] - glob[2]) / den;
    PetscCall(VecAXPY(x_, -stats->source, q_));
  }
  const PetscScalar *r;
  PetscCall(VecGetArrayRead(x_, &r));
  for (PetscInt i = 0; i < nLocal_; ++i) p[i] = r[i];
  PetscCall(VecRestoreArrayRead(x_, &r));
  PetscCall(PetscLogEventEnd(ev->ppeSolve, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Projection<Dim>::destroy()
{
  PetscFunctionBeginUser;
  PetscCall(MatDestroy(&A0_));
  PetscCall(MatDestroy(&A_));
  for (Vec *v : {&b_, &x_, &c_, &q_, &r_}) PetscCall(VecDestroy(v));
  PetscCall(KSPDestroy(&ksp_));
  PetscCall(KSPDestroy(&fallback_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template class Projection<2>;
template class Projection<3>;

} // namespace gfdmix
