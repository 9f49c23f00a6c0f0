// Xu et al. (2009) particle shifting with Taylor correction.
#include <gfdmix/core/log_events.hpp>
#include <gfdmix/core/options.hpp>
#include <gfdmix/gfd/kernel.hpp>
#include <gfdmix/gfd/polynomial_refit.hpp>
#include <gfdmix/solver/shifting.hpp>

#include <algorithm>

namespace gfdmix {

template <int Dim>
PetscErrorCode Shifting<Dim>::setFromOptions(MPI_Comm comm)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, "shift_", "Particle shifting (Xu et al. 2009)", "gfdmix");
  PetscCall(GfdOptionsRangeReal("-coeff", "Shifting coefficient C (0 disables shifting)", &coeff_, 0, Bound::Closed, 1, Bound::Closed, nullptr));
  PetscCall(PetscOptionsBool("-mirror", "Walls act on the shift through mirror images of the fluid particles (not through wall and dummy particles)", "gfdmix", mirror_, &mirror_, nullptr));
  PetscCall(GfdOptionsRangeInt("-correction", "Order of the Taylor correction of shifted fields: 1 (gradient), 2 (quadratic least-squares fit) or 3 (cubic fit at the current positions)", &correction_, 1, 3, nullptr));
  PetscCall(PetscOptionsBool("-limit", "Clip the shifted value of the fit (-shift_correction 2, 3) to the range of the particle and its neighbours within 1.5 h", "gfdmix", limit_, &limit_, nullptr));
  PetscCall(PetscOptionsBool("-refit", "Fit the quadratic of -shift_correction 2 at the particles' current positions instead of taking the fit of the last stencil build", "gfdmix", refit_, &refit_, nullptr));
  const char *speeds[] = {"max", "local"};
  PetscInt    speed    = localSpeed_ ? 1 : 0;
  PetscCall(PetscOptionsEList("-speed", "Speed U in the shift C U dt: the largest speed in the domain (Xu et al. 2009) or the particle's own speed (Skillen et al. 2013)", "gfdmix", speeds, 2, speeds[speed], &speed, nullptr));
  localSpeed_ = speed == 1 ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(GfdOptionsRangeReal("-cap", "Largest shift per step in units of h", &cap_, 0, Bound::Open, 1, Bound::Closed, nullptr));
  PetscOptionsEnd();
  PetscCheck(correction_ > 1 || (!limit_ && !refit_), comm, PETSC_ERR_ARG_INCOMP, "-shift_limit and -shift_refit act on a fitted correction: they need -shift_correction 2 or 3, not %" PetscInt_FMT,
             correction_);
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The neighbours that act on particle i's shift: every neighbour, or (with -shift_mirror) the fluid
// neighbours and their mirror images across the walls i is near, itself included. A fluid particle
// and its neighbour lie on the same side of a wall, so a mirror image is never closer than the
// neighbour itself: the neighbour list holds every image within the support.
template <int Dim>
void Shifting<Dim>::actingOn(const ParticleSet<Dim> &ps, const NeighborList &nl, PetscInt i, const Box<Dim> &fluid, double support,
                             std::vector<Point<Dim>> &r) const
{
  r.clear();
  auto add = [&](const Point<Dim> &xj) {
    const Point<Dim> d = ps.x[i] - xj;
    const double     n = d.norm();
    if (n < support && n > 0) r.push_back(d);
  };
  if (!mirror_) {
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) add(ps.x[nl.index[k]]);
    return;
  }
  Point<Dim> face;
  int        near = 0;
  for (int d = 0; d < Dim; ++d) {
    const double lo = ps.x[i][d] - fluid.lo[d], hi = fluid.hi[d] - ps.x[i][d];
    face[d] = lo < hi ? fluid.lo[d] : fluid.hi[d];
    if (std::min(lo, hi) < support) near |= 1 << d;
  }
  auto reflect = [&](Point<Dim> x, int mask) {
    for (int d = 0; d < Dim; ++d)
      if (mask & (1 << d)) x[d] = 2 * face[d] - x[d];
    return x;
  };
  for (int mask = 0; mask < (1 << Dim); ++mask) {
    if ((mask & near) != mask) continue;
    if (mask) add(reflect(ps.x[i], mask));
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k)
      if (isFluid(ps.kind[nl.index[k]])) add(reflect(ps.x[nl.index[k]], mask));
  }
}

template <int Dim>
void Shifting<Dim>::compute(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, const double *u, PetscReal umax, PetscReal dt, const Box<Dim> &fluid, PetscReal margin,
                            std::vector<double> &dr) const
{
  const NeighborList     &nl      = *st.nl;
  const double            support = kKernelSupport * st.h, capLen = cap_ * st.h;
  std::vector<Point<Dim>> &r      = work_.acting;
  dr.assign(static_cast<size_t>(ps.numOwned()) * Dim, 0.0);
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    if (!isFluid(ps.kind[i])) continue;
    actingOn(ps, nl, i, fluid, support, r);
    if (r.empty()) continue;
    double rbar = 0;
    for (const auto &d : r) rbar += d.norm();
    rbar /= r.size();
    Point<Dim> s = Point<Dim>::Zero();
    for (const auto &d : r) s += (rbar * rbar / d.squaredNorm()) * d.normalized();
    const double speed = localSpeed_ ? Eigen::Map<const Eigen::Matrix<double, Dim, 1>>(u + i * Dim).norm() : umax;
    s *= coeff_ * speed * dt;
    if (s.norm() > capLen) s *= capLen / s.norm();
    // Never through a wall: clip the shift so the particle stays `margin` inside the fluid box.
    for (int d = 0; d < Dim; ++d) {
      const double lo = fluid.lo[d] + margin, hi = fluid.hi[d] - margin, x = ps.x[i][d];
      if (x + s[d] < lo) s[d] = x >= lo ? lo - x : std::max(s[d], 0.0);
      if (x + s[d] > hi) s[d] = x <= hi ? hi - x : std::min(s[d], 0.0);
    }
    for (int d = 0; d < Dim; ++d) dr[i * Dim + d] = s[d];
  }
}

// The shifted value of a fit can lie outside the values it was fitted to (the fit's weights are not
// all positive: tests/unit/test_shift_amplification.cpp); clipping to the range of the particle and
// its nearest neighbours (within 1.5 h) keeps the correction from creating new extrema.
template <int Dim>
void Shifting<Dim>::clipToNeighbours(const ParticleSet<Dim> &ps, const NeighborList &nl, double h, const double *f, int nc, double *shifted) const
{
  for (PetscInt i = 0; i < ps.numOwned(); ++i)
    if (isFluid(ps.kind[i])) ClampToLocalRange(ps, nl, i, ps.x[i], 1.5 * h, f, nc, &shifted[i * nc]);
}

template <int Dim>
PetscErrorCode Shifting<Dim>::apply(ParticleSet<Dim> &ps, const GfdOperators<Dim> &op, const std::vector<int> &fields, const std::vector<double> &dr, const std::vector<int> &bounded) const
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->shifting, 0, 0, 0, 0));
  const PetscInt n = ps.numOwned();
  auto          &grad = work_.grad, &f = work_.f, &shifted = work_.shifted;
  std::vector<int> all(fields);
  all.insert(all.end(), bounded.begin(), bounded.end());
  for (size_t q = 0; q < all.size(); ++q) {
    const int fi = all[q], nc = ps.field(fi).ncomp;
    shifted.resize(static_cast<size_t>(n) * nc);
    if (correction_ >= 2) {
      if (correction_ == 3 || refit_) PetscCall(RefitShift(ps, *op.stencils().nl, op.stencils().h, static_cast<int>(correction_), ps.data(fi), nc, dr.data(), shifted.data()));
      else op.quadraticShift(ps.data(fi), nc, dr.data(), shifted.data());
    } else {
      grad.resize(static_cast<size_t>(n) * Dim);
      f.resize(ps.numTotal());
      for (int c = 0; c < nc; ++c) {
        for (PetscInt j = 0; j < ps.numTotal(); ++j) f[j] = ps.data(fi)[j * nc + c];
        op.gradient(f.data(), grad.data());
        for (PetscInt i = 0; i < n; ++i) {
          shifted[i * nc + c] = f[i];
          for (int d = 0; d < Dim; ++d) shifted[i * nc + c] += grad[i * Dim + d] * dr[i * Dim + d];
        }
      }
    }
    if (limit_ || q >= fields.size()) clipToNeighbours(ps, *op.stencils().nl, op.stencils().h, ps.data(fi), nc, shifted.data());
    for (PetscInt i = 0; i < n; ++i)
      if (isFluid(ps.kind[i]))
        for (int c = 0; c < nc; ++c) ps.data(fi)[i * nc + c] = shifted[i * nc + c];
  }
  for (PetscInt i = 0; i < n; ++i)
    for (int d = 0; d < Dim; ++d) ps.x[i][d] += dr[i * Dim + d];
  PetscCall(PetscLogEventEnd(ev->shifting, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template class Shifting<2>;
template class Shifting<3>;

} // namespace gfdmix
