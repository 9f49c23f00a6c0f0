// Fourth-order velocity filter after the projection (see the header for why).
#include <gfdmix/core/log_events.hpp>
#include <gfdmix/core/options.hpp>
#include <gfdmix/solver/velocity_filter.hpp>

namespace gfdmix {

template <int Dim>
PetscErrorCode VelocityFilter<Dim>::setFromOptions(MPI_Comm comm)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, "projection_", "Velocity filter after the projection", "gfdmix");
  PetscCall(GfdOptionsRangeReal("-filter", "Strength eps of the fourth-order filter u -= eps h^4 L(L u) after each projection, which makes the frozen projection a contraction (0: off, the paper's projection)", &eps_, 0, Bound::Closed, 0.01, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-filter_wall_band", "Within this many h of a wall the filter acts on the wall-normal velocity only, not on the boundary layer's tangential one (0: every component everywhere)", &band_, 0, Bound::Closed, 10, Bound::Closed, nullptr));
  PetscOptionsEnd();
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
bool VelocityFilter<Dim>::filtered(const Point<Dim> &x, int d, double h) const
{
  if (band_ <= 0) return true;
  const double w = band_ * h;
  for (int e = 0; e < Dim; ++e) {
    if (e == d) continue;
    if (x[e] - walls_.lo[e] < w || walls_.hi[e] - x[e] < w) return false; // d is tangential to that wall
  }
  return true;
}

template <int Dim>
PetscErrorCode VelocityFilter<Dim>::apply(ParticleSet<Dim> &ps, Halo<Dim> &halo, const WallMirror<Dim> &mirror, const Stencils<Dim> &st, const double *uw, PetscReal h, const double *hField, double *u)
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->filter, 0, 0, 0, 0));
  const PetscInt    n = ps.numOwned(), nt = ps.numTotal();
  GfdOperators<Dim> op(ps, st);
  // First Laplacian: of u with its own wall closure (a copy, so the step's dummies stay as they were).
  ext_.assign(u, u + static_cast<size_t>(nt) * Dim);
  PetscCall(mirror.applyWith(ps, halo, ext_.data(), uw));
  lap_.assign(static_cast<size_t>(nt) * Dim, 0.0); // owned entries written, the rest set below
  op.laplacian(ext_.data(), Dim, lap_.data());
  // Second: of L u, extended evenly to walls and dummies.
  PetscCall(halo.refreshReals(lap_.data(), Dim));
  PetscCall(mirror.applyEven(ps, halo, st, lap_.data(), Dim));
  op.laplacian(lap_.data(), Dim, ext_.data());
  for (PetscInt i = 0; i < n; ++i) {
    if (!isFluid(ps.kind[i])) continue;
    const double hi = hField ? hField[i] : h, h2 = hi * hi, c = eps_ * h2 * h2;
    for (int d = 0; d < Dim; ++d)
      if (filtered(ps.x[i], d, hi)) u[i * Dim + d] -= c * ext_[i * Dim + d];
  }
  PetscCall(halo.refreshReals(u, Dim));
  PetscCall(PetscLogEventEnd(ev->filter, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template class VelocityFilter<2>;
template class VelocityFilter<3>;

} // namespace gfdmix
