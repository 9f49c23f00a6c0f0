// The graded cavity cloud (-refine_levels, -refine_radius): the levels tile the cavity without gaps
// or duplicates, every particle's stencil uses its own smoothing length, and the operators keep the
// polynomial exactness of a uniform cloud across the level interfaces; the wall mirror fits each
// dummy with its own h. 1 and 2 ranks.
#include "test_cavity_cloud.hpp"
#include <gfdmix/gfd/operators.hpp>
#include <gfdmix/solver/wall_mirror.hpp>
#include <gtest/gtest.h>

using namespace gfdmix;

namespace {

const char *kGraded = "-dx 0.05 -refine_levels 2 -refine_radius 0.2";

double Quadratic(const Point<2> &x) { return 1 + 0.7 * x[0] - 0.4 * x[1] + 0.3 * x[0] * x[0] - 0.5 * x[0] * x[1] + 0.2 * x[1] * x[1]; }
Point<2> QuadraticGradient(const Point<2> &x) { return Point<2>(0.7 + 0.6 * x[0] - 0.5 * x[1], -0.4 - 0.5 * x[0] + 0.4 * x[1]); }
constexpr double kQuadraticLaplacian = 2 * 0.3 + 2 * 0.2;

PetscErrorCode BuildGraded(test::CavityCloud &c, WallMirror<2> *mirror = nullptr, const char *opts = kGraded)
{
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsClear(nullptr));
  PetscCall(PetscOptionsInsertString(nullptr, opts));
  if (mirror) {
    PetscCall(mirror->setFromOptions(PETSC_COMM_WORLD));
    PetscCall(c.build(PETSC_COMM_WORLD, [&](ParticleSet<2> &ps) { return mirror->registerFields(ps); }));
  } else PetscCall(c.build(PETSC_COMM_WORLD));
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

// Level l has spacing dx/2^l on the squares of half-width R/2^(l-1) around the two lid ends, so
// level 0 covers 1 - 2 R^2, level 1 covers 2 (R^2 - R^2/4) and level 2 covers 2 R^2/4.
TEST(GradedCloud, LevelsTileTheCavity)
{
  test::CavityCloud c;
  ASSERT_EQ(BuildGraded(c), 0);
  const double *h = c.hField();
  ASSERT_NE(h, nullptr) << "-refine_levels registers the smoothing_length field";
  const double dx = 0.05, R = 0.2, hMax = c.scene.smoothingLength();
  double       loc[2] = {0, 0}, glob[2], closest = 1, closestAll;
  for (PetscInt i = 0; i < c.ps.numOwned(); ++i) {
    for (PetscInt k = c.nl.offset[i]; k < c.nl.offset[i + 1]; ++k) closest = std::min(closest, (c.ps.x[i] - c.ps.x[c.nl.index[k]]).norm());
    if (!isFluid(c.ps.kind[i])) continue;
    loc[0] += 1;
    loc[1] += std::pow(dx * h[i] / hMax, 2);
  }
  MPI_Allreduce(loc, glob, 2, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  MPI_Allreduce(&closest, &closestAll, 1, MPI_DOUBLE, MPI_MIN, PETSC_COMM_WORLD);
  const double expected = (1 - 2 * R * R) / (dx * dx) + 2 * (R * R - R * R / 4) / std::pow(dx / 2, 2) + 2 * (R * R / 4) / std::pow(dx / 4, 2);
  EXPECT_NEAR(glob[0], expected, 1e-9) << "fluid particles";
  EXPECT_NEAR(glob[1], 1.0, 1e-12) << "their cells tile the unit cavity";
  EXPECT_GT(closestAll, 0.5 * dx / 4) << "no two particles closer than half the finest spacing (no duplicates at level edges)";
}

// -refine_region lid: one level in the band 1 - R <= y <= 1 below the whole lid.
TEST(GradedCloud, BandBelowTheLidTilesTheCavity)
{
  test::CavityCloud c;
  ASSERT_EQ(BuildGraded(c, nullptr, "-dx 0.05 -refine_levels 1 -refine_radius 0.2 -refine_region lid"), 0);
  const double dx = 0.05, R = 0.2, hMax = c.scene.smoothingLength();
  double       loc[3] = {0, 0, 0}, glob[3];
  for (PetscInt i = 0; i < c.ps.numOwned(); ++i) {
    if (!isFluid(c.ps.kind[i])) continue;
    const bool fine = c.hField()[i] < hMax;
    loc[0] += 1;
    loc[1] += std::pow(dx * c.hField()[i] / hMax, 2);
    if (fine != (c.ps.x[i][1] > 1 - R)) loc[2] += 1; // fine exactly inside the band
  }
  MPI_Allreduce(loc, glob, 3, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  EXPECT_NEAR(glob[0], (1 - R) / (dx * dx) + R / std::pow(dx / 2, 2), 1e-9);
  EXPECT_NEAR(glob[1], 1.0, 1e-12);
  EXPECT_EQ(glob[2], 0) << "particles of the wrong level";
}

// Polynomial reproduction does not need a uniform cloud: the renormalised gradient (eq. 9) is
// exact for linear fields and the least-squares fit for quadratics, on every particle, with each
// stencil scaled by its own h across the 2:1 level interfaces.
void CheckOperatorsExactAcrossLevels(const char *opts)
{
  test::CavityCloud c;
  ASSERT_EQ(BuildGraded(c, nullptr, opts), 0);
  ASSERT_EQ(BuildStencils(c.ps, c.nl, c.scene.smoothingLength(), &c.st, 1, true, c.hField()), 0);
  const PetscInt      n = c.ps.numOwned(), nt = c.ps.numTotal();
  std::vector<double> lin(nt), quad(nt), g(2 * n), lap(n);
  for (PetscInt i = 0; i < nt; ++i) {
    lin[i]  = 1.3 + 0.7 * c.ps.x[i][0] - 0.9 * c.ps.x[i][1];
    quad[i] = Quadratic(c.ps.x[i]);
  }
  GfdOperators<2> op(c.ps, c.st);
  op.gradient(lin.data(), g.data());
  double linErr = 0, fitGradErr = 0, fitLapErr = 0;
  for (PetscInt i = 0; i < n; ++i) {
    if (!isFluid(c.ps.kind[i])) continue;
    linErr = std::max({linErr, std::abs(g[2 * i] - 0.7), std::abs(g[2 * i + 1] + 0.9)});
  }
  // The paper's Laplacian (eq. 13) is exact for quadratics on a symmetric stencil only; printed for
  // the record (docs/cavity_results.md, "A graded cloud"), as it is what the PPE and, by default,
  // the viscous term use.
  op.laplacian(quad.data(), 1, lap.data());
  double eq13 = 0, eq13All;
  for (PetscInt i = 0; i < n; ++i)
    if (isFluid(c.ps.kind[i])) eq13 = std::max(eq13, std::abs(lap[i] - kQuadraticLaplacian));
  MPI_Allreduce(&eq13, &eq13All, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  PetscPrintf(PETSC_COMM_WORLD, "eq. 13 Laplacian of a quadratic (exact value %g): max error %.3f over the fluid particles\n", kQuadraticLaplacian, eq13All);
  c.st.gradientFromFit = c.st.laplacianFromFit = true;
  op.gradient(quad.data(), g.data());
  op.laplacian(quad.data(), 1, lap.data());
  for (PetscInt i = 0; i < n; ++i) {
    if (!isFluid(c.ps.kind[i])) continue;
    const Point<2> e = QuadraticGradient(c.ps.x[i]);
    fitGradErr       = std::max({fitGradErr, std::abs(g[2 * i] - e[0]), std::abs(g[2 * i + 1] - e[1])});
    fitLapErr        = std::max(fitLapErr, std::abs(lap[i] - kQuadraticLaplacian));
  }
  double loc[3] = {linErr, fitGradErr, fitLapErr}, glob[3];
  MPI_Allreduce(loc, glob, 3, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  PetscPrintf(PETSC_COMM_WORLD, "graded cloud, fluid particles: eq. 9 gradient of a linear field %.2e; fit gradient / Laplacian of a quadratic %.2e / %.2e\n", glob[0], glob[1], glob[2]);
  EXPECT_LT(glob[0], 1e-10);
  EXPECT_LT(glob[1], 1e-9);
  EXPECT_LT(glob[2], 1e-9); // round-off grows as 1/h^2, h down to dx/4
}

TEST(GradedCloud, OperatorsAreExactAcrossLevels) { CheckOperatorsExactAcrossLevels(kGraded); }
// -refine_h_ramp: h varies inside a level, between its own and its parent's.
TEST(GradedCloud, OperatorsAreExactWithARampedH) { CheckOperatorsExactAcrossLevels("-dx 0.05 -refine_levels 2 -refine_radius 0.2 -refine_h_ramp 2"); }

// A dummy's mirrored value is 2 u_w - u(x_m), with u(x_m) a linear MLS fit: exact for a linear
// field whatever the dummy's level, provided each fit uses the dummy's own support.
void CheckMirrorFitExact(const char *opts)
{
  test::CavityCloud c;
  WallMirror<2>     mirror;
  ASSERT_EQ(BuildGraded(c, &mirror, opts), 0);
  const int vel = c.ps.fieldIndex("velocity");
  ASSERT_EQ(mirror.setUp(PETSC_COMM_WORLD, c.scene, c.ps, vel, c.scene.smoothingLength(), c.hField()), 0);
  auto f = [](const Point<2> &x) { return Point<2>(0.3 + 1.1 * x[0] - 0.6 * x[1], -0.2 + 0.4 * x[0] + 0.9 * x[1]); };
  std::vector<double> u(2 * c.ps.numTotal());
  for (PetscInt i = 0; i < c.ps.numTotal(); ++i)
    for (int d = 0; d < 2; ++d) u[2 * i + d] = f(c.ps.x[i])[d];
  ASSERT_EQ(mirror.apply(c.ps, c.halo, u.data(), true), 0); // homogeneous: u_d = -u(x_m)
  double err = 0, errAll;
  long   fine = 0, fineAll;
  for (PetscInt i = 0; i < c.ps.numOwned(); ++i) {
    if (c.ps.kind[i] != static_cast<int>(Kind::Dummy)) continue;
    Point<2> xm;
    ASSERT_TRUE(c.scene.mirrorPoint(c.ps.x[i], &xm));
    const Point<2> e = -f(xm);
    err = std::max({err, std::abs(u[2 * i] - e[0]), std::abs(u[2 * i + 1] - e[1])});
    if (c.hField()[i] < c.scene.smoothingLength()) ++fine;
  }
  MPI_Allreduce(&err, &errAll, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  MPI_Allreduce(&fine, &fineAll, 1, MPI_LONG, MPI_SUM, PETSC_COMM_WORLD);
  PetscPrintf(PETSC_COMM_WORLD, "mirror fit of a linear field at %ld refined dummies (and the rest): max error %.2e\n", fineAll, errAll);
  EXPECT_GT(fineAll, 0);
  EXPECT_LT(errAll, 1e-11);
}

TEST(GradedCloud, MirrorFitIsExactForLinearFields) { CheckMirrorFitExact(kGraded); }

// The stretched cloud (-stretch a): the same cloud mapped smoothly, with h the geometric mean of
// the local spacings and anisotropic stencils along the walls.
const char *kStretched = "-dx 0.05 -stretch 0.3";

// X maps the walls onto themselves and sum_i dx X'((i + 1/2) dx) = 1 exactly (the cosines of a
// full period sum to 0), so the cells h^2 / h_factor^2 tile the unit square to round-off.
TEST(StretchedCloud, CellsTileTheCavity)
{
  test::CavityCloud c;
  ASSERT_EQ(BuildGraded(c, nullptr, kStretched), 0);
  const double *h = c.hField();
  ASSERT_NE(h, nullptr) << "-stretch registers the smoothing_length field";
  const double hNominal = c.scene.nominalSmoothingLength(), dx = 0.05;
  double       loc[4] = {0, 0, 1, 0}, glob[4];
  for (PetscInt i = 0; i < c.ps.numOwned(); ++i) {
    const Point<2> &x = c.ps.x[i];
    if (isFluid(c.ps.kind[i])) {
      loc[0] += 1;
      loc[1] += std::pow(dx * h[i] / hNominal, 2);
      loc[2] = std::min({loc[2], x[0], x[1], 1 - x[0], 1 - x[1]});
    } else if (c.ps.kind[i] == static_cast<int>(Kind::Wall)) {
      loc[3] = std::max(loc[3], std::min({std::abs(x[0]), std::abs(x[1]), std::abs(1 - x[0]), std::abs(1 - x[1])}));
    }
  }
  MPI_Allreduce(loc, glob, 2, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
  MPI_Allreduce(&loc[2], &glob[2], 1, MPI_DOUBLE, MPI_MIN, PETSC_COMM_WORLD);
  MPI_Allreduce(&loc[3], &glob[3], 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  EXPECT_EQ(glob[0], 400) << "the 20 x 20 fluid particles";
  EXPECT_NEAR(glob[1], 1.0, 1e-12) << "their cells tile the unit cavity";
  EXPECT_NEAR(glob[2], 0.5 * dx * (1 - 0.3), 1e-3 * dx) << "first row (1 - a) dx / 2 from the walls";
  EXPECT_LT(glob[3], 1e-14) << "wall particles on the wall lines";
}

TEST(StretchedCloud, OperatorsAreExact) { CheckOperatorsExactAcrossLevels(kStretched); }
TEST(StretchedCloud, MirrorFitIsExactForLinearFields) { CheckMirrorFitExact(kStretched); }

// The lid's prescribed velocity belongs to where the lid particle is, not to its lattice node:
// the regularised lid 16 x^2 (1 - x)^2 at the stretched position.
TEST(StretchedCloud, LidVelocityAtTheStretchedPosition)
{
  test::CavityCloud c;
  ASSERT_EQ(BuildGraded(c, nullptr, "-dx 0.05 -stretch 0.3 -lid_profile regularised"), 0);
  const double *u   = c.ps.data(c.ps.fieldIndex("velocity"));
  double        err = 0, errAll;
  long          lid = 0, lidAll;
  for (PetscInt i = 0; i < c.ps.numOwned(); ++i) {
    const Point<2> &x = c.ps.x[i];
    if (c.ps.kind[i] != static_cast<int>(Kind::Wall) || std::abs(x[1] - 1) > 1e-12 || x[0] <= 0 || x[0] >= 1) continue;
    err = std::max(err, std::abs(u[2 * i] - 16 * x[0] * x[0] * (1 - x[0]) * (1 - x[0])));
    ++lid;
  }
  MPI_Allreduce(&err, &errAll, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  MPI_Allreduce(&lid, &lidAll, 1, MPI_LONG, MPI_SUM, PETSC_COMM_WORLD);
  EXPECT_EQ(lidAll, 19) << "the lid's interior wall particles";
  EXPECT_LT(errAll, 1e-14);
}
