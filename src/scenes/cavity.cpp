// Lid-driven cavity scene: particles, wall velocities and normals.
#include <gfdmix/core/options.hpp>
#include <gfdmix/gfd/kernel.hpp>
#include <gfdmix/physics/solid_fraction.hpp>
#include <gfdmix/scenes/cavity.hpp>
#include <algorithm>
#include <cmath>
#include <cstdint>

namespace gfdmix {

namespace {
// The stretching map X(s) = s - a sin(2 pi s) / (2 pi) of -stretch and its slope X'(s).
double StretchMap(double s, double a) { return s - a * std::sin(2 * M_PI * s) / (2 * M_PI); }
double StretchSlope(double s, double a) { return 1 - a * std::cos(2 * M_PI * s); }
} // namespace

// Uniform number in [0, 1) from (id, salt): splitmix64.
static double Hash01(std::uint64_t id, std::uint64_t salt)
{
  std::uint64_t z = id * 0x9E3779B97F4A7C15ULL + salt * 0xBF58476D1CE4E5B9ULL + 0x94D049BB133111EBULL;
  z               = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z               = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return static_cast<double>((z ^ (z >> 31)) >> 11) * (1.0 / 9007199254740992.0);
}

PetscErrorCode CavityScene::setFromOptions(MPI_Comm comm)
{
  PetscFunctionBeginUser;
  PetscBool help; // -help lists the options of both the single-phase and the mixture cavity
  PetscCall(PetscOptionsHasHelp(nullptr, &help));
  PetscOptionsBegin(comm, nullptr, "Lid-driven cavity (unit square, lid speed 1)", "gfdmix");
  PetscCall(PetscOptionsBool("-mixture", "Fluid-solid mixture (the paper's two-phase cavity): solid fraction, mixture viscosity and inter-phase shear; the viscosity then follows from the material, not from -re", "gfdmix", mixture_, &mixture_, nullptr));
  if (!mixture_ || help) PetscCall(GfdOptionsRangeReal("-re", "Reynolds number U L / nu (single phase)", &re_, 0, Bound::Open, 1e6, Bound::Closed, nullptr));
  if (mixture_ || help) {
    PetscCall(GfdOptionsRangeReal("-alpha_left", "Solid fraction of the left half (x < 0.5) at t = 0", &alphaLeft_, 0, Bound::Closed, 1, Bound::Open, nullptr));
    PetscCall(GfdOptionsRangeReal("-alpha_right", "Solid fraction of the right half at t = 0", &alphaRight_, 0, Bound::Closed, 1, Bound::Open, nullptr));
  }
  {
    PetscReal g[3] = {gravity_[0], gravity_[1], 0};
    PetscInt  ng   = 3; // room for one too many, so that a wrong count is seen
    PetscBool set;
    PetscCall(PetscOptionsRealArray("-gravity", "Body force g = gx,gy [m/s^2] (0,0: none; the paper's cavity has none)", "gfdmix", g, &ng, &set));
    PetscCheck(!set || ng == 2, comm, PETSC_ERR_ARG_SIZ, "Option -gravity takes 2 components (gx,gy), got %" PetscInt_FMT, ng);
    gravity_ = Point<2>(g[0], g[1]);

  }
  PetscCall(GfdOptionsRangeReal("-dx", "Initial particle spacing [m] (1/dx must be an integer)", &dx_, 1e-4, Bound::Closed, 0.25, Bound::Closed, nullptr));
  const char *profiles[] = {"uniform", "regularised", "ramped"};
  PetscInt    profile   = static_cast<PetscInt>(profile_);
  PetscCall(PetscOptionsEList("-lid_profile", "Lid velocity: uniform (u = 1, the benchmark, singular at the lid ends), regularised (u = 16 x^2 (1 - x)^2) or ramped (u = 1 but for a C2 ramp from 0 over -lid_ramp at each end); the last two are smooth, with no corner singularity", "gfdmix", profiles, 3, profiles[profile], &profile, nullptr));
  profile_ = static_cast<LidProfile>(profile);
  PetscCall(GfdOptionsRangeReal("-lid_ramp", "Width of the ramps of -lid_profile ramped at the two lid ends [m]", &ramp_, 0, Bound::Open, 0.5, Bound::Closed, nullptr));
  PetscCall(PetscOptionsBool("-lid_corners_moving", "The lid's two end points and the corner dummy blocks above y = 1 move with the lid", "gfdmix", movingCorners_, &movingCorners_, nullptr));
  PetscCall(GfdOptionsRangeReal("-jitter", "Random displacement of the initial fluid particles, in units of dx", &jitter_, 0, Bound::Closed, 0.45, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-h_factor", "Smoothing length h in units of dx (support radius 3h)", &hFactor_, 0.8, Bound::Closed, 2.0, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeInt("-refine_levels", "Levels of a graded cloud around the two lid ends: level l has spacing dx/2^l (0: uniform; needs -eulerian)", &levels_, 0, 4, nullptr));
  PetscCall(GfdOptionsRangeReal("-refine_radius", "Half-width R of the squares around the lid ends refined to dx/2 (the depth of the band below the lid with -refine_region lid); level l covers R/2^(l-1) (a multiple of dx)", &refineRadius_, 0, Bound::Open, 2.0, Bound::Closed, nullptr));
  {
    const char *regions[] = {"lid_ends", "lid"};
    PetscInt    region    = refineLid_ ? 1 : 0;
    PetscCall(PetscOptionsEList("-refine_region", "Where -refine_levels refines: squares around the two lid ends, or a band below the whole lid", "gfdmix", regions, 2, regions[region], &region, nullptr));
    refineLid_ = region == 1;
  }
  PetscCall(GfdOptionsRangeReal("-refine_h_ramp", "Depth (in parent spacings) over which a refined level's h falls from the parent's to its own (0: h jumps 2:1 at the level's edge)", &hRamp_, 0, Bound::Closed, 8, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-stretch", "Stretched cloud: each coordinate s of the uniform cloud mapped to s - a sin(2 pi s) / (2 pi), spacing (1 - a) dx at the walls, (1 + a) dx mid-cavity (0: uniform; needs -eulerian)", &stretch_, 0, Bound::Closed, 0.6, Bound::Closed, nullptr));
  PetscCheck(stretch_ == 0 || levels_ == 0, comm, PETSC_ERR_ARG_INCOMP, "Options -stretch %g and -refine_levels %" PetscInt_FMT ": a cloud is either stretched or graded in levels", (double)stretch_, levels_);
  {
    // Enough layers that every first-row fluid particle sees a full support radius 3h: the uniform
    // cloud's reach 3h - dx/2, in the stretched rings X(k dx) behind the wall.
    const double   s0    = 0.5 * dx_;
    const double   reach = kKernelSupport * hFactor_ * dx_ * std::sqrt(StretchSlope(s0, stretch_) * (1 + stretch_)) - StretchMap(s0, stretch_);
    PetscInt       minLayers = 0;
    while (StretchMap((minLayers + 1) * dx_, stretch_) < reach - 1e-12 * dx_) ++minLayers;
    minLayers = std::max<PetscInt>(minLayers, 1);
    layers_   = minLayers;
    PetscCall(GfdOptionsRangeInt("-dummy_layers", "Dummy layers outside the wall line, each dx deep (default and least: enough for a full support at the first fluid row)", &layers_, minLayers, 16, nullptr));
  }
  PetscOptionsEnd();
  PetscCheck(!(profile_ != LidProfile::Uniform && movingCorners_), comm, PETSC_ERR_ARG_INCOMP, "Options -lid_profile %s and -lid_corners_moving: that lid is at rest at its ends, so its corners cannot move", profile_ == LidProfile::Regularised ? "regularised" : "ramped");
  if (mixture_ || help) PetscCall(mix_.setFromOptions(comm));
  if (mixture_) {
    const double hi = SolidFraction<2>::kCeiling * mix_.alphaMax;
    PetscCheck(alphaLeft_ < hi && alphaRight_ < hi, comm, PETSC_ERR_ARG_OUTOFRANGE, "Options -alpha_left %g / -alpha_right %g: each must lie in [0, %g) (below -alpha_max %g)", (double)alphaLeft_,
               (double)alphaRight_, hi, (double)mix_.alphaMax);
  }
  n_ = static_cast<PetscInt>(std::lround(1.0 / dx_));
  PetscCheck(std::abs(n_ * dx_ - 1.0) < 1e-9, comm, PETSC_ERR_ARG_OUTOFRANGE, "Option -dx = %g: the cavity needs 1/dx to be an integer (e.g. 0.05, 0.025)", (double)dx_);
  // The squares' edges must lie on cell edges of the next coarser level, so that the levels tile.
  const double cells = refineRadius_ / dx_;
  PetscCheck(levels_ == 0 || (std::abs(cells - std::round(cells)) < 1e-9 && cells >= 0.5), comm, PETSC_ERR_ARG_OUTOFRANGE,
             "Option -refine_radius = %g: must be a positive multiple of -dx %g", (double)refineRadius_, (double)dx_);
  PetscFunctionReturn(PETSC_SUCCESS);
}

Box<2> CavityScene::domain() const
{
  Box<2> b;
  const double pad = (layers_ + 0.5) * dx_;
  b.lo             = Point<2>::Constant(-pad);
  b.hi             = Point<2>::Constant(1 + pad);
  return b;
}

std::vector<std::string> CavityScene::termNames() const
{
  std::vector<std::string> names;
  if (mixture_) names = {"solid_fraction", "mixture_viscosity", "interphase_shear"};
  else names = {"viscosity"};
  if (gravity_.norm() > 0) names.push_back("body_force");
  return names;
}

TermParameters<2> CavityScene::termParameters() const
{
  TermParameters<2> p;
  p.nu      = 1.0 / re_; // U = L = 1
  p.gravity = gravity_;
  p.mixture = mix_;
  return p;
}

PetscErrorCode CavityScene::registerFields(ParticleSet<2> &ps)
{
  PetscFunctionBeginUser;
  PetscCall(ps.registerField("velocity", 2, true, &vel_));
  PetscCall(ps.registerField("pressure", 1, true, &p_));
  PetscCall(ps.registerField("normal", 2, false, &normal_));
  PetscCall(ps.registerField("wall_layer", 1, false, &layer_));
  ps.field(normal_).constant = ps.field(layer_).constant = true;
  if (levels_ > 0 || stretch_ > 0) {
    PetscCall(ps.registerField("smoothing_length", 1, true, &hField_));
    ps.field(hField_).constant = true;
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Chebyshev distance to the nearer lid end, d = max(min(|x|, |1 - x|), |1 - y|), or with
// -refine_region lid the distance to the lid's line, |1 - y|: level l covers d <= R / 2^(l-1).
// Closed, so that a lattice node on a level's edge belongs to the finer level, whose lattice holds
// it too.
double CavityScene::refinementDistance(const Point<2> &x) const
{
  return refineLid_ ? std::abs(1 - x[1]) : std::max(std::min(std::abs(x[0]), std::abs(1 - x[0])), std::abs(1 - x[1]));
}

int CavityScene::refinementLevel(const Point<2> &x) const
{
  const double d = refinementDistance(x);
  int          l = 0;
  while (l < levels_ && d <= refineRadius_ * std::ldexp(1.0, -l) + 1e-9 * dx_) ++l;
  return l;
}

// h of the particle at lattice point x of level `level`. Stretched cloud: h_factor times the
// geometric mean of the two local spacings, so that h^2 / h_factor^2 is the particle's cell area.
// Graded cloud: h_factor dx/2^l, or with -refine_h_ramp w the parent level's h at the level's outer
// edge, falling linearly to its own over a depth of w parent spacings, so that h does not jump 2:1
// across the interface.
double CavityScene::smoothingLengthAt(const Point<2> &x, int level) const
{
  if (stretch_ > 0) return hFactor_ * dx_ * std::sqrt(StretchSlope(x[0], stretch_) * StretchSlope(x[1], stretch_));
  const double own = hFactor_ * dx_ / (1 << level);
  if (level == 0 || hRamp_ <= 0) return own;
  const double depth = refineRadius_ * std::ldexp(1.0, 1 - level) - refinementDistance(x); // inside the level's edge
  const double parentSpacing = dx_ / (1 << (level - 1));
  return own * (1 + std::clamp(1 - depth / (hRamp_ * parentSpacing), 0.0, 1.0));
}

// The stretched cloud's map of the lattice point x. X is odd and X(1 + s) = 1 + X(s), so the walls
// stay at 0 and 1 and the dummies stay the mirror images of lattice nodes inside.
Point<2> CavityScene::stretched(const Point<2> &x) const
{
  if (stretch_ <= 0) return x;
  return Point<2>(StretchMap(x[0], stretch_), StretchMap(x[1], stretch_));
}

// Fluid particles of one level: the cells (i + 1/2, j + 1/2) dx/2^l whose centre has that level.
void CavityScene::addFluidLevel(ParticleSet<2> &ps, int level, PetscInt *gid, int rank, int size) const
{
  const PetscInt f = PetscInt(1) << level, nl = n_ * f;
  const double   d = dx_ / f;
  for (PetscInt j = 0; j < nl; ++j)
    for (PetscInt i = 0; i < nl; ++i) {
      const Point<2> c((i + 0.5) * d, (j + 0.5) * d);
      if (refinementLevel(c) != level) continue;
      const PetscInt g = (*gid)++;
      if (g % size != rank) continue;
      // Deterministic in gid, so every rank count builds the same cloud.
      const double jx = jitter_ * (2 * Hash01(g, 1) - 1), jy = jitter_ * (2 * Hash01(g, 2) - 1);
      const PetscInt p = ps.addOwned(stretched(Point<2>((i + 0.5 + jx) * d, (j + 0.5 + jy) * d)), g, Kind::Fluid);
      if (hField_ >= 0) ps.data(hField_)[p] = smoothingLengthAt(c, level);
    }
}

// Wall and dummy particles of one level: the nodes (i, j) dx/2^l outside the cavity's interior,
// layers dx deep, whose position has that level.
void CavityScene::addBoundaryLevel(ParticleSet<2> &ps, int level, PetscInt *gid, int rank, int size)
{
  const PetscInt f = PetscInt(1) << level, nl = n_ * f, depth = layers_ * f;
  const double   d = dx_ / f;
  for (PetscInt j = -depth; j <= nl + depth; ++j)
    for (PetscInt i = -depth; i <= nl + depth; ++i) {
      const bool interior = i > 0 && i < nl && j > 0 && j < nl;
      const Point<2> x(i * d, j * d);
      if (interior || refinementLevel(x) != level) continue;
      const PetscInt g = (*gid)++;
      if (pinned_ < 0) pinned_ = g; // the bottom-left outer corner dummy
      if (g % size != rank) continue;
      const bool     onWall = i >= 0 && i <= nl && j >= 0 && j <= nl;
      const Point<2> xs     = stretched(x);
      const PetscInt p      = ps.addOwned(xs, g, onWall ? Kind::Wall : Kind::Dummy);
      // The lid and the dummies above it move; the lid's end points and the corner blocks above
      // y = 1 belong to the side walls unless -lid_corners moving.
      const bool lid           = j >= nl && (movingCorners_ || (i > 0 && i < nl));
      ps.data(vel_)[2 * p]     = lid ? lidSpeed(xs[0]) : 0.0;
      ps.data(vel_)[2 * p + 1] = 0.0;
      Point<2> nrm(i < 0 ? -1.0 : (i > nl ? 1.0 : 0.0), j < 0 ? -1.0 : (j > nl ? 1.0 : 0.0));
      if (nrm.norm() > 0) nrm.normalize();
      // Layer index in units of dx: the outermost ring (Neumann rows in the PPE) is layer layers_
      // on every level; the finer rings inside it count as inner layers.
      const PetscInt k = std::max({-i, -j, i - nl, j - nl, PetscInt(0)});
      ps.data(layer_)[p]          = k == depth ? layers_ : std::min(layers_ - 1, (k + f - 1) / f);
      ps.data(normal_)[2 * p]     = nrm[0];
      ps.data(normal_)[2 * p + 1] = nrm[1];
      if (hField_ >= 0) ps.data(hField_)[p] = smoothingLengthAt(x, level);
    }
}

// Global ids: the fluid particles level by level, row by row; then the boundary lattice level by
// level (k dx, k = -layers .. n + layers on level 0, minus the interior), row by row. Without
// refinement: fluid 0 .. n^2-1, then the boundary.
PetscErrorCode CavityScene::createParticles(ParticleSet<2> &ps, int rank, int size)
{
  PetscFunctionBeginUser;
  PetscInt gid = 0;
  for (int l = 0; l <= levels_; ++l) addFluidLevel(ps, l, &gid, rank, size);
  const int alpha = ps.fieldIndex("solid_fraction"), nu = ps.fieldIndex("kinematic_viscosity");
  for (PetscInt p = 0; alpha >= 0 && p < ps.numOwned(); ++p) {
    ps.data(alpha)[p] = ps.x[p][0] < 0.5 ? alphaLeft_ : alphaRight_;
    if (nu >= 0) ps.data(nu)[p] = mix_.kinematicViscosity(ps.data(alpha)[p]);
  }
  pinned_ = -1;
  for (int l = 0; l <= levels_; ++l) addBoundaryLevel(ps, l, &gid, rank, size);
  PetscFunctionReturn(PETSC_SUCCESS);
}

// The regularised lid of Shen (1991), 16 x^2 (1 - x)^2: zero with zero slope at the ends, so the
// velocity is continuous at the corners and the solution smooth; it isolates the corner singularity
// from the rest of the discretisation error.
// The ramped lid keeps the uniform lid's flow but for the ends: u = S(d / w), d the distance to the
// nearer end, w = -lid_ramp, S = 10 t^3 - 15 t^4 + 6 t^5 (C2 at both ends of the ramp). It separates
// the singularity from the strength of the flow it drives: the regularised lid drives a vortex with
// half the kinetic energy.
double CavityScene::lidSpeed(double x) const
{
  if (profile_ == LidProfile::Uniform) return 1.0;
  if (x <= 0 || x >= 1) return 0.0;
  if (profile_ == LidProfile::Regularised) return 16 * x * x * (1 - x) * (1 - x);
  const double t = std::min(x, 1 - x) / ramp_;
  return t >= 1 ? 1.0 : t * t * t * (10 - 15 * t + 6 * t * t);
}

// Taylor's scraper: Stokes flow in the 90-degree corner between the lid (theta = 0, sliding along
// itself at speed U) and the side wall (theta = pi/2, at rest), psi = r f(theta) with
// f = A sin + C theta sin + D theta cos, f(0) = 0, f'(0) = U, f(pi/2) = f'(pi/2) = 0, so
// u_r = f', u_theta = -f, and p = -nu (f + f'')' / r = 2 nu (C sin + D cos) / r. Local coordinates:
// X along the lid away from the corner, Y into the fluid. The velocity is bounded but discontinuous
// at the corner, the pressure ~ 1/r; the nearer lid end is taken.
bool CavityScene::singularFlow(const Point<2> &x, SingularFlow<2> *sf) const
{
  if (profile_ != LidProfile::Uniform) return false;
  const bool   left = x[0] < 0.5;
  const double X = left ? x[0] : 1 - x[0], Y = 1 - x[1], r = std::hypot(X, Y);
  sf->corner = Point<2>(left ? 0.0 : 1.0, 1.0);
  if (r == 0) {
    sf->u = Point<2>::Zero();
    sf->p = 0;
    return true;
  }
  const double U = left ? 1.0 : -1.0; // the lid moves away from the left end, towards the right one
  const double D = U / (1 - M_PI * M_PI / 4), C = D * M_PI / 2, A = -D * M_PI * M_PI / 4;
  const double th = std::atan2(Y, X), s = std::sin(th), c = std::cos(th);
  const double f = A * s + C * th * s + D * th * c, fp = A * c + C * (s + th * c) + D * (c - th * s);
  const double ur = fp, ut = -f;
  const double uX = ur * c - ut * s, uY = ur * s + ut * c;
  sf->u = Point<2>(left ? uX : -uX, -uY);
  sf->p = 2.0 / re_ * (C * s + D * c) / r;
  return true;
}

PetscErrorCode CavityScene::view(MPI_Comm comm) const
{
  PetscFunctionBeginUser;
  if (mixture_) {
    const double am = 0.5 * (alphaLeft_ + alphaRight_);
    PetscCall(PetscPrintf(comm, "Mixture: rho_f = %g, rho_s = %g, mu_f = %g, alpha_max = %g, C0 = %g, C1 = %g; alpha = %g | %g at t = 0; nu_m(mean alpha %g) = %g (Re = %g when mixed)\n",
                          (double)mix_.rhoF, (double)mix_.rhoS, (double)mix_.muF, (double)mix_.alphaMax, (double)mix_.c0, (double)mix_.c1, (double)alphaLeft_, (double)alphaRight_, am,
                          mix_.kinematicViscosity(am), 1.0 / mix_.kinematicViscosity(am)));
  }
  const double nu = mixture_ ? mix_.kinematicViscosity(0.5 * (alphaLeft_ + alphaRight_)) : 1.0 / re_;
  PetscCall(PetscPrintf(comm, "Scene cavity (%s): Re = %g, dx = %g (%" PetscInt_FMT " x %" PetscInt_FMT " fluid particles), h = %g dx, %" PetscInt_FMT
                              " wall layer + %" PetscInt_FMT " dummy layers, nu = %g, %s lid\n",
                        mixture_ ? "mixture; Re and nu of the mixed state" : "single phase", 1.0 / nu, (double)dx_, n_, n_, (double)hFactor_, (PetscInt)1, layers_, nu,
                        profile_ == LidProfile::Uniform ? "uniform" : (profile_ == LidProfile::Regularised ? "regularised" : "ramped")));
  if (stretch_ > 0)
    PetscCall(PetscPrintf(comm, "Stretched cloud: a = %g, spacing %g dx at the walls to %g dx mid-cavity, h = h_factor sqrt(local cell area)\n", (double)stretch_, 1 - (double)stretch_, 1 + (double)stretch_));
  if (levels_ > 0)
    PetscCall(PetscPrintf(comm, "Graded cloud: %" PetscInt_FMT " level(s) %s, spacing dx/2^l within %g/2^(l-1) of %s, finest dx/%d\n", levels_,
                          refineLid_ ? "below the lid" : "around the lid ends", (double)refineRadius_, refineLid_ ? "it" : "them (Chebyshev distance)", 1 << levels_));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace gfdmix
