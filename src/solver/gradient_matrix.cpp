// The projection gradient as a matrix, preallocated exactly from the neighbour lists.
#include <gfdmix/solver/gradient_matrix.hpp>

namespace gfdmix {

template <int Dim>
PetscErrorCode FillGradientMatrix(MPI_Comm comm, const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const GfdOperators<Dim> &op, const std::vector<PetscInt> &rowIndex,
                                  bool create, Mat *G)
{
  const NeighborList &nl = *st.nl;
  const PetscInt      n  = ps.numOwned();
  PetscFunctionBeginUser;
  if (create) {
    std::vector<PetscInt> nd, no;
    nl.countOwnedGhost(n, nd, no);
    std::vector<PetscInt> rd(Dim * n, 0), ro(Dim * n, 0);
    for (PetscInt i = 0; i < n; ++i)
      if (isFluid(ps.kind[i]))
        for (int d = 0; d < Dim; ++d) {
          rd[Dim * i + d] = nd[i] + 1;
          ro[Dim * i + d] = no[i];
        }
    PetscCall(MatDestroy(G));
    PetscCall(MatCreateAIJ(comm, Dim * n, n, PETSC_DETERMINE, PETSC_DETERMINE, 0, rd.data(), 0, ro.data(), G));
    PetscCall(MatSetOption(*G, MAT_NEW_NONZERO_ALLOCATION_ERR, PETSC_TRUE));
  }
  std::vector<Point<Dim>>  g;
  std::vector<PetscInt>    cols;
  std::vector<PetscScalar> vals;
  for (PetscInt i = 0; i < n; ++i) {
    if (!isFluid(ps.kind[i])) continue;
    op.gradientRow(i, nullptr, g);
    const PetscInt m = nl.rowSize(i);
    cols.assign(m + 1, rowIndex[i]);
    for (PetscInt k = 0; k < m; ++k) cols[k + 1] = rowIndex[nl.index[nl.offset[i] + k]];
    for (int d = 0; d < Dim; ++d) {
      vals.assign(m + 1, 0.0);
      for (PetscInt k = 0; k < m; ++k) {
        vals[0] += g[k][d];
        vals[k + 1] = -g[k][d];
      }
      const PetscInt row = Dim * rowIndex[i] + d;
      PetscCall(MatSetValues(*G, 1, &row, m + 1, cols.data(), vals.data(), INSERT_VALUES));
    }
  }
  PetscCall(MatAssemblyBegin(*G, MAT_FINAL_ASSEMBLY));
  PetscCall(MatAssemblyEnd(*G, MAT_FINAL_ASSEMBLY));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template PetscErrorCode FillGradientMatrix<2>(MPI_Comm, const ParticleSet<2> &, const Stencils<2> &, const GfdOperators<2> &, const std::vector<PetscInt> &, bool, Mat *);
template PetscErrorCode FillGradientMatrix<3>(MPI_Comm, const ParticleSet<3> &, const Stencils<3> &, const GfdOperators<3> &, const std::vector<PetscInt> &, bool, Mat *);

} // namespace gfdmix
