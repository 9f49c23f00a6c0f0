// The projection gradient as a MatMPIAIJ, for the projections that form products with it
// (ExactRows, OrthogonalProjection): rows Dim * (PPE row) + d of fluid particles (other rows
// empty), columns the PPE rows; (G p)_i = sum_k g_ik (p_i - p_j(k)) as GfdOperators::gradient.
#pragma once
#include <gfdmix/gfd/operators.hpp>
#include <petscmat.h>

namespace gfdmix {

// create: (re)allocate G for the current neighbour lists; otherwise refill its values.
template <int Dim>
PetscErrorCode FillGradientMatrix(MPI_Comm comm, const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const GfdOperators<Dim> &op, const std::vector<PetscInt> &rowIndex,
                                  bool create, Mat *G);

} // namespace gfdmix
