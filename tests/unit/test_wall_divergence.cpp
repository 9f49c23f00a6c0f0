// How accurately the projection's divergence (the quadratic-fit gradient) reads an exact solenoidal
// field next to the walls, with dummies mirrored as in a run and with dummies holding the exact
// field. The field is the regularised cavity's stream function psi = 16 x^2 (1-x)^2 y^2 (y-1): it
// meets the no-slip walls and the lid u = 16 x^2 (1-x)^2 (-lid_profile regularised) exactly.
//
// Measured: with exact dummies the first fluid row is second order; with mirrored dummies it is
// first order. Most of it is the odd reflection of the wall-normal velocity, which drops its
// curvature d2 u_n / dn2 = -d/dt (d u_t / dn), the along-wall change of the wall shear: an even
// reflection carrying the wall's d u_n / dn (a throw-away change) cut it from 0.31 to 0.077 at
// dx = 0.05, and to 0.013 with the quadratic fit at the mirror points. Keeping the odd reflection
// and adding that curvature (-dummy_normal_curvature) makes the row second order. The error sits
// in the first row only (docs/walls.md).
//
// Then one whole projection of the same field: the default wall rows disturb it at every spacing,
// the increment source with the curvature (-ppe_wall_rhs increment -dummy_normal_curvature) keeps
// it to second order.
#include "test_cavity_cloud.hpp"
#include <gfdmix/app/simulation.hpp>
#include <gfdmix/gfd/operators.hpp>
#include <gfdmix/solver/wall_mirror.hpp>
#include <gtest/gtest.h>

using namespace gfdmix;

namespace {

Point<2> Field(const Point<2> &p)
{
  const double x = p[0], y = p[1], f = x * x * (1 - x) * (1 - x), fp = 2 * x * (1 - x) * (1 - 2 * x);
  const double h = y * y * (y - 1), hp = 3 * y * y - 2 * y;
  return Point<2>(16 * f * hp, -16 * fp * h);
}

struct RowErrors {
  double first = 0, interior = 0; // max |div| in the first fluid row, and 3 dx or more from every wall
};

RowErrors Measure(double dx, bool mirrored, const char *extra = "")
{
  const std::string opts = "-lid_profile regularised -dx " + std::to_string(dx) + " " + extra;
  EXPECT_EQ(PetscOptionsClear(nullptr), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, opts.c_str()), 0);
  test::CavityCloud c;
  WallMirror<2>     mirror;
  EXPECT_EQ(mirror.setFromOptions(PETSC_COMM_WORLD), 0);
  EXPECT_EQ(c.build(PETSC_COMM_WORLD, [&](ParticleSet<2> &ps) { return mirror.registerFields(ps); }), 0);
  ParticleSet<2> &ps = c.ps;
  EXPECT_EQ(BuildStencils(ps, c.nl, c.scene.smoothingLength(), &c.st, 1, true), 0);
  c.st.gradientFromFit = true; // the default projection gradient
  const int vel        = ps.fieldIndex("velocity");
  EXPECT_EQ(mirror.setUp(PETSC_COMM_WORLD, c.scene, ps, vel, c.scene.smoothingLength()), 0);
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    if (mirrored && ps.kind[i] == static_cast<int>(Kind::Dummy)) continue;
    const Point<2> f = Field(ps.x[i]);
    for (int d = 0; d < 2; ++d) ps.data(vel)[2 * i + d] = f[d];
  }
  EXPECT_EQ(c.halo.refreshReals(ps.data(vel), 2), 0);
  if (mirrored) {
    EXPECT_EQ(mirror.apply(ps, c.halo, ps.data(vel), false), 0);
  }
  std::vector<double> div(ps.numOwned());
  GfdOperators<2>(ps, c.st).divergence(ps.data(vel), div.data());
  RowErrors loc, all;
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    if (ps.kind[i] != static_cast<int>(Kind::Fluid)) continue;
    const Point<2> &x = ps.x[i];
    const double    r = std::min({x[0], x[1], 1 - x[0], 1 - x[1]});
    if (r < dx) loc.first = std::max(loc.first, std::abs(div[i]));
    if (r > 3 * dx) loc.interior = std::max(loc.interior, std::abs(div[i]));
  }
  EXPECT_EQ(MPI_Allreduce(&loc, &all, 2, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD), MPI_SUCCESS);
  PetscPrintf(PETSC_COMM_WORLD, "dx = %g, %s dummies %s: max |div| first row %.3e, interior %.3e\n", dx, mirrored ? "mirrored" : "exact", extra, all.first, all.interior);
  return all;
}

} // namespace

TEST(WallDivergence, ExactDummiesGiveASecondOrderFirstRow)
{
  const RowErrors a = Measure(0.05, false), b = Measure(0.025, false), c = Measure(0.0125, false);
  EXPECT_GT(a.first / b.first, 3.0); // measured 3.3
  EXPECT_GT(b.first / c.first, 3.0); // measured 3.7
  EXPECT_LT(c.first, 2e-3);
  EXPECT_LT(c.interior, 1e-4);
}

TEST(WallDivergence, MirroredDummiesGiveAFirstOrderFirstRow)
{
  const RowErrors a = Measure(0.05, true), b = Measure(0.025, true), c = Measure(0.0125, true);
  // First order: the error halves with dx (measured 0.31, 0.165, 0.085) ...
  EXPECT_NEAR(a.first / b.first, 2.0, 0.3);
  EXPECT_NEAR(b.first / c.first, 2.0, 0.3);
  // ... and the interior is untouched by the dummies (the same numbers as with exact dummies).
  EXPECT_LT(c.interior, 1e-4);
}

TEST(WallDivergence, NormalCurvatureGivesASecondOrderFirstRow)
{
  // -dummy_normal_curvature adds d2u_n/dn2 = -d/dt (du_t/dn) from the quadratic mirror fit:
  // measured 4.7e-2, 1.2e-2, 3.4e-3 on the lattice and 7.7e-2, 2.0e-2 on a jittered cloud.
  const char     *opt = "-dummy_normal_curvature";
  const RowErrors a = Measure(0.05, true, opt), b = Measure(0.025, true, opt), c = Measure(0.0125, true, opt);
  EXPECT_GT(a.first / b.first, 3.0);
  EXPECT_GT(b.first / c.first, 3.0);
  EXPECT_LT(c.first, 5e-3);
  const RowErrors ja = Measure(0.05, true, "-dummy_normal_curvature -jitter 0.3"), jb = Measure(0.025, true, "-dummy_normal_curvature -jitter 0.3");
  EXPECT_GT(ja.first / jb.first, 3.0);
}

// The regularised scene itself: lid particles (and the dummies above them) at 16 x^2 (1 - x)^2,
// every other wall at rest, and no singular corner flow to subtract.
TEST(RegularisedLid, WallVelocitiesAndNoSingularFlow)
{
  EXPECT_EQ(PetscOptionsClear(nullptr), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, "-lid_profile regularised -dx 0.05"), 0);
  test::CavityCloud c;
  EXPECT_EQ(c.build(PETSC_COMM_WORLD), 0);
  const int vel = c.ps.fieldIndex("velocity");
  double    err = 0, top = 0;
  for (PetscInt i = 0; i < c.ps.numOwned(); ++i) {
    if (c.ps.kind[i] == static_cast<int>(Kind::Fluid)) continue;
    const double x = c.ps.x[i][0], y = c.ps.x[i][1];
    const double expected = (y >= 1 - 1e-12 && x > 0 && x < 1) ? 16 * x * x * (1 - x) * (1 - x) : 0.0;
    err = std::max({err, std::abs(c.ps.data(vel)[2 * i] - expected), std::abs(c.ps.data(vel)[2 * i + 1])});
    top = std::max(top, c.ps.data(vel)[2 * i]);
  }
  double all[2], loc[2] = {err, top};
  EXPECT_EQ(MPI_Allreduce(loc, all, 2, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD), MPI_SUCCESS);
  EXPECT_LT(all[0], 1e-14);
  EXPECT_NEAR(all[1], 1.0, 1e-14); // the lid centre x = 0.5 is a wall particle at dx = 0.05
  SingularFlow<2> sf;
  EXPECT_FALSE(c.scene.singularFlow(Point<2>(0.1, 0.9), &sf));
}

// One projection of the same exact field (u* = u, dt = 0.2 dx): how much the projection changes a
// field that is solenoidal and meets every wall condition. Measured max |P u - u| over the fluid.
namespace {

struct Change {
  double first = 0, interior = 0; // max over the first fluid row, and 3 dx or more from every wall
};

Change ProjectionChange(double dx, const char *extra)
{
  const std::string opts = "-scene cavity -re 100 -lid_profile regularised -ppe_ksp_rtol 1e-12 -ppe_pc_type gamg -output_dir test_wall_divergence_output -dx " + std::to_string(dx) + " " + extra;
  EXPECT_EQ(PetscOptionsClear(nullptr), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, opts.c_str()), 0);
  Simulation<2> sim;
  EXPECT_EQ(sim.setUp(PETSC_COMM_WORLD), 0);
  std::vector<double> ch;
  EXPECT_EQ(sim.projectionChange(Field, 0.2 * dx, &ch), 0);
  EXPECT_EQ(sim.destroy(), 0);
  Change loc, all;
  for (size_t k = 0; k < ch.size(); k += 3) {
    const double r = std::min({ch[k], ch[k + 1], 1 - ch[k], 1 - ch[k + 1]});
    if (r < dx) loc.first = std::max(loc.first, ch[k + 2]);
    if (r > 3 * dx) loc.interior = std::max(loc.interior, ch[k + 2]);
  }
  EXPECT_EQ(MPI_Allreduce(&loc, &all, 2, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD), MPI_SUCCESS);
  PetscPrintf(PETSC_COMM_WORLD, "dx = %g %s: max |P u - u| first row %.3e, interior %.3e\n", dx, extra, all.first, all.interior);
  return all;
}

} // namespace

// Measured (1 rank; 2 ranks agree): max |P u - u| at dx = 0.05, 0.025, 0.0125
//   default (wall rows' source: fluid-neighbour divergence of u*): 2.07e-2, 1.70e-2, 1.08e-2
//   -ppe_wall_rhs increment:                                        6.43e-3, 2.02e-3, 5.75e-4
//   -ppe_wall_rhs increment -dummy_normal_curvature:                8.58e-4, 1.48e-4, 2.26e-5
// The default's wall rows ask the one-sided divergence of u itself to vanish, which no flow does:
// the change hardly falls with dx. Asking it of the predictor's change only leaves the first
// row's truncation error of the odd mirror (order 1.7 here), and the curvature removes that.
TEST(ProjectionOfASolenoidalField, DefaultWallRowsDisturbItAtEverySpacing)
{
  const Change a = ProjectionChange(0.05, ""), b = ProjectionChange(0.025, "");
  EXPECT_GT(b.first, 0.5 * a.first); // less than first order
  EXPECT_GT(b.interior, 1e-2);       // and felt in the interior
}

TEST(ProjectionOfASolenoidalField, IncrementWallRowsWithCurvatureKeepItToSecondOrder)
{
  const char  *opt = "-ppe_wall_rhs increment -dummy_normal_curvature";
  const Change a = ProjectionChange(0.05, opt), b = ProjectionChange(0.025, opt), c = ProjectionChange(0.0125, opt);
  EXPECT_GT(a.first / b.first, 4.0);
  EXPECT_GT(b.first / c.first, 4.0);
  EXPECT_LT(c.first, 5e-5);
  EXPECT_LT(c.interior, 5e-5);
}

TEST(ProjectionOfASolenoidalField, IncrementWallRowsAloneConvergeBelowSecondOrder)
{
  const Change a = ProjectionChange(0.05, "-ppe_wall_rhs increment"), b = ProjectionChange(0.025, "-ppe_wall_rhs increment");
  EXPECT_GT(a.first / b.first, 2.5);
  EXPECT_LT(a.first / b.first, 4.0);
}
