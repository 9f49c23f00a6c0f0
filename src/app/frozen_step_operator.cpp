// Frozen-particle step operator: probes the projection (and predictor) with unit velocity fields,
// for spectral stability checks (method notes section 2b), and one projection of a given field.
// With -eulerian_convection remesh the whole step also re-samples at the departure points of the
// velocity held when it is called (frozen, like the particles), without the limiter: the step is
// then linear in u, and its spectrum is that of the remeshed scheme about that state.
#include <gfdmix/app/simulation.hpp>
#include <gfdmix/solver/remesh.hpp>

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
  mirror_.setFrozen(true);
  const bool remesh            = withTerms && opt_.remesh;
  if (remesh) advect_.assign(ps_.data(vel_), ps_.data(vel_) + ps_.numOwned() * Dim);
  const std::vector<double> advecting = advect_;
  // State of this rank: fluid velocities, then (with -pressure_increment, or with dummies that read
  // the last pressure: -dummy_tangential_curvature_source pressure) every owned pressure,
  // then (with the remeshed step's relaxation) what every owned row left after the projection.
  std::vector<PetscInt> fluid;
  for (PetscInt i = 0; i < ps_.numOwned(); ++i)
    if (isFluid(ps_.kind[i])) fluid.push_back(i);
  const PetscInt nu = static_cast<PetscInt>(fluid.size()) * Dim, np = phi_ >= 0 || mirror_.balanceFromPressure() ? ps_.numOwned() : 0, nr = res_ >= 0 ? ps_.numOwned() : 0;
  PetscInt       nmine = nu + np + nr, offset = 0, total = 0;
  PetscCallMPI(MPI_Exscan(&nmine, &offset, 1, MPIU_INT, MPI_SUM, comm_));
  if (rank_ == 0) offset = 0;
  PetscCallMPI(MPI_Allreduce(&nmine, &total, 1, MPIU_INT, MPI_SUM, comm_));
  *ndof = total;
  M->assign(static_cast<size_t>(total) * total, 0.0);
  std::vector<double> col(total), colAll(total);
  for (PetscInt k = 0; k < total; ++k) {
    std::fill(ps_.field(vel_).v.begin(), ps_.field(vel_).v.end(), 0.0);
    std::fill(ps_.field(p_).v.begin(), ps_.field(p_).v.end(), 0.0);
    if (phi_ >= 0) std::fill(ps_.field(phi_).v.begin(), ps_.field(phi_).v.end(), 0.0);
    if (res_ >= 0) std::fill(ps_.field(res_).v.begin(), ps_.field(res_).v.end(), 0.0);
    const PetscInt local = k - offset;
    if (local >= 0 && local < nu) ps_.data(vel_)[fluid[local / Dim] * Dim + local % Dim] = 1.0;
    else if (local >= nu && local < nu + np) ps_.data(p_)[local - nu] = 1.0;
    else if (local >= nu + np && local < nmine) ps_.data(res_)[local - nu - np] = 1.0;
    PetscCall(halo_.refreshReals(ps_.data(vel_), Dim));
    PetscCall(mirror_.apply(ps_, halo_, ps_.data(vel_), true)); // dummies are part of the linear map
    if (withTerms) PetscCall(predict(dt));
    else {
      ustar_.assign(ps_.data(vel_), ps_.data(vel_) + ps_.numTotal() * Dim);
      PetscCall(subtractOldPressureGradient(dt));
    }
    PetscCall(project(dt));
    if (remesh) {
      PetscCall(mirror_.apply(ps_, halo_, ps_.data(vel_), true));
      PetscCall(RemeshVelocity(ps_, st_, dt, false, static_cast<int>(remeshDegree_), remeshAboutDeparture_, ps_.data(vel_), advecting.data(), shift_, work_));
    }
    std::fill(col.begin(), col.end(), 0.0);
    for (size_t a = 0; a < fluid.size(); ++a)
      for (int d = 0; d < Dim; ++d) col[offset + a * Dim + d] = ps_.data(vel_)[fluid[a] * Dim + d];
    for (PetscInt i = 0; i < np; ++i) col[offset + nu + i] = ps_.data(p_)[i];
    for (PetscInt i = 0; i < nr; ++i) col[offset + nu + np + i] = ps_.data(res_)[i];
    PetscCallMPI(MPI_Allreduce(col.data(), colAll.data(), total, MPI_DOUBLE, MPI_SUM, comm_));
    std::copy(colAll.begin(), colAll.end(), M->begin() + static_cast<size_t>(k) * total);
  }
  ps_          = saved;
  homogeneous_ = false;
  mirror_.setFrozen(false);
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Simulation<Dim>::projectionChange(const std::function<Point<Dim>(const Point<Dim> &)> &field, PetscReal dt, std::vector<double> *change, bool homogeneous)
{
  PetscFunctionBeginUser;
  xBuilt_.clear();
  PetscCall(updateNeighbours());
  PetscCall(buildStencils());
  double *u = ps_.data(vel_);
  if (homogeneous) std::fill(ps_.field(vel_).v.begin(), ps_.field(vel_).v.end(), 0.0);
  homogeneous_ = homogeneous;
  for (PetscInt i = 0; i < ps_.numOwned(); ++i)
    if (isFluid(ps_.kind[i])) {
      const Point<Dim> f = field(ps_.x[i]);
      for (int d = 0; d < Dim; ++d) u[i * Dim + d] = f[d];
    }
  PetscCall(halo_.refreshReals(u, Dim));
  PetscCall(mirror_.apply(ps_, halo_, u, homogeneous));
  ustar_.assign(u, u + ps_.numTotal() * Dim);
  PetscCall(project(dt));
  homogeneous_ = false;
  change->clear();
  for (PetscInt i = 0; i < ps_.numOwned(); ++i) {
    if (!isFluid(ps_.kind[i])) continue;
    const Point<Dim> f = field(ps_.x[i]);
    double           d2 = 0;
    for (int d = 0; d < Dim; ++d) d2 += (u[i * Dim + d] - f[d]) * (u[i * Dim + d] - f[d]);
    change->insert(change->end(), {ps_.x[i][0], ps_.x[i][1], std::sqrt(d2)});
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}


// The pieces of the frozen step on one rank, for comparing projections built from them (tests):
// A = I + dt T (the predictor on fluid velocities, dummies mirrored, walls at rest), G (fluid
// velocities from fluid pressures, extended evenly to walls and dummies as by applyEven) and D
// (the projection's divergence at fluid particles of mirrored fluid velocities). Dense, column-major.
template <int Dim>
PetscErrorCode Simulation<Dim>::frozenPieces(PetscReal dt, std::vector<double> *A, std::vector<double> *G, std::vector<double> *D, PetscInt *nu, PetscInt *np)
{
  PetscFunctionBeginUser;
  PetscCheck(size_ == 1, comm_, PETSC_ERR_SUP, "frozenPieces runs on one rank (dense test matrices), not %d", size_);
  xBuilt_.clear();
  PetscCall(updateNeighbours());
  PetscCall(buildStencils());
  const ParticleSet<Dim> saved = ps_;
  homogeneous_                 = true;
  std::vector<PetscInt> fluid;
  for (PetscInt i = 0; i < ps_.numOwned(); ++i)
    if (isFluid(ps_.kind[i])) fluid.push_back(i);
  const PetscInt nf = static_cast<PetscInt>(fluid.size()), n = nf * Dim;
  *nu = n;
  *np = nf;
  A->assign(static_cast<size_t>(n) * n, 0.0);
  D->assign(static_cast<size_t>(nf) * n, 0.0);
  G->assign(static_cast<size_t>(n) * nf, 0.0);
  GfdOperators<Dim> op(ps_, st_);
  std::vector<double> div(ps_.numOwned()), grad(static_cast<size_t>(ps_.numOwned()) * Dim);
  double *u = ps_.data(vel_), *p = ps_.data(p_);
  for (PetscInt k = 0; k < n; ++k) {
    std::fill(ps_.field(vel_).v.begin(), ps_.field(vel_).v.end(), 0.0);
    u[fluid[k / Dim] * Dim + k % Dim] = 1.0;
    PetscCall(halo_.refreshReals(u, Dim));
    PetscCall(mirror_.apply(ps_, halo_, u, true));
    op.divergence(u, div.data());
    for (PetscInt a = 0; a < nf; ++a) (*D)[static_cast<size_t>(k) * nf + a] = div[fluid[a]];
    PetscCall(predict(dt));
    for (PetscInt a = 0; a < nf; ++a)
      for (int d = 0; d < Dim; ++d) (*A)[static_cast<size_t>(k) * n + a * Dim + d] = ustar_[fluid[a] * Dim + d];
  }
  for (PetscInt j = 0; j < nf; ++j) {
    std::fill(ps_.field(p_).v.begin(), ps_.field(p_).v.end(), 0.0);
    p[fluid[j]] = 1.0;
    PetscCall(halo_.refreshReals(p, 1));
    PetscCall(mirror_.applyEven(ps_, halo_, st_, p));
    op.weightedGradient(p, nullptr, grad.data());
    for (PetscInt a = 0; a < nf; ++a)
      for (int d = 0; d < Dim; ++d) (*G)[static_cast<size_t>(j) * n + a * Dim + d] = grad[fluid[a] * Dim + d];
  }
  ps_          = saved;
  homogeneous_ = false;
  PetscFunctionReturn(PETSC_SUCCESS);
}

template PetscErrorCode Simulation<2>::frozenPieces(PetscReal, std::vector<double> *, std::vector<double> *, std::vector<double> *, PetscInt *, PetscInt *);
template PetscErrorCode Simulation<2>::projectionChange(const std::function<Point<2>(const Point<2> &)> &, PetscReal, std::vector<double> *, bool);
template PetscErrorCode Simulation<2>::frozenStepOperator(PetscReal, bool, std::vector<double> *, PetscInt *);

} // namespace gfdmix
