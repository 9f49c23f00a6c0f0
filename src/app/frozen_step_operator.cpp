// Frozen-particle step operator: probes the projection (and predictor) with unit velocity fields,
// for spectral stability checks (method notes section 2b), and one projection of a given field.
// With -eulerian_convection remesh the whole step also re-samples at the departure points of the
// velocity held when it is called (frozen, like the particles), without the limiter: the step is
// then linear in u, and its spectrum is that of the remeshed scheme about that state.
#include <gfdmix/app/simulation.hpp>
#include <gfdmix/solver/remesh.hpp>

namespace gfdmix {

// Freezes the particles and the advecting velocity at the current state and lays out the probe's
// state vector: this rank's fluid velocities, then (with -pressure_increment, or with dummies that
// read the last pressure: -dummy_tangential_curvature_source pressure) every owned pressure, then
// (with the remeshed step's relaxation) what every owned row left after the projection.
template <int Dim>
PetscErrorCode Simulation<Dim>::frozenStepBegin(PetscReal dt, bool withTerms, PetscInt *ndof)
{
  PetscFunctionBeginUser;
  PetscCheck(!frozen_.active, comm_, PETSC_ERR_ORDER, "frozenStepBegin called twice without frozenStepEnd");
  xBuilt_.clear(); // force a rebuild so the lists match the current positions
  PetscCall(updateNeighbours());
  PetscCall(buildStencils());
  FrozenProbe &f = frozen_;
  f.saved        = ps_;
  if (withTerms && opt_.remesh) { // the held state's advecting velocity, as its own step takes it
    const double *a;
    PetscCall(remeshAdvecting(dt, &a));
    if (!a) a = ps_.data(vel_);
    f.advecting.assign(a, a + ps_.numOwned() * Dim);
    ps_ = f.saved;
  }
  homogeneous_   = true;
  mirror_.setFrozen(true);
  f.dt     = dt;
  f.terms  = withTerms;
  f.remesh = withTerms && opt_.remesh;
  f.fluid.clear();
  for (PetscInt i = 0; i < ps_.numOwned(); ++i)
    if (isFluid(ps_.kind[i])) f.fluid.push_back(i);
  f.nu = static_cast<PetscInt>(f.fluid.size()) * Dim;
  f.np = phi_ >= 0 || mirror_.balanceFromPressure() ? ps_.numOwned() : 0;
  f.nr = res_ >= 0 ? ps_.numOwned() : 0;
  PetscInt nmine = f.nu + f.np + f.nr;
  f.offset       = 0;
  PetscCallMPI(MPI_Exscan(&nmine, &f.offset, 1, MPIU_INT, MPI_SUM, comm_));
  if (rank_ == 0) f.offset = 0;
  PetscCallMPI(MPI_Allreduce(&nmine, &f.total, 1, MPIU_INT, MPI_SUM, comm_));
  f.col.assign(f.total, 0.0);
  f.active = true;
  *ndof    = f.total;
  PetscFunctionReturn(PETSC_SUCCESS);
}

// y = S x (or P x) for a state vector held alike by every rank. Collective.
template <int Dim>
PetscErrorCode Simulation<Dim>::frozenStepApply(const double *x, double *y)
{
  PetscFunctionBeginUser;
  FrozenProbe &f = frozen_;
  PetscCheck(f.active, comm_, PETSC_ERR_ORDER, "frozenStepApply needs frozenStepBegin first");
  std::fill(ps_.field(vel_).v.begin(), ps_.field(vel_).v.end(), 0.0);
  std::fill(ps_.field(p_).v.begin(), ps_.field(p_).v.end(), 0.0);
  if (phi_ >= 0) std::fill(ps_.field(phi_).v.begin(), ps_.field(phi_).v.end(), 0.0);
  if (res_ >= 0) std::fill(ps_.field(res_).v.begin(), ps_.field(res_).v.end(), 0.0);
  const double *mine = x + f.offset;
  for (size_t a = 0; a < f.fluid.size(); ++a)
    for (int d = 0; d < Dim; ++d) ps_.data(vel_)[f.fluid[a] * Dim + d] = mine[a * Dim + d];
  for (PetscInt i = 0; i < f.np; ++i) ps_.data(p_)[i] = mine[f.nu + i];
  for (PetscInt i = 0; i < f.nr; ++i) ps_.data(res_)[i] = mine[f.nu + f.np + i];
  PetscCall(halo_.refreshReals(ps_.data(vel_), Dim));
  PetscCall(mirror_.apply(ps_, halo_, ps_.data(vel_), true)); // dummies are part of the linear map
  if (f.terms) PetscCall(predict(f.dt));
  else {
    ustar_.assign(ps_.data(vel_), ps_.data(vel_) + ps_.numTotal() * Dim);
    PetscCall(subtractOldPressureGradient(f.dt));
  }
  PetscCall(project(f.dt));
  if (f.remesh) {
    PetscCall(mirror_.apply(ps_, halo_, ps_.data(vel_), true));
    PetscCall(RemeshVelocity(ps_, st_, f.dt, 0.0, static_cast<int>(remeshDegree_), remeshAboutDeparture_, ps_.data(vel_), f.advecting.data(), shift_, work_));
  }
  std::fill(f.col.begin(), f.col.end(), 0.0);
  double *out = f.col.data() + f.offset;
  for (size_t a = 0; a < f.fluid.size(); ++a)
    for (int d = 0; d < Dim; ++d) out[a * Dim + d] = ps_.data(vel_)[f.fluid[a] * Dim + d];
  for (PetscInt i = 0; i < f.np; ++i) out[f.nu + i] = ps_.data(p_)[i];
  for (PetscInt i = 0; i < f.nr; ++i) out[f.nu + f.np + i] = ps_.data(res_)[i];
  PetscCallMPI(MPI_Allreduce(f.col.data(), y, f.total, MPI_DOUBLE, MPI_SUM, comm_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Restores the state frozenStepBegin found.
template <int Dim>
PetscErrorCode Simulation<Dim>::frozenStepEnd()
{
  PetscFunctionBeginUser;
  PetscCheck(frozen_.active, comm_, PETSC_ERR_ORDER, "frozenStepEnd without frozenStepBegin");
  ps_          = frozen_.saved;
  homogeneous_ = false;
  mirror_.setFrozen(false);
  frozen_ = FrozenProbe{};
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode Simulation<Dim>::frozenStepOperator(PetscReal dt, bool withTerms, std::vector<double> *M, PetscInt *ndof)
{
  PetscFunctionBeginUser;
  PetscCall(frozenStepBegin(dt, withTerms, ndof));
  const PetscInt total = *ndof;
  M->assign(static_cast<size_t>(total) * total, 0.0);
  std::vector<double> unit(total, 0.0);
  for (PetscInt k = 0; k < total; ++k) {
    unit[k] = 1.0;
    PetscCall(frozenStepApply(unit.data(), M->data() + static_cast<size_t>(k) * total));
    unit[k] = 0.0;
  }
  PetscCall(frozenStepEnd());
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
template PetscErrorCode Simulation<2>::frozenStepBegin(PetscReal, bool, PetscInt *);
template PetscErrorCode Simulation<2>::frozenStepApply(const double *, double *);
template PetscErrorCode Simulation<2>::frozenStepEnd();

} // namespace gfdmix
