// The fourth-order filter after the projection (solver/velocity_filter): on a smooth no-slip field
// its change per step is eps h^4 lap^2 u in the interior, so it falls as h^4 there; next to the walls
// it is second order (below). At a fixed CFL number
// the change per unit time is then third order in the interior. The projection-stability side is in
// test_projection_spectrum.cpp (ProjectionSpectrum.Filtered*).
#include "test_cavity_cloud.hpp"
#include "test_no_slip_field.hpp"
#include <gfdmix/solver/velocity_filter.hpp>
#include <gtest/gtest.h>
#include <cmath>

using namespace gfdmix;

namespace {

using test::NoSlip;
using test::NoSlipBiharmonic;

struct FilterChange {
  double interior = 0, nearWall = 0, biharmonicError = 0;
};

// Largest |change| / eps of one filter application to NoSlip (walls at rest): in the central
// quarter (and there its distance from h^4 lap^2 u, relative to h^4), and within 2 h of a wall.
// mirrorOptions: the wall mirror's; fitLaplacian: L from the quadratic fit (-viscous_laplacian fit).
// changes, where: if given, every owned particle's change (2 per particle, 0 on non-fluid ones) and
// position.
FilterChange Change(double dx, double eps, const char *mirrorOptions = "", bool fitLaplacian = false, std::vector<double> *changes = nullptr, std::vector<Point<2>> *where = nullptr)
{
  char options[256];
  PetscSNPrintf(options, sizeof(options), "-dx %g -projection_filter %g %s", dx, eps, mirrorOptions);
  EXPECT_EQ(PetscOptionsClear(nullptr), 0);
  EXPECT_EQ(PetscOptionsInsertString(nullptr, options), 0);
  test::CavityCloud   c;
  WallMirror<2>       mirror;
  VelocityFilter<2>   filter;
  EXPECT_EQ(mirror.setFromOptions(PETSC_COMM_WORLD), 0);
  EXPECT_EQ(filter.setFromOptions(PETSC_COMM_WORLD), 0);
  EXPECT_EQ(c.build(PETSC_COMM_WORLD, [&](ParticleSet<2> &ps) { return mirror.registerFields(ps); }), 0);
  ParticleSet<2> &ps  = c.ps;
  const int       vel = ps.fieldIndex("velocity");
  const double    h   = c.scene.smoothingLength();
  if (fitLaplacian) { // with the fit's moments
    EXPECT_EQ(BuildStencils(ps, c.nl, h, &c.st, 1, true, nullptr), 0);
  }
  c.st.laplacianFromFit = fitLaplacian;
  EXPECT_EQ(mirror.setUp(PETSC_COMM_WORLD, c.scene, ps, vel, h), 0);
  double *u = ps.data(vel);
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    const Point<2> f = isFluid(ps.kind[i]) ? NoSlip(ps.x[i]) : Point<2>::Zero();
    for (int d = 0; d < 2; ++d) u[2 * i + d] = f[d];
  }
  EXPECT_EQ(c.halo.refreshReals(u, 2), 0);
  const std::vector<double> before(u, u + 2 * ps.numOwned());
  EXPECT_EQ(filter.apply(ps, c.halo, mirror, c.st, nullptr, h, nullptr, u), 0);
  double e[3] = {0, 0, 0};
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    if (!isFluid(ps.kind[i])) continue;
    const Point<2> &x = ps.x[i];
    const Point<2>  du(u[2 * i] - before[2 * i], u[2 * i + 1] - before[2 * i + 1]);
    const double    wall = std::min(std::min(x[0], 1 - x[0]), std::min(x[1], 1 - x[1]));
    if (std::abs(x[0] - 0.5) < 0.25 && std::abs(x[1] - 0.5) < 0.25) {
      e[0] = std::max(e[0], du.norm() / eps);
      e[2] = std::max(e[2], (du / (-eps * std::pow(h, 4)) - NoSlipBiharmonic(x)).norm());
    }
    if (wall < 2 * h) e[1] = std::max(e[1], du.norm() / eps);
  }
  if (changes) {
    changes->assign(2 * ps.numOwned(), 0.0);
    for (PetscInt k = 0; k < 2 * ps.numOwned(); ++k) (*changes)[k] = u[k] - before[k];
    if (where) where->assign(ps.x.begin(), ps.x.begin() + ps.numOwned());
  }
  MPI_Allreduce(MPI_IN_PLACE, e, 3, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  PetscPrintf(PETSC_COMM_WORLD, "[dx %.4f%s%s] filter change / eps: interior %.3e (h^4 lap^2 u off by %.3e h^4), within 2h of a wall %.3e\n", dx, mirrorOptions, fitLaplacian ? " fit Laplacian" : "", e[0], e[2], e[1]);
  return {e[0], e[1], e[2]};
}

} // namespace

// Next to the walls the filter inherits the first fluid row's viscous Laplacian, which misses a
// fixed share of u_yy with the default mirror (WallMirror.NoSlipOperatorsNearTheWall): an O(1)
// error in L u, which the second L turns into O(h^-2), so the change there is second order per step
// (measured 1.95). With both curvatures in the mirror and the fit's Laplacian the first row's L u
// converges and so does the filter's change, at about h^2.5 (measured 2.83, 2.47).
TEST(VelocityFilter, ChangeIsFourthOrderInTheInteriorAndSecondAtTheWalls)
{
  const FilterChange a = Change(0.05, 1e-3), b = Change(0.025, 1e-3), c = Change(0.0125, 1e-3);
  EXPECT_GT(std::log2(a.interior / b.interior), 3.7);
  EXPECT_GT(std::log2(b.interior / c.interior), 3.7);
  EXPECT_LT(c.biharmonicError, 0.1 * 48) << "eps h^4 lap^2 u, |lap^2 u| up to 48 in the centre";
  EXPECT_GT(std::log2(a.nearWall / b.nearWall), 1.8);
  EXPECT_GT(std::log2(b.nearWall / c.nearWall), 1.8);
  const char *curved = "-dummy_tangential_curvature -dummy_normal_curvature";
  const FilterChange d = Change(0.05, 1e-3, curved, true), e = Change(0.025, 1e-3, curved, true), f = Change(0.0125, 1e-3, curved, true);
  EXPECT_GT(std::log2(d.nearWall / e.nearWall), 2.3);
  EXPECT_GT(std::log2(e.nearWall / f.nearWall), 2.3);
  EXPECT_LT(f.nearWall, 0.25 * c.nearWall);
}

TEST(VelocityFilter, IsLinearInItsStrength)
{
  const FilterChange a = Change(0.05, 1e-3), b = Change(0.05, 4e-3);
  EXPECT_NEAR(a.interior, b.interior, 1e-9 * a.interior + 1e-14);
  EXPECT_NEAR(a.nearWall, b.nearWall, 1e-9 * a.nearWall + 1e-14);
}

// -projection_filter_wall_band 1: within h of a wall (the first fluid row) the tangential velocity,
// which carries the boundary layer, is left alone, and next to two walls both components are; the
// wall-normal velocity and everything farther in get the full filter's change (compared with it).
TEST(VelocityFilter, WallBandFiltersOnlyTheWallNormalVelocityNextToWalls)
{
  std::vector<double>   full, band;
  std::vector<Point<2>> x, xb;
  Change(0.05, 1e-3, "", false, &full, &x);
  Change(0.05, 1e-3, "-projection_filter_wall_band 1", false, &band, &xb);
  ASSERT_EQ(full.size(), band.size());
  const double h = 0.05;
  PetscInt     kept = 0, zeroed = 0;
  double       scale = 0;
  for (double c : full) scale = std::max(scale, std::abs(c));
  for (size_t i = 0; i < x.size(); ++i) {
    ASSERT_EQ((x[i] - xb[i]).norm(), 0.0);
    const bool nearX = std::min(x[i][0], 1 - x[i][0]) < h, nearY = std::min(x[i][1], 1 - x[i][1]) < h;
    for (int d = 0; d < 2; ++d) {
      const bool tangential = d == 0 ? nearY : nearX; // u is tangential to the walls y = 0, 1
      if (tangential) {
        EXPECT_EQ(band[2 * i + d], 0.0) << "x = " << x[i].transpose() << ", component " << d;
        zeroed += full[2 * i + d] != 0;
      } else {
        EXPECT_NEAR(band[2 * i + d], full[2 * i + d], 1e-14 * scale);
        kept += full[2 * i + d] != 0;
      }
    }
  }
  MPI_Allreduce(MPI_IN_PLACE, &kept, 1, MPIU_INT, MPI_SUM, PETSC_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &zeroed, 1, MPIU_INT, MPI_SUM, PETSC_COMM_WORLD);
  EXPECT_EQ(zeroed, 80) << "u in the two rows next to y = 0, 1 and v in the two columns next to x = 0, 1, 20 each";
  EXPECT_EQ(kept, 2 * 400 - 80);
}
