// Mirrored dummy velocities (see wall_mirror.hpp).
#include <gfdmix/core/log_events.hpp>
#include <gfdmix/gfd/kernel.hpp>
#include <gfdmix/gfd/stencil.hpp>
#include <gfdmix/solver/wall_mirror.hpp>
#include <algorithm>
#include <array>
#include <cmath>

namespace gfdmix {

// At a fixed or uniformly sliding no-slip wall u_t,tt = 0 and the wall's own acceleration and
// convection vanish, so the tangential momentum balance reads nu u_t,nn = dp/dt there. The pressure
// gradient at the mirror point (the mirror fit of p over fluid and wall particles) stands for the
// wall's: they differ by a d2p/(dt dn), O(h), so the dummy's added a^2 u_t,nn is off by O(h^3).
// Near corners tapered to none, or to the fit's curvature (-dummy_tangential_curvature_corner_fit).
static double BalanceCurvature(double fromPressure, double fromFit, double taper, bool blendToFit)
{
  return taper * fromPressure + (blendToFit ? (1 - taper) * fromFit : 0.0);
}

// The axis of the flat wall between a dummy at xd and its mirror point xm (the one coordinate in
// which they differ), or -1 behind a corner, where the mirror is a point reflection.
template <int Dim>
static int FlatWallAxis(const Point<Dim> &xd, const Point<Dim> &xm, PetscReal h)
{
  int axis = -1, axes = 0;
  for (int d = 0; d < Dim; ++d)
    if (std::abs(xd[d] - xm[d]) > 1e-9 * h) axis = d, ++axes;
  return axes == 1 ? axis : -1;
}

template <int Dim>
PetscErrorCode WallMirror<Dim>::setFromOptions(MPI_Comm comm)
{
  PetscFunctionBeginUser;
  comm_ = comm;
  PetscOptionsBegin(comm, nullptr, "Dummy-particle velocities", "gfdmix");
  PetscCall(PetscOptionsBool("-dummy_mirror", "Dummies carry the mirrored velocity 2 u_w - u(x_mirror) (else the wall velocity)", "gfdmix", mirror_, &mirror_, nullptr));
  const char *fits[] = {"linear", "quadratic"};
  PetscInt    fit    = quadratic_ ? 1 : 0;
  PetscCall(PetscOptionsEList("-dummy_mirror_fit", "MLS fit giving u(x_mirror): linear, or quadratic (exact for the curvature of a wall boundary layer)", "gfdmix", fits, 2, fits[fit], &fit, nullptr));
  quadratic_ = fit == 1;
  PetscCall(PetscOptionsBool("-dummy_normal_curvature", "Add to the odd mirror of the wall-normal velocity behind flat walls its curvature d2u_n/dn2 = -d/dt(du_t/dn) from the quadratic fit at the mirror point (implies -dummy_mirror_fit quadratic)", "gfdmix", curvature_, &curvature_, nullptr));
  PetscCall(PetscOptionsBool("-dummy_tangential_curvature", "Add to the odd mirror of the tangential velocity behind flat walls its wall-normal curvature d2u_t/dn2 from the quadratic fit at the mirror point, so the extension is exact for quadratic boundary layers (implies -dummy_mirror_fit quadratic)", "gfdmix", tangential_, &tangential_, nullptr));
  const char *sources[] = {"fit", "pressure"};
  PetscInt    source    = fromPressure_ ? 1 : 0;
  PetscCall(PetscOptionsEList("-dummy_tangential_curvature_source", "Where -dummy_tangential_curvature takes d2u_t/dn2: the quadratic fit at the mirror point, or the momentum balance at a no-slip wall, nu d2u_t/dn2 = dp/dt, from the last pressure (implies -dummy_tangential_curvature)", "gfdmix", sources, 2, sources[source], &source, nullptr));
  fromPressure_ = source == 1;
  tangential_   = static_cast<PetscBool>(tangential_ || fromPressure_);
  PetscCall(PetscOptionsReal("-dummy_tangential_curvature_corner", "With the pressure source: no curvature within R of a corner of the fluid region, full beyond 2R (the corner pressure is singular)", "gfdmix", cornerRadius_, &cornerRadius_, nullptr));
  PetscCall(PetscOptionsBool("-dummy_tangential_curvature_corner_fit", "With the pressure source: near the corners blend to the fit's curvature instead of none", "gfdmix", cornerFit_, &cornerFit_, nullptr));
  PetscCall(PetscOptionsReal("-dummy_tangential_curvature_clip", "With the pressure source: the added a^2 u_t,nn is at most K times |u(x_mirror) - u_w| (0: no bound)", "gfdmix", clip_, &clip_, nullptr));
  PetscCheck(clip_ >= 0 && clip_ <= 100, comm, PETSC_ERR_ARG_OUTOFRANGE, "-dummy_tangential_curvature_clip %g: accepted 0 (no bound) to 100", (double)clip_);
  PetscCheck(cornerRadius_ >= 0 && cornerRadius_ <= 0.5, comm, PETSC_ERR_ARG_OUTOFRANGE, "-dummy_tangential_curvature_corner %g: accepted 0 to 0.5 (a fraction of the region's size)", (double)cornerRadius_);
  quadratic_    = quadratic_ || curvature_ || tangential_;
  PetscCall(PetscOptionsBool("-dummy_mirror_ppe", "The PPE divergence sees the mirrored dummy velocities (else the wall velocity)", "gfdmix", ppe_, &ppe_, nullptr));
  PetscOptionsEnd();
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode WallMirror<Dim>::registerFields(ParticleSet<Dim> &ps)
{
  PetscFunctionBeginUser;
  PetscCall(ps.registerField("wall_velocity", Dim, false, &wallVel_));
  ps.field(wallVel_).constant = true;
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode WallMirror<Dim>::setUp(MPI_Comm comm, const Scene<Dim> &scene, ParticleSet<Dim> &ps, int vel, PetscReal h, const double *hField)
{
  PetscFunctionBeginUser;
  comm_   = comm;
  h_      = h;
  region_ = scene.fluidRegion();
  std::vector<double> mine; // gid, smoothing length, mirror point
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    for (int d = 0; d < Dim; ++d) ps.data(wallVel_)[i * Dim + d] = isFluid(ps.kind[i]) ? 0.0 : ps.data(vel)[i * Dim + d];
    Point<Dim> xm;
    if (ps.kind[i] != static_cast<int>(Kind::Dummy)) continue;
    PetscCheck(scene.mirrorPoint(ps.x[i], &xm), PETSC_COMM_SELF, PETSC_ERR_SUP, "Scene %s gives no mirror point for dummy gid %" PetscInt_FMT ": use -dummy_mirror 0",
               scene.name(), ps.gid[i]);
    mine.push_back(static_cast<double>(ps.gid[i]));
    mine.push_back(hField ? hField[i] : h);
    for (int d = 0; d < Dim; ++d) mine.push_back(xm[d]);
  }
  PetscMPIInt size, count = static_cast<PetscMPIInt>(mine.size());
  PetscCallMPI(MPI_Comm_size(comm, &size));
  std::vector<PetscMPIInt> counts(size), displ(size + 1, 0);
  PetscCallMPI(MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm));
  for (int r = 0; r < size; ++r) displ[r + 1] = displ[r] + counts[r];
  std::vector<double> all(displ[size]);
  PetscCallMPI(MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), displ.data(), MPI_DOUBLE, comm));
  const PetscInt nd = static_cast<PetscInt>(all.size()) / (Dim + 2);
  xm_.resize(nd);
  clipSide_.assign(static_cast<size_t>(nd) * Dim, 0);
  hm_.resize(nd);
  slot_.clear();
  for (PetscInt s = 0; s < nd; ++s) {
    slot_[static_cast<PetscInt>(all[s * (Dim + 2)])] = s;
    hm_[s] = all[s * (Dim + 2) + 1];
    for (int d = 0; d < Dim; ++d) xm_[s][d] = all[s * (Dim + 2) + 2 + d];
  }
  // Cell list of the mirror points.
  const double support = kKernelSupport * h_;
  lo_                  = nd ? xm_[0] : Point<Dim>::Zero();
  Point<Dim> hi        = lo_;
  for (const auto &x : xm_) {
    lo_ = lo_.cwiseMin(x);
    hi  = hi.cwiseMax(x);
  }
  size_t ncell = 1;
  for (int d = 0; d < Dim; ++d) ncell *= (nc_[d] = static_cast<int>(std::floor((hi[d] - lo_[d]) / support)) + 1);
  start_.assign(ncell + 1, 0);
  members_.resize(nd);
  std::vector<size_t> cell(nd);
  for (PetscInt s = 0; s < nd; ++s) {
    size_t c = 0;
    for (int d = Dim - 1; d >= 0; --d) c = c * nc_[d] + static_cast<size_t>((xm_[s][d] - lo_[d]) / support);
    start_[(cell[s] = c) + 1]++;
  }
  for (size_t c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
  std::vector<PetscInt> fill(start_.begin(), start_.end() - 1);
  for (PetscInt s = 0; s < nd; ++s) members_[fill[cell[s]]++] = s;
  if (fromPressure_) PetscCall(setUpCornerTaper(ps));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The pressure source's weight per slot (the mirror points never move): smoothstep from none within
// R of a corner of the region to full beyond 2R, R along the wall in units of the region's size.
// Each slot's dummy is owned by one rank; the sum over ranks fills every slot.
template <int Dim>
PetscErrorCode WallMirror<Dim>::setUpCornerTaper(const ParticleSet<Dim> &ps)
{
  PetscFunctionBeginUser;
  taper_.assign(xm_.size(), 0.0);
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    if (ps.kind[i] != static_cast<int>(Kind::Dummy)) continue;
    const PetscInt s = slot_.at(ps.gid[i]);
    const int      n = FlatWallAxis(ps.x[i], xm_[s], hm_[s]);
    if (n < 0) continue;
    double r2 = 0;
    for (int d = 0; d < Dim; ++d)
      if (d != n) r2 += std::pow(std::min(xm_[s][d] - region_.lo[d], region_.hi[d] - xm_[s][d]) / (region_.hi[d] - region_.lo[d]), 2);
    const double z = cornerRadius_ > 0 ? std::clamp(std::sqrt(r2) / cornerRadius_ - 1, 0.0, 1.0) : 1.0;
    taper_[s]      = z * z * (3 - 2 * z);
  }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, taper_.data(), static_cast<int>(taper_.size()), MPI_DOUBLE, MPI_SUM, comm_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Dummy entries (owned and ghost) of u set to uw (0 where uw is null).
template <int Dim>
static void SetDummies(const ParticleSet<Dim> &ps, double *u, const double *uw)
{
  for (PetscInt i = 0; i < ps.numTotal(); ++i)
    if (ps.kind[i] == static_cast<int>(Kind::Dummy))
      for (int d = 0; d < Dim; ++d) u[i * Dim + d] = uw ? uw[i * Dim + d] : 0.0;
}

template <int Dim>
void WallMirror<Dim>::wallValues(const ParticleSet<Dim> &ps, double *u, bool homogeneous) const
{
  SetDummies(ps, u, homogeneous ? nullptr : ps.data(wallVel_));
}

template <int Dim>
PetscErrorCode WallMirror<Dim>::apply(ParticleSet<Dim> &ps, Halo<Dim> &halo, double *u, bool homogeneous) const
{
  PetscFunctionBeginUser;
  const bool balance = fromPressure_ && (!homogeneous || frozen_);
  PetscCheck(!balance || pressure_ >= 0, comm_, PETSC_ERR_ORDER, "-dummy_tangential_curvature_source pressure needs the pressure field (setMomentumBalance)");
  PetscCall(extend(ps, halo, u, homogeneous ? nullptr : ps.data(wallVel_), balance ? ps.data(pressure_) : nullptr));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode WallMirror<Dim>::applyWith(ParticleSet<Dim> &ps, Halo<Dim> &halo, double *u, const double *uw) const
{
  PetscFunctionBeginUser;
  PetscCall(extend(ps, halo, u, uw, nullptr));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode WallMirror<Dim>::extend(ParticleSet<Dim> &ps, Halo<Dim> &halo, double *u, const double *uw, const double *p) const
{
  PetscFunctionBeginUser;
  if (!mirror_) {
    SetDummies(ps, u, uw);
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  std::vector<double> fit, curv, gradP;
  // With the pressure source, only the velocity itself (p given) gets the tangential curvature. The
  // pressure joins the velocity's fit as one more component: the same moments, one reduction.
  const bool tangential = tangential_ && (!fromPressure_ || p);
  const bool curved     = curvature_ || tangential;
  const int  nc         = p ? Dim + 1 : Dim;
  if (p) {
    packed_.resize(static_cast<size_t>(ps.numOwned()) * nc);
    for (PetscInt j = 0; j < ps.numOwned(); ++j) {
      for (int d = 0; d < Dim; ++d) packed_[j * nc + d] = u[j * Dim + d];
      packed_[j * nc + Dim] = p[j];
    }
  }
  PetscCall(fitAtMirrors(ps, p ? packed_.data() : u, &fit, curved ? &curv : nullptr, nc, p ? &gradP : nullptr));
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    if (ps.kind[i] != static_cast<int>(Kind::Dummy)) continue;
    const PetscInt s = slot_.at(ps.gid[i]);
    const double  *f = &fit[static_cast<size_t>(s) * nc];
    for (int d = 0; d < Dim; ++d) u[i * Dim + d] = (uw ? 2 * uw[i * Dim + d] : 0.0) - f[d];
    const int n = curved ? FlatWallAxis(ps.x[i], xm_[s], hm_[s]) : -1;
    if (n < 0) continue;
    // u(w + a n) + u(w - a n) = 2 u(w) + a^2 d2u/dn2, with 2a the dummy-mirror gap
    const double a2 = 0.25 * (ps.x[i] - xm_[s]).squaredNorm();
    for (int d = 0; d < Dim; ++d) {
      if (!(d == n ? static_cast<bool>(curvature_) : tangential)) continue;
      double k = curv[static_cast<size_t>(s) * Dim + d];
      if (p && d != n) k = BalanceCurvature(gradP[static_cast<size_t>(s) * Dim + d] / nu_, k, taper_[s], cornerFit_);
      double add = a2 * k;
      if (p && d != n && clip_ > 0) {
        // a layer thinner than the dummy's depth is no quadratic there: bound the added curvature
        // by the velocity difference the plain mirror carries across the wall
        const double diff = f[d] - (uw ? uw[i * Dim + d] : 0.0);
        signed char &side = clipSide_[static_cast<size_t>(s) * Dim + d];
        if (frozen_) {
          if (side) add = side * clip_ * diff;
        } else {
          const double      lim  = clip_ * std::abs(diff);
          const signed char sign = diff > 0 ? 1 : (diff < 0 ? -1 : 0);
          side                   = add > lim ? sign : (add < -lim ? static_cast<signed char>(-sign) : 0);
          add                    = std::clamp(add, -lim, lim);
        }
      }
      u[i * Dim + d] += add;
    }
  }
  PetscCall(halo.refreshReals(u, Dim));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Even extension of a scalar: a wall particle takes the kernel-weighted mean of its fluid
// neighbours, a dummy the MLS value at its mirror point (fluid and wall particles), so the field
// has no normal gradient at the wall. Independent of -dummy_mirror, which concerns the velocity.
template <int Dim>
PetscErrorCode WallMirror<Dim>::applyEven(ParticleSet<Dim> &ps, Halo<Dim> &halo, const Stencils<Dim> &st, double *f, int nc) const
{
  PetscFunctionBeginUser;
  const NeighborList &nl = *st.nl;
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    if (ps.kind[i] != static_cast<int>(Kind::Wall)) continue;
    double sw = 0;
    for (int c = 0; c < nc; ++c) f[i * nc + c] = 0;
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const PetscInt j = nl.index[k];
      if (!isFluid(ps.kind[j])) continue;
      sw += st.w[k];
      for (int c = 0; c < nc; ++c) f[i * nc + c] += st.w[k] * f[j * nc + c];
    }
    PetscCheck(sw > 0, PETSC_COMM_SELF, PETSC_ERR_PLIB, "Wall particle gid %" PetscInt_FMT " has no fluid neighbour to take a value from", ps.gid[i]);
    for (int c = 0; c < nc; ++c) f[i * nc + c] /= sw;
  }
  std::vector<double> fit;
  PetscCall(fitAtMirrors(ps, f, &fit, nullptr, nc));
  for (PetscInt i = 0; i < ps.numOwned(); ++i)
    if (ps.kind[i] == static_cast<int>(Kind::Dummy))
      for (int c = 0; c < nc; ++c) f[i * nc + c] = fit[static_cast<size_t>(slot_.at(ps.gid[i])) * nc + c];
  PetscCall(halo.refreshReals(f, nc));
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Calls f(slot, r, w) for every mirror point within the kernel support of x, r = (x - x_m) / h_m,
// w the kernel weight.
template <int Dim>
template <class F>
void WallMirror<Dim>::forEachMirrorPoint(const Point<Dim> &x, F &&f) const
{
  const double         support = kKernelSupport * h_;
  std::array<int, Dim> c0;
  for (int d = 0; d < Dim; ++d) {
    c0[d] = static_cast<int>(std::floor((x[d] - lo_[d]) / support));
    if (c0[d] < -1 || c0[d] > nc_[d]) return;
  }
  for (int b = 0; b < static_cast<int>(std::pow(3, Dim)); ++b) {
    size_t cell  = 0;
    bool   valid = true;
    for (int d = Dim - 1, bb = b; d >= 0; --d) {
      const int cd = c0[d] + (bb % 3) - 1;
      bb /= 3;
      valid = valid && cd >= 0 && cd < nc_[d];
      cell  = cell * nc_[d] + cd;
    }
    if (!valid) continue;
    for (PetscInt k = start_[cell]; k < start_[cell + 1]; ++k) {
      const PetscInt   s = members_[k];
      const Point<Dim> r = (x - xm_[s]) / hm_[s];
      const double     w = QuinticKernel(r.norm());
      if (w > 0) f(s, r, w);
    }
  }
}

template <int Dim>
PetscErrorCode WallMirror<Dim>::fitAtMirrors(const ParticleSet<Dim> &ps, const double *u, std::vector<double> *fit, std::vector<double> *curv, int nc, std::vector<double> *grad) const
{
  PetscFunctionBeginUser;
  // MLS around x_m with the basis p = (1, s, [s_a s_b]), s = (x_j - x_m)/h: moments M = sum w p p^T
  // (m x m) and b = sum w p u_j^T (m x nc), from owned fluid and wall particles, summed over ranks.
  const int      m = quadratic_ ? 1 + Stencils<Dim>::kQuadTerms : Dim + 1, stride = m * m + m * nc;
  const PetscInt nd = static_cast<PetscInt>(xm_.size());
  std::vector<double> acc(static_cast<size_t>(nd) * stride, 0.0);
  for (PetscInt j = 0; j < ps.numOwned(); ++j) {
    if (ps.kind[j] == static_cast<int>(Kind::Dummy)) continue; // dummies hold extrapolated values
    forEachMirrorPoint(ps.x[j], [&](PetscInt s, const Point<Dim> &r, double w) {
      double p[1 + Stencils<Dim>::kQuadTerms] = {1.0};
      const auto q = QuadraticBasis<Dim>(r);
      for (int t = 1; t < m; ++t) p[t] = q[t - 1];
      double *a = &acc[static_cast<size_t>(s) * stride];
      for (int x = 0; x < m; ++x) {
        for (int y = 0; y < m; ++y) a[x * m + y] += w * p[x] * p[y];
        for (int d = 0; d < nc; ++d) a[m * m + x * nc + d] += w * p[x] * u[j * nc + d];
      }
    });
  }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, acc.data(), static_cast<int>(acc.size()), MPI_DOUBLE, MPI_SUM, comm_));
  fit->assign(static_cast<size_t>(nd) * nc, 0.0);
  if (curv) curv->assign(static_cast<size_t>(nd) * Dim, 0.0);
  if (grad) grad->assign(static_cast<size_t>(nd) * Dim, 0.0);
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    if (ps.kind[i] != static_cast<int>(Kind::Dummy)) continue;
    const auto it = slot_.find(ps.gid[i]);
    PetscCheck(it != slot_.end(), PETSC_COMM_SELF, PETSC_ERR_PLIB, "Dummy gid %" PetscInt_FMT " has no mirror point", ps.gid[i]);
    const double         *a = &acc[static_cast<size_t>(it->second) * stride];
    const Eigen::MatrixXd M = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(a, m, m);
    const Eigen::MatrixXd B = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(a + m * m, m, nc);
    const double          scale = M.trace() / m;
    PetscCheck(scale > 0 && M.determinant() / std::pow(scale, m) > 1e-10, PETSC_COMM_SELF, PETSC_ERR_MAT_LU_ZRPVT,
               "Singular mirror fit for dummy gid %" PetscInt_FMT ": too few fluid or wall particles within 3h of its mirror point", ps.gid[i]);
    const Eigen::MatrixXd coef = M.ldlt().solve(B);
    for (int d = 0; d < nc; ++d) (*fit)[static_cast<size_t>(it->second) * nc + d] = coef(0, d);
    if (grad)
      for (int t = 0; t < Dim; ++t) (*grad)[static_cast<size_t>(it->second) * Dim + t] = coef(1 + t, nc - 1) / hm_[it->second];
    if (!curv) continue;
    // Behind a flat wall (the gap to the mirror point along one axis n), per component: for u_n,
    // d2u_n/dn2 = -sum_t d2u_t/(dt dn) by div u = 0 differentiated along n (the fit's coefficient of
    // s_t s_n is h^2 d2u_t/(dt dn)); for a tangential u_t, d2u_t/dn2 = 2 h^-2 (coefficient of s_n^2).
    const int n = FlatWallAxis(ps.x[i], xm_[it->second], hm_[it->second]);
    if (n < 0) continue; // corners: the plain odd mirror
    const double h2 = hm_[it->second] * hm_[it->second];
    double      *k  = &(*curv)[static_cast<size_t>(it->second) * Dim];
    for (int t = 0; t < Dim; ++t)
      if (t != n) {
        k[n] -= coef(1 + QuadraticDiagonal<Dim>(std::min(t, n)) + std::abs(t - n), t) / h2;
        k[t] = 2 * coef(1 + QuadraticDiagonal<Dim>(n), t) / h2;
      }
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode WallMirror<Dim>::fitWeights(const ParticleSet<Dim> &ps, std::vector<FitWeight> *out) const
{
  PetscFunctionBeginUser;
  const int      m  = quadratic_ ? 1 + Stencils<Dim>::kQuadTerms : Dim + 1;
  const PetscInt nd = static_cast<PetscInt>(xm_.size());
  auto basis = [m](const Point<Dim> &r) {
    Eigen::VectorXd p(m);
    p[0]         = 1.0;
    const auto q = QuadraticBasis<Dim>(r);
    for (int t = 1; t < m; ++t) p[t] = q[t - 1];
    return p;
  };
  std::vector<double> acc(static_cast<size_t>(nd) * m * m, 0.0);
  for (PetscInt j = 0; j < ps.numOwned(); ++j) {
    if (ps.kind[j] == static_cast<int>(Kind::Dummy)) continue;
    forEachMirrorPoint(ps.x[j], [&](PetscInt s, const Point<Dim> &r, double w) {
      const Eigen::VectorXd p = basis(r);
      Eigen::Map<Eigen::MatrixXd>(&acc[static_cast<size_t>(s) * m * m], m, m) += w * p * p.transpose();
    });
  }
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, acc.data(), static_cast<int>(acc.size()), MPI_DOUBLE, MPI_SUM, comm_));
  // The fitted value at x_m is e_0^T M^-1 sum_j w_j p_j u_j: particle j's weight is w_j (M^-1 e_0) . p_j.
  std::vector<Eigen::VectorXd> row(nd);
  for (PetscInt s = 0; s < nd; ++s) {
    const Eigen::Map<const Eigen::MatrixXd> M(&acc[static_cast<size_t>(s) * m * m], m, m);
    const double                            scale = M.trace() / m;
    PetscCheck(scale > 0 && M.determinant() / std::pow(scale, m) > 1e-10, PETSC_COMM_SELF, PETSC_ERR_MAT_LU_ZRPVT,
               "Singular mirror fit for dummy slot %" PetscInt_FMT ": too few fluid or wall particles within 3h of its mirror point", s);
    row[s] = M.ldlt().solve(Eigen::VectorXd::Unit(m, 0));
  }
  out->clear();
  for (PetscInt j = 0; j < ps.numOwned(); ++j) {
    if (ps.kind[j] == static_cast<int>(Kind::Dummy)) continue;
    forEachMirrorPoint(ps.x[j], [&](PetscInt s, const Point<Dim> &r, double w) { out->push_back({s, j, w * row[s].dot(basis(r))}); });
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode WallMirror<Dim>::slotRows(const ParticleSet<Dim> &ps, const std::vector<PetscInt> &rowIndex, std::vector<PetscInt> *rows) const
{
  PetscFunctionBeginUser;
  rows->assign(xm_.size(), 0);
  for (PetscInt i = 0; i < ps.numOwned(); ++i)
    if (ps.kind[i] == static_cast<int>(Kind::Dummy)) (*rows)[static_cast<size_t>(slot_.at(ps.gid[i]))] = rowIndex[i] + 1;
  PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, rows->data(), static_cast<int>(rows->size()), MPIU_INT, MPI_SUM, comm_));
  for (PetscInt &r : *rows) {
    PetscCheck(r > 0, comm_, PETSC_ERR_PLIB, "A mirror point's dummy is owned by no rank");
    --r;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

template class WallMirror<2>;
template class WallMirror<3>;

} // namespace gfdmix
