// Mirrored dummy velocities u_d = 2 u_w - u(x_m) (solver/wall_mirror): with the quadratic MLS fit
// at the mirror point, a quadratic velocity field gives every dummy its exact mirrored value, on the
// cavity's initial lattice and on a jittered cloud, corners included. The linear fit misses the
// curvature by O(h^2 u''), which is what biases the viscous term in a wall boundary layer.
#include "test_cavity_cloud.hpp"
#include <gfdmix/solver/wall_mirror.hpp>
#include <gtest/gtest.h>

using namespace gfdmix;

namespace {

// Two different quadratics, one per velocity component, O(1) over the unit cavity.
Point<2> Field(const Point<2> &x)
{
  return Point<2>(0.3 + 0.5 * x[0] - 0.7 * x[1] + 1.1 * x[0] * x[0] - 0.6 * x[0] * x[1] + 2.3 * x[1] * x[1],
                  -0.2 + 0.4 * x[0] + 0.9 * x[1] - 1.7 * x[0] * x[0] + 0.8 * x[0] * x[1] - 0.5 * x[1] * x[1]);
}

// Largest |u_d - (2 u_w - u(x_m))| over all dummies, with u(x_m) from the field itself.
double MirrorError(const char *options)
{
  EXPECT_EQ(PetscOptionsClear(nullptr), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, options), 0);
  test::CavityCloud c;
  WallMirror<2>     mirror;
  EXPECT_EQ(mirror.setFromOptions(PETSC_COMM_WORLD), 0);
  EXPECT_EQ(c.build(PETSC_COMM_WORLD, [&](ParticleSet<2> &ps) { return mirror.registerFields(ps); }), 0);
  ParticleSet<2> &ps  = c.ps;
  const int       vel = ps.fieldIndex("velocity");
  EXPECT_EQ(mirror.setUp(PETSC_COMM_WORLD, c.scene, ps, vel, c.scene.smoothingLength()), 0);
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
