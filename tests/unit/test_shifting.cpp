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

// The cavity's initial layout and a shifting unit, from the base options and a variant's.
void SetUpShift(const char *base, const char *variant, test::CavityCloud &c, Shifting<2> &shift)
{
  EXPECT_EQ(PetscOptionsClear(nullptr), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, base), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, variant), 0);
  EXPECT_EQ(c.build(PETSC_COMM_WORLD), 0);
  EXPECT_EQ(shift.setFromOptions(PETSC_COMM_WORLD), 0);
}

ShiftResult MeasureInitialShift(const char *variant)
{
  test::CavityCloud c;
  Shifting<2>       shift;
  SetUpShift("-dx 0.05 -h_factor 1.1 -shift_coeff 0.1 -shift_cap 1", variant, c, shift);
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

namespace {

// Shifts the cavity layout by 0.1 h in per-particle directions with the given velocity field and
// options; returns the shifted velocities of the owned fluid particles and, in range, for each of
// them the [min, max] of the unshifted values within 1.5 h (the particle's own included).
template <class F>
std::vector<double> ShiftVelocity(const char *variant, F field, std::vector<std::array<double, 4>> *range = nullptr)
{
  test::CavityCloud c;
  Shifting<2>       shift;
  SetUpShift("-dx 0.05 -shift_coeff 0.1 -shift_refit", variant, c, shift);
  ParticleSet<2> &ps  = c.ps;
  const int       vel = ps.fieldIndex("velocity");
  const double    h   = c.scene.smoothingLength();
  for (PetscInt i = 0; i < ps.numTotal(); ++i) {
    const Point<2> u = field(ps.x[i], ps.gid[i]);
    for (int d = 0; d < 2; ++d) ps.data(vel)[2 * i + d] = u[d];
  }
  std::vector<double> dr(2 * ps.numOwned(), 0.0), out;
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    if (!isFluid(ps.kind[i])) continue;
    const double a = 2 * M_PI * test::Hash01(ps.gid[i], 3);
    dr[2 * i]      = 0.1 * h * std::cos(a);
    dr[2 * i + 1]  = 0.1 * h * std::sin(a);
    if (!range) continue;
    std::array<double, 4> r{1e300, -1e300, 1e300, -1e300};
    for (PetscInt j = 0; j < ps.numTotal(); ++j)
      if ((ps.x[j] - ps.x[i]).norm() <= 1.5 * h)
        for (int d = 0; d < 2; ++d) r[2 * d] = std::min(r[2 * d], ps.data(vel)[2 * j + d]), r[2 * d + 1] = std::max(r[2 * d + 1], ps.data(vel)[2 * j + d]);
    range->push_back(r);
  }
  GfdOperators<2> op(ps, c.st);
  EXPECT_EQ(shift.apply(ps, op, {vel}, dr), 0);
  for (PetscInt i = 0; i < ps.numOwned(); ++i)
    if (isFluid(ps.kind[i])) out.insert(out.end(), {ps.data(vel)[2 * i], ps.data(vel)[2 * i + 1]});
  return out;
}

} // namespace

// -shift_limit clips the fit's shifted value to the range of the nearest values: a linear field,
// whose shifted values lie inside that range, is left exactly as without the limit; a wave of four
// spacings gets new extrema without it and none with it.
TEST(Shifting, LimitKeepsLinearFieldsAndRemovesNewExtrema)
{
  auto linear = [](const Point<2> &x, PetscInt) { return Point<2>(0.3 * x[0] + 0.1 * x[1], -0.2 * x[0] + 0.05); };
  const auto free = ShiftVelocity("", linear), limited = ShiftVelocity("-shift_limit", linear);
  ASSERT_EQ(free.size(), limited.size());
  double diff = 0;
  for (size_t k = 0; k < free.size(); ++k) diff = std::max(diff, std::abs(free[k] - limited[k]));
  EXPECT_LT(diff, 1e-14);

  // Waves four spacings long, whose crests lie between particles: a shift towards a crest reads a
  // value above every particle value near it.
  const double h     = 0.05;
  auto         noisy = [&](const Point<2> &x, PetscInt) { return Point<2>(std::sin(M_PI * x[0] / (2 * h) + 0.3), std::cos(M_PI * x[1] / (2 * h) + 0.7)); };
  std::vector<std::array<double, 4>> range;
  const auto                         noisyFree = ShiftVelocity("", noisy, &range), noisyLimited = ShiftVelocity("-shift_limit", noisy);
  long                               outside[2] = {0, 0}, global[2];
  for (size_t i = 0; i < range.size(); ++i)
    for (int d = 0; d < 2; ++d) {
      const double lo = range[i][2 * d] - 1e-14, hi = range[i][2 * d + 1] + 1e-14;
      outside[0] += noisyFree[2 * i + d] < lo || noisyFree[2 * i + d] > hi;
      outside[1] += noisyLimited[2 * i + d] < lo || noisyLimited[2 * i + d] > hi;
    }
  MPI_Allreduce(outside, global, 2, MPI_LONG, MPI_SUM, PETSC_COMM_WORLD);
  PetscPrintf(PETSC_COMM_WORLD, "short wave: %ld shifted values outside their neighbours' range without the limit, %ld with it\n", global[0], global[1]);
  EXPECT_GT(global[0], 0) << "the fit must create new extrema for the test to mean anything";
  EXPECT_EQ(global[1], 0);
}
