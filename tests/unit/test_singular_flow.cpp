// The cavity's singular corner flow (Taylor's scraper) is a Stokes solution that meets both walls:
// checked by central differences against the equations themselves, away from the corner.
#include <gfdmix/scenes/cavity.hpp>
#include <gtest/gtest.h>

using namespace gfdmix;

namespace {

SingularFlow<2> At(const CavityScene &s, double x, double y)
{
  SingularFlow<2> f;
  EXPECT_TRUE(s.singularFlow(Point<2>(x, y), &f));
  return f;
}

CavityScene MakeScene(const char *re)
{
  EXPECT_EQ(PetscOptionsClear(nullptr), 0);
  EXPECT_EQ(PetscOptionsSetValue(nullptr, "-re", re), 0);
  CavityScene s;
  EXPECT_EQ(s.setFromOptions(PETSC_COMM_WORLD), 0);
  return s;
}

} // namespace

// div u = 0 and nu lap u = grad p at points near both lid ends, to the O(e^2) of the differences.
TEST(SingularFlow, IsAStokesSolution)
{
  const CavityScene s  = MakeScene("100");
  const double      nu = 0.01, e = 1e-4;
  for (const auto &pt : {Point<2>(0.05, 0.97), Point<2>(0.02, 0.9), Point<2>(0.2, 0.95), Point<2>(0.97, 0.93), Point<2>(0.8, 0.99), Point<2>(0.9, 0.7)}) {
    const double x = pt[0], y = pt[1];
    const auto   c = At(s, x, y), xp = At(s, x + e, y), xm = At(s, x - e, y), yp = At(s, x, y + e), ym = At(s, x, y - e);
    const double div = (xp.u[0] - xm.u[0] + yp.u[1] - ym.u[1]) / (2 * e);
    const double r   = (pt - c.corner).norm();
    EXPECT_NEAR(div, 0, 1e-6 / r) << x << " " << y;
    for (int d = 0; d < 2; ++d) {
      const double lap  = (xp.u[d] + xm.u[d] + yp.u[d] + ym.u[d] - 4 * c.u[d]) / (e * e);
      const double grad = d == 0 ? (xp.p - xm.p) / (2 * e) : (yp.p - ym.p) / (2 * e);
      EXPECT_NEAR(nu * lap, grad, 1e-4 * std::abs(grad) + 1e-5) << "component " << d << " at " << x << " " << y;
    }
  }
}

// The lid (y = 1) moves at +1 and the side walls are at rest, at any distance from the corner.
TEST(SingularFlow, MeetsTheWallVelocities)
{
  const CavityScene s = MakeScene("1000");
  for (double t : {0.01, 0.1, 0.3}) {
    EXPECT_NEAR(At(s, t, 1).u[0], 1, 1e-12);
    EXPECT_NEAR(At(s, 1 - t, 1).u[0], 1, 1e-12);
    EXPECT_NEAR(At(s, t, 1).u[1], 0, 1e-12);
    for (double x : {0.0, 1.0}) {
      EXPECT_NEAR(At(s, x, 1 - t).u[0], 0, 1e-12);
      EXPECT_NEAR(At(s, x, 1 - t).u[1], 0, 1e-12);
    }
  }
}
