// Mirrored dummy velocities u_d = 2 u_w - u(x_m) (solver/wall_mirror): with the quadratic MLS fit
// at the mirror point, a quadratic velocity field gives every dummy its exact mirrored value, on the
// cavity's initial lattice and on a jittered cloud, corners included. The linear fit misses the
// curvature by O(h^2 u''), which is what biases the viscous term in a wall boundary layer.
#include "test_cavity_cloud.hpp"
#include "test_no_slip_field.hpp"
#include <gfdmix/gfd/operators.hpp>
#include <gfdmix/solver/wall_mirror.hpp>
#include <gtest/gtest.h>
#include <cmath>

using namespace gfdmix;

namespace {

// Two different quadratics, one per velocity component, O(1) over the unit cavity.
Point<2> Field(const Point<2> &x)
{
  return Point<2>(0.3 + 0.5 * x[0] - 0.7 * x[1] + 1.1 * x[0] * x[0] - 0.6 * x[0] * x[1] + 2.3 * x[1] * x[1],
                  -0.2 + 0.4 * x[0] + 0.9 * x[1] - 1.7 * x[0] * x[0] + 0.8 * x[0] * x[1] - 0.5 * x[1] * x[1]);
}

// The cavity's initial cloud with a wall mirror set up from the options in the database.
struct MirroredCloud {
  test::CavityCloud c;
  WallMirror<2>     mirror;
  int               vel = -1;
  explicit MirroredCloud(const char *options)
  {
    EXPECT_EQ(PetscOptionsClear(nullptr), 0);
    EXPECT_EQ(PetscOptionsInsertString(nullptr, options), 0);
    EXPECT_EQ(mirror.setFromOptions(PETSC_COMM_WORLD), 0);
    EXPECT_EQ(c.build(PETSC_COMM_WORLD, [&](ParticleSet<2> &ps) { return mirror.registerFields(ps); }), 0);
    vel = c.ps.fieldIndex("velocity");
    EXPECT_EQ(mirror.setUp(PETSC_COMM_WORLD, c.scene, c.ps, vel, c.scene.smoothingLength()), 0);
  }
};

// Largest |u_d - (2 u_w - u(x_m))| over all dummies, with u(x_m) from the field itself.
double MirrorError(const char *options)
{
  MirroredCloud   m(options);
  auto           &c = m.c;
  auto           &mirror = m.mirror;
  ParticleSet<2> &ps  = c.ps;
  const int       vel = m.vel;
  std::vector<Point<2>> wall(ps.numOwned());
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    wall[i] = Point<2>(ps.data(vel)[2 * i], ps.data(vel)[2 * i + 1]); // the scene's wall velocity
    const Point<2> f = Field(ps.x[i]);
    if (ps.kind[i] != static_cast<int>(Kind::Dummy))
      for (int d = 0; d < 2; ++d) ps.data(vel)[2 * i + d] = f[d];
  }
  EXPECT_EQ(c.halo.refreshReals(ps.data(vel), 2), 0);
  EXPECT_EQ(mirror.apply(ps, c.halo, ps.data(vel), false), 0);
  double err = 0, all = 0;
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    if (ps.kind[i] != static_cast<int>(Kind::Dummy)) continue;
    Point<2> xm;
    EXPECT_TRUE(c.scene.mirrorPoint(ps.x[i], &xm));
    const Point<2> expected = 2 * wall[i] - Field(xm);
    err = std::max(err, (Point<2>(ps.data(vel)[2 * i], ps.data(vel)[2 * i + 1]) - expected).norm());
  }
  MPI_Allreduce(&err, &all, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  PetscPrintf(PETSC_COMM_WORLD, "[%s] max dummy error %.3e\n", options, all);
  return all;
}

} // namespace

TEST(WallMirror, QuadraticFitIsExactForQuadraticFieldsOnTheLattice)
{
  EXPECT_LT(MirrorError("-dx 0.05 -dummy_mirror_fit quadratic"), 1e-11);
}

TEST(WallMirror, QuadraticFitIsExactForQuadraticFieldsOnAJitteredCloud)
{
  EXPECT_LT(MirrorError("-dx 0.05 -jitter 0.3 -dummy_mirror_fit quadratic"), 1e-11);
}

TEST(WallMirror, LinearFitMissesTheCurvatureBySecondOrder)
{
  // u'' is O(1), so the linear fit's error is about h^2 at each spacing and drops 4 times per halving.
  const double coarse = MirrorError("-dx 0.05 -dummy_mirror_fit linear"), fine = MirrorError("-dx 0.025 -dummy_mirror_fit linear");
  EXPECT_GT(coarse, 1e-3);
  EXPECT_NEAR(coarse / fine, 4.0, 0.6);
}

namespace {

using test::NoSlip;
using test::NoSlipLaplacian;
using test::Pw;

struct NearWallErrors {
  double lapFirstRow = 0, lapInterior = 0, divFirstRow = 0;
};

// The viscous Laplacian (eq. 13) and the fit divergence of NoSlip with homogeneous mirrored dummies:
// largest error in the first fluid row above the bottom wall (0.25 < x < 0.75) and in the interior.
// balance: the dummies see the wall's momentum balance through a pressure with nu dp/dx = nu u_yy
// on the bottom wall, p = -12 nu (x^3/3 - x^4/2 + x^5/5)(1 - 2y), walls at rest.
NearWallErrors NoSlipOperatorErrors(double dx, const char *mirrorOptions = "", bool fitLaplacian = false, bool balance = false)
{
  char options[256];
  PetscSNPrintf(options, sizeof(options), "-dx %g %s", dx, mirrorOptions);
  MirroredCloud   m(options);
  auto           &c      = m.c;
  auto           &mirror = m.mirror;
  ParticleSet<2> &ps     = c.ps;
  const int       vel    = m.vel;
  EXPECT_EQ(BuildStencils(ps, c.nl, c.scene.smoothingLength(), &c.st, 1, true, nullptr), 0);
  c.st.gradientFromFit  = true; // the shipped -projection_gradient fit
  c.st.laplacianFromFit = fitLaplacian;
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    const Point<2> f = isFluid(ps.kind[i]) ? NoSlip(ps.x[i]) : Point<2>::Zero();
    for (int d = 0; d < 2; ++d) ps.data(vel)[2 * i + d] = f[d];
  }
  EXPECT_EQ(c.halo.refreshReals(ps.data(vel), 2), 0);
  if (balance) {
    const double nu = 1e-3;
    const int    p = ps.fieldIndex("pressure"), uw = ps.fieldIndex("wall_velocity");
    for (PetscInt i = 0; i < ps.numOwned(); ++i) {
      const double x = ps.x[i][0], y = ps.x[i][1];
      ps.data(p)[i] = -12 * nu * (x * x * x / 3 - x * x * x * x / 2 + x * x * x * x * x / 5) * (1 - 2 * y);
      for (int d = 0; d < 2; ++d) ps.data(uw)[2 * i + d] = 0;
    }
    mirror.setMomentumBalance(p, nu);
  }
  EXPECT_EQ(mirror.apply(ps, c.halo, ps.data(vel), !balance), 0);
  GfdOperators<2>     op(ps, c.st);
  std::vector<double> lap(2 * ps.numOwned()), div(ps.numOwned());
  op.laplacian(ps.data(vel), 2, lap.data());
  op.divergence(ps.data(vel), div.data());
  double e[3] = {0, 0, 0};
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    const Point<2> &x = ps.x[i];
    if (!isFluid(ps.kind[i])) continue;
    const double el = (Point<2>(lap[2 * i], lap[2 * i + 1]) - NoSlipLaplacian(x)).norm();
    if (x[1] < dx && x[0] > 0.25 && x[0] < 0.75) e[0] = std::max(e[0], el), e[2] = std::max(e[2], std::abs(div[i]));
    if (std::abs(x[0] - 0.5) < 0.2 && std::abs(x[1] - 0.5) < 0.2) e[1] = std::max(e[1], el);
  }
  MPI_Allreduce(MPI_IN_PLACE, e, 3, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  PetscPrintf(PETSC_COMM_WORLD, "[%s%s%s] dx %.4f: viscous Laplacian error first row %.3e, interior %.3e; divergence first row %.3e\n", mirrorOptions,
              fitLaplacian ? " fit Laplacian" : "", balance ? " balance" : "", dx, e[0], e[1], e[2]);
  return {e[0], e[1], e[2]};
}

} // namespace

// Next to a no-slip wall the odd mirror u_d = -u(x_m) sets the extended field's wall-normal
// curvature to zero, and eq. 13 is not exact for quadratics on the first row's stencil (the wall
// particles sit half a spacing from it, staggered): the first row's viscous Laplacian misses a fixed
// share of u_yy at every spacing (0.24 against |u_yy| = 0.75 here; 0.088 of it with the exact field in
// the dummies, eq. 13's own). The interior is second order, the fit divergence first order in the
// first row. With both curvatures in the mirror and the fit's Laplacian the first row converges.
TEST(WallMirror, NoSlipOperatorsNearTheWall)
{
  const NearWallErrors a = NoSlipOperatorErrors(0.05), b = NoSlipOperatorErrors(0.025), c = NoSlipOperatorErrors(0.0125);
  EXPECT_GT(std::log2(b.lapInterior / c.lapInterior), 1.9);
  EXPECT_GT(std::log2(b.divFirstRow / c.divFirstRow), 0.85);
  EXPECT_NEAR(c.lapFirstRow / a.lapFirstRow, 1.0, 0.05) << "the first row's error is a fixed share of u_yy";
  EXPECT_GT(c.lapFirstRow, 0.2 * 12 * Pw(0.5, 0)) << "against |u_yy| = 12 P(x) at the wall";
  const char *curved = "-dummy_tangential_curvature -dummy_normal_curvature";
  const NearWallErrors d = NoSlipOperatorErrors(0.05, curved, true), e = NoSlipOperatorErrors(0.025, curved, true), f = NoSlipOperatorErrors(0.0125, curved, true);
  EXPECT_GT(std::log2(d.lapFirstRow / e.lapFirstRow), 0.9);
  EXPECT_GT(std::log2(e.lapFirstRow / f.lapFirstRow), 0.9);
  EXPECT_LT(f.lapFirstRow, 0.1 * c.lapFirstRow);
  EXPECT_GT(std::log2(e.divFirstRow / f.divFirstRow), 1.8) << "the normal curvature makes the divergence second order";
}

// The tangential curvature from the wall's momentum balance (nu u_t,nn = dp/dt, the pressure's
// gradient read at the mirror point) instead of the fit: with the normal curvature and the fit's
// Laplacian the first row converges at first order as with the fit's curvature (and 3 % below it
// here, where the fit resolves the layer; the balance does not need it to).
TEST(WallMirror, PressureBalanceCurvatureNearTheWall)
{
  const char *fitted   = "-dummy_tangential_curvature -dummy_normal_curvature";
  const char *balanced = "-dummy_tangential_curvature -dummy_tangential_curvature_source pressure -dummy_tangential_curvature_corner 0 -dummy_normal_curvature";
  const NearWallErrors a = NoSlipOperatorErrors(0.05, balanced, true, true), b = NoSlipOperatorErrors(0.025, balanced, true, true),
                       c = NoSlipOperatorErrors(0.0125, balanced, true, true), f = NoSlipOperatorErrors(0.0125, fitted, true);
  EXPECT_GT(std::log2(a.lapFirstRow / b.lapFirstRow), 0.9);
  EXPECT_GT(std::log2(b.lapFirstRow / c.lapFirstRow), 0.9);
  EXPECT_LT(c.lapFirstRow, f.lapFirstRow);
  EXPECT_GT(std::log2(b.divFirstRow / c.divFirstRow), 1.8);
}
