// The ramped lid (-lid_profile ramped): zero at the corners, the uniform lid's speed beyond the
// ramp, and C2 where the ramp meets it, so that the flow it drives is smooth. Checked by one-sided
// differences against those properties; the smoothstep's symmetry S(t) + S(1 - t) = 1 gives the
// ramp's midpoint value 1/2.
#include <gfdmix/scenes/cavity.hpp>
#include <gtest/gtest.h>

using namespace gfdmix;

namespace {

CavityScene Ramped(const char *width)
{
  EXPECT_EQ(PetscOptionsClear(nullptr), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, (std::string("-lid_profile ramped -lid_ramp ") + width).c_str()), 0);
  CavityScene s;
  EXPECT_EQ(s.setFromOptions(PETSC_COMM_WORLD), 0);
  return s;
}

// First and second one-sided differences of the lid speed at x, from the left (side -1) or right (+1).
void Slopes(const CavityScene &s, double x, int side, double e, double *d1, double *d2)
{
  const double f0 = s.lidSpeed(x), f1 = s.lidSpeed(x + side * e), f2 = s.lidSpeed(x + 2 * side * e);
  *d1 = side * (f1 - f0) / e;
  *d2 = (f2 - 2 * f1 + f0) / (e * e);
}

} // namespace

TEST(LidProfile, RampedLidIsSmoothAndUniformBeyondItsRamps)
{
  const double      w = 0.1, e = 1e-5;
  const CavityScene s = Ramped("0.1");
  EXPECT_EQ(s.lidSpeed(0.0), 0.0);
  EXPECT_EQ(s.lidSpeed(1.0), 0.0);
  EXPECT_NEAR(s.lidSpeed(0.5 * w), 0.5, 1e-15);
  EXPECT_NEAR(s.lidSpeed(1 - 0.5 * w), 0.5, 1e-15);
  for (double x : {0.1, 0.2, 0.5, 0.8, 0.9}) EXPECT_NEAR(s.lidSpeed(x), 1.0, 1e-13) << x;
  for (double t : {0.1, 0.3, 0.7}) {
    EXPECT_NEAR(s.lidSpeed(t * w) + s.lidSpeed((1 - t) * w), 1.0, 1e-14) << t;
    EXPECT_NEAR(s.lidSpeed(t * w), s.lidSpeed(1 - t * w), 1e-14) << t;
  }
  // A one-sided second difference is off by e times the third derivative; the smoothstep's is at
  // most 60 / w^3, at the ramp's ends, against a largest curvature of 10 / (sqrt(3) w^2) inside it.
  const double tol2 = 1.5 * 60 * e / (w * w * w);
  EXPECT_LT(tol2, 1e-2 * 10 / (std::sqrt(3.0) * w * w));
  double       d1, d2;
  for (double x : {0.0, 1.0}) { // the corners: at rest, with zero slope and curvature
    Slopes(s, x, x == 0 ? 1 : -1, e, &d1, &d2);
    EXPECT_NEAR(d1, 0, 1e-6) << x;
    EXPECT_NEAR(d2, 0, tol2) << x;
  }
  for (double x : {w, 1 - w}) { // the ramp meets the uniform part with zero slope and curvature
    for (int side : {-1, 1}) {
      Slopes(s, x, side, e, &d1, &d2);
      EXPECT_NEAR(d1, 0, 1e-6) << x << " " << side;
      EXPECT_NEAR(d2, 0, tol2) << x << " " << side;
    }
  }
  Slopes(s, 0.5 * w, 1, e, &d1, &d2); // the steepest point: S'(1/2) = 15/8 per ramp width
  EXPECT_NEAR(d1, 15.0 / 8 / w, 1e-3);
}
