// Frozen-particle step operator: probes the projection (and predictor) with unit velocity fields,
// for spectral stability checks (method notes section 2b).
#include <gfdmix/app/simulation.hpp>

namespace gfdmix {

template <int Dim>
PetscErrorCode Simulation<Dim>::frozenStepOperator(PetscReal dt, bool withTerms, std::vector<double> *M, PetscInt *ndof)
{
  PetscFunctionBeginUser;
  xBuilt_.clear(); // force a rebuild so the lists match the current positions
  PetscCall(updateNeighbours());
  PetscCall(buildStencils());
  const ParticleSet<Dim> saved = ps_;
  homogeneous_                 = true;
  // Fluid particles of this rank in gid order, and the global count and offset of their dofs.
  std::vector<PetscInt> fluid;
  for (PetscInt i = 0; i < ps_.numOwned(); ++i)
    if (isFluid(ps_.kind[i])) fluid.push_back(i);
  PetscInt nmine = static_cast<PetscInt>(fluid.size()) * Dim, offset = 0, total = 0;
  PetscCallMPI(MPI_Exscan(&nmine, &offset, 1, MPIU_INT, MPI_SUM, comm_));
  if (rank_ == 0) offset = 0;
  PetscCallMPI(MPI_Allreduce(&nmine, &total, 1, MPIU_INT, MPI_SUM, comm_));
  *ndof = total;
  M->assign(static_cast<size_t>(total) * total, 0.0);
  std::vector<double> col(total), colAll(total);
  for (PetscInt k = 0; k < total; ++k) {
    std::fill(ps_.field(vel_).v.begin(), ps_.field(vel_).v.end(), 0.0);
    std::fill(ps_.field(p_).v.begin(), ps_.field(p_).v.end(), 0.0);
    if (k >= offset && k < offset + nmine) ps_.data(vel_)[fluid[(k - offset) / Dim] * Dim + (k - offset) % Dim] = 1.0;
    PetscCall(halo_.refreshReals(ps_.data(vel_), Dim));
    PetscCall(mirror_.apply(ps_, halo_, ps_.data(vel_), true)); // dummies are part of the linear map
    if (withTerms) PetscCall(predict(dt));
    else {
      ustar_.assign(ps_.data(vel_), ps_.data(vel_) + ps_.numTotal() * Dim);
    }
    PetscCall(project(dt));
    std::fill(col.begin(), col.end(), 0.0);
    for (size_t a = 0; a < fluid.size(); ++a)
      for (int d = 0; d < Dim; ++d) col[offset + a * Dim + d] = ps_.data(vel_)[fluid[a] * Dim + d];
    PetscCallMPI(MPI_Allreduce(col.data(), colAll.data(), total, MPI_DOUBLE, MPI_SUM, comm_));
    std::copy(colAll.begin(), colAll.end(), M->begin() + static_cast<size_t>(k) * total);
  }
  ps_          = saved;
  homogeneous_ = false;
  PetscFunctionReturn(PETSC_SUCCESS);
}

template PetscErrorCode Simulation<2>::frozenStepOperator(PetscReal, bool, std::vector<double> *, PetscInt *);

} // namespace gfdmix
