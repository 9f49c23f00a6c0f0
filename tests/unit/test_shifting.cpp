// Xu shifting next to walls, on the cavity's initial layout (fluid at (i + 1/2) dx, wall particles
// on the boundary lines, two dummy layers): a regular layout must not be shifted. With mirror
// images (-shift_mirror) the shift vanishes everywhere, corners included; with the wall and dummy
// particles acting directly, the first fluid row is pushed off every wall (the bias that mirror
// images remove; docs/walls.md). h = 1.1 dx keeps lattice neighbours off the support radius,
// where Xu's sum (no smooth cut-off) would count them or not by round-off.
#include "test_cavity_cloud.hpp"
#include <gfdmix/solver/shifting.hpp>
#include <gtest/gtest.h>

using namespace gfdmix;

namespace {

struct ShiftResult {
  double maxInterior = 0, maxNearWall = 0, minOutward = 1e300; // |dr|/(C U dt h); outward push
};

ShiftResult MeasureInitialShift(const char *variant)
{
  EXPECT_EQ(PetscOptionsClear(nullptr), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, "-dx 0.05 -h_factor 1.1 -shift_coeff 0.1 -shift_cap 1"), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, variant), 0);
  test::CavityCloud c;
  Shifting<2>       shift;
  EXPECT_EQ(c.build(PETSC_COMM_WORLD), 0);
  EXPECT_EQ(shift.setFromOptions(PETSC_COMM_WORLD), 0);
  const CavityScene    &scene = c.scene;
  const ParticleSet<2> &ps    = c.ps;
  const double radius = kKernelSupport * scene.smoothingLength(), dt = 0.01, scale = 0.1 * 1.0 * dt;
  std::vector<double> dr;
  shift.compute(ps, c.st, nullptr, 1.0, dt, scene.fluidRegion(), 0.0, dr);
  ShiftResult loc;
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    if (!isFluid(ps.kind[i])) continue;
    const Point<2> d(dr[2 * i], dr[2 * i + 1]), x = ps.x[i];
    const double   wall = std::min({x[0], 1 - x[0], x[1], 1 - x[1]});
    if (wall > radius) loc.maxInterior = std::max(loc.maxInterior, d.norm() / scale);
    else {
      loc.maxNearWall = std::max(loc.maxNearWall, d.norm() / scale);
      // Outward = away from the nearest wall, measured on first-row particles off the corners.
      const bool corner = std::min(x[0], 1 - x[0]) < radius && std::min(x[1], 1 - x[1]) < radius;
      if (wall < 0.6 * scene.spacing() && !corner) {
        const Point<2> inward = x[0] == wall ? Point<2>(1, 0) : x[0] == 1 - wall ? Point<2>(-1, 0) : x[1] == wall ? Point<2>(0, 1) : Point<2>(0, -1);
        loc.minOutward = std::min(loc.minOutward, d.dot(inward) / scale);
      }
    }
  }
  ShiftResult all;
  MPI_Allreduce(&loc.maxInterior, &all.maxInterior, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  MPI_Allreduce(&loc.maxNearWall, &all.maxNearWall, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  MPI_Allreduce(&loc.minOutward, &all.minOutward, 1, MPI_DOUBLE, MPI_MIN, PETSC_COMM_WORLD);
  PetscPrintf(PETSC_COMM_WORLD, "[%s] shift / (C U dt): interior max %.3e, near-wall max %.3e, first-row push off the wall min %.3e\n", variant, all.maxInterior,
              all.maxNearWall, all.minOutward);
  return all;
}

} // namespace

TEST(Shifting, MirrorImagesLeaveTheInitialLayoutInPlace)
{
  const ShiftResult r = MeasureInitialShift("-shift_mirror 1");
  EXPECT_LT(r.maxInterior, 1e-12);
  EXPECT_LT(r.maxNearWall, 1e-12) << "mirror images reproduce the lattice across walls and corners";
}

TEST(Shifting, WallParticlesPushTheFirstRowOffTheWall)
{
  const ShiftResult r = MeasureInitialShift("-shift_mirror 0");
  EXPECT_LT(r.maxInterior, 1e-12);
  EXPECT_GT(r.minOutward, 0.1) << "wall particles at dx/2 repel the first fluid row";
}

// -shift_speed local scales each particle's shift by its own speed instead of U_max: with
// u_i = (x_i, 0) and U_max = 1, every shift is the U_max shift times x_i. The wall particles act
// directly (-shift_mirror 0) so that the first row has a shift to compare.
TEST(Shifting, LocalSpeedScalesTheShiftByTheParticleSpeed)
{
  ASSERT_EQ(PetscOptionsClear(nullptr), 0);
  ASSERT_EQ(PetscOptionsInsertString(nullptr, "-dx 0.05 -h_factor 1.1 -shift_coeff 0.1 -shift_cap 1 -shift_mirror 0"), 0);
  test::CavityCloud c;
  ASSERT_EQ(c.build(PETSC_COMM_WORLD), 0);
  Shifting<2> byMax, byLocal;
  ASSERT_EQ(byMax.setFromOptions(PETSC_COMM_WORLD), 0);
  ASSERT_EQ(PetscOptionsInsertString(nullptr, "-shift_speed local"), 0);
  ASSERT_EQ(byLocal.setFromOptions(PETSC_COMM_WORLD), 0);
  EXPECT_FALSE(byMax.usesLocalSpeed());
  EXPECT_TRUE(byLocal.usesLocalSpeed());
  const ParticleSet<2> &ps = c.ps;
  std::vector<double>   u(2 * ps.numTotal(), 0.0), drMax, drLocal;
  for (PetscInt i = 0; i < ps.numTotal(); ++i) u[2 * i] = ps.x[i][0];
  const double dt = 0.01;
  byMax.compute(ps, c.st, nullptr, 1.0, dt, c.scene.fluidRegion(), 0.0, drMax);
  byLocal.compute(ps, c.st, u.data(), 1.0, dt, c.scene.fluidRegion(), 0.0, drLocal);
  double worst = 0, largest = 0;
  for (PetscInt i = 0; i < ps.numOwned(); ++i)
    for (int d = 0; d < 2; ++d) {
      worst   = std::max(worst, std::abs(drLocal[2 * i + d] - ps.x[i][0] * drMax[2 * i + d]));
      largest = std::max(largest, std::abs(drMax[2 * i + d]));
    }
  double gWorst, gLargest;
  MPI_Allreduce(&worst, &gWorst, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  MPI_Allreduce(&largest, &gLargest, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  EXPECT_GT(gLargest, 1e-5) << "the first row must be shifted for the comparison to mean anything";
  EXPECT_LT(gWorst, 1e-14 * gLargest + 1e-18);
}
