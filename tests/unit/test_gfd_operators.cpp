// GFD operators (paper eqs. 8-14, 19, 22): polynomial exactness on regular and jittered clouds in
// 2D and 3D, measured convergence order, 1-rank vs distributed agreement, singular stencils.
#include "test_clouds.hpp"
#include <gfdmix/gfd/operators.hpp>
#include <gfdmix/gfd/polynomial_refit.hpp>
#include <gfdmix/solver/remesh.hpp>
#include <gtest/gtest.h>

using namespace gfdmix;

namespace {

template <int Dim>
struct Cloud {
  ParticleSet<Dim>   ps;
  Decomposition<Dim> decomp;
  Halo<Dim>          halo;
  NeighborList       nl;
  Stencils<Dim>      st;
  double             h = 0;
  // n^Dim lattice on the unit cube, h = dx, support 3h, distributed over comm.
  PetscErrorCode build(MPI_Comm comm, int n, double jitter, int order = 1, bool quadratic = false)
  {
    int rank, size;
    PetscFunctionBeginUser;
    PetscCallMPI(MPI_Comm_rank(comm, &rank));
    PetscCallMPI(MPI_Comm_size(comm, &size));
    h = 1.0 / n;
    test::AddLattice(ps, n, jitter, rank, size);
    PetscCall(test::Distribute(comm, ps, kKernelSupport * h, decomp, halo));
    PetscCall(BuildNeighborList(ps, kKernelSupport * h, &nl));
    PetscCall(BuildStencils(ps, nl, h, &st, order, quadratic));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  ~Cloud() { (void)halo.destroy(); }
  // Fills a scalar field over owned + ghosts from a function of position.
  template <class F>
  std::vector<double> scalar(F f) const
  {
    std::vector<double> v(ps.numTotal());
    for (PetscInt i = 0; i < ps.numTotal(); ++i) v[i] = f(ps.x[i]);
    return v;
  }
  // Distance of owned particle i from the cube's boundary.
  double depth(PetscInt i) const { return std::min(ps.x[i].minCoeff(), 1 - ps.x[i].maxCoeff()); }
};

template <int Dim>
void CheckLinearAndQuadraticExactness(double jitter)
{
  Cloud<Dim> c;
  ASSERT_EQ(c.build(PETSC_COMM_WORLD, Dim == 2 ? 24 : 10, jitter), 0);
  GfdOperators<Dim> op(c.ps, c.st);
  Point<Dim>        a;
  for (int d = 0; d < Dim; ++d) a[d] = 0.7 - 0.9 * d;
  const auto   lin = c.scalar([&](const Point<Dim> &x) { return 1.3 + a.dot(x); });
  const auto   sq  = c.scalar([&](const Point<Dim> &x) { return x.squaredNorm(); });
  const PetscInt n = c.ps.numOwned();
  std::vector<double> g(n * Dim), lapLin(n), lapSq(n), div(n);
  op.gradient(lin.data(), g.data());
  op.laplacian(lin.data(), 1, lapLin.data());
  op.laplacian(sq.data(), 1, lapSq.data());
  // Linear vector field u = A x + b: divergence = trace(A).
  Tensor<Dim> A;
  for (int p = 0; p < Dim; ++p)
    for (int q = 0; q < Dim; ++q) A(p, q) = 0.3 * (p + 1) - 0.2 * q * q;
  std::vector<double> u(c.ps.numTotal() * Dim);
  for (PetscInt i = 0; i < c.ps.numTotal(); ++i)
    for (int d = 0; d < Dim; ++d) u[i * Dim + d] = (A * c.ps.x[i])[d] + 0.5;
  op.divergence(u.data(), div.data());
  long noLap = 0;
  for (PetscInt i = 0; i < n; ++i) {
    for (int d = 0; d < Dim; ++d) ASSERT_NEAR(g[i * Dim + d], a[d], 1e-11) << "gradient of a linear field, particle " << c.ps.gid[i];
    ASSERT_NEAR(div[i], A.trace(), 1e-11) << "divergence of a linear field";
    if (!c.st.hasLaplacian(i)) {
      ASSERT_LT(c.depth(i), 2 * c.h) << "only one-sided stencils at the cloud's edge lack a Laplacian";
      ASSERT_TRUE(std::isnan(lapSq[i]));
      ++noLap;
      continue;
    }
    ASSERT_NEAR(lapLin[i], 0.0, 1e-8) << "Laplacian of a linear field";
    ASSERT_NEAR(lapSq[i], 2.0 * Dim, 1e-8) << "Laplacian of |x|^2 (sign of eq. 11 fixed)";
  }
  long total = 0;
  MPI_Allreduce(&noLap, &total, 1, MPI_LONG, MPI_SUM, PETSC_COMM_WORLD);
  PetscPrintf(PETSC_COMM_WORLD, "%dD jitter %.1f: %ld edge particles without a Laplacian\n", Dim, jitter, total);
}

// -gfd_order 2: gradient, Laplacian and the shifted value of any quadratic are exact on a jittered
// cloud, edge particles (one-sided stencils) included.
template <int Dim>
void CheckSecondOrderFit()
{
  Cloud<Dim> c;
  ASSERT_EQ(c.build(PETSC_COMM_WORLD, Dim == 2 ? 20 : 8, 0.2, 2), 0);
  GfdOperators<Dim> op(c.ps, c.st);
  Tensor<Dim>       Q;
  Point<Dim>        a;
  for (int p = 0; p < Dim; ++p) {
    a[p] = 0.4 - 0.7 * p;
    for (int q = 0; q < Dim; ++q) Q(p, q) = 0.5 * (p + 1) * (q + 1) - 0.3 * (p == q);
  }
  auto f = [&](const Point<Dim> &x) { return 0.2 + a.dot(x) + x.dot(Q * x); };
  const auto          v = c.scalar(f);
  const PetscInt      n = c.ps.numOwned();
  std::vector<double> g(n * Dim), lap(n), dr(n * Dim), shifted(n);
  for (PetscInt i = 0; i < n; ++i)
    for (int d = 0; d < Dim; ++d) dr[i * Dim + d] = 0.15 * c.h * std::sin(3.0 * c.ps.gid[i] + d);
  op.gradient(v.data(), g.data());
  op.laplacian(v.data(), 1, lap.data());
  op.quadraticShift(v.data(), 1, dr.data(), shifted.data());
  for (PetscInt i = 0; i < n; ++i) {
    const Point<Dim> grad = a + (Q + Q.transpose()) * c.ps.x[i];
    Point<Dim>       x1   = c.ps.x[i];
    for (int d = 0; d < Dim; ++d) {
      ASSERT_NEAR(g[i * Dim + d], grad[d], 1e-9) << "second-order gradient, particle " << c.ps.gid[i];
      x1[d] += dr[i * Dim + d];
    }
    ASSERT_NEAR(lap[i], 2 * Q.trace(), 1e-7) << "second-order Laplacian, particle " << c.ps.gid[i];
    ASSERT_NEAR(shifted[i], f(x1), 1e-11) << "quadratic shift, particle " << c.ps.gid[i];
  }
}

// The shift refit at the current positions reproduces every cubic (degree 3; away from the cloud's
// corners, where it may fall back to the quadratic) and, at degree 2, the stored quadratic fit's
// shifted value (same positions, same weights), edge particles included.
template <int Dim>
void CheckRefit()
{
  Cloud<Dim> c;
  ASSERT_EQ(c.build(PETSC_COMM_WORLD, Dim == 2 ? 20 : 8, 0.2, 2), 0);
  GfdOperators<Dim> op(c.ps, c.st);
  auto cubic = [](const Point<Dim> &x) {
    double v = 0.3;
    for (int d = 0; d < Dim; ++d) v += (0.5 - 0.4 * d) * x[d] + 0.7 * x[d] * x[(d + 1) % Dim] * (1 + d) - 0.9 * x[d] * x[d] * x[(d + 1) % Dim] + 0.6 * std::pow(x[d], 3);
    return v;
  };
  const auto          v = c.scalar(cubic);
  const PetscInt      n = c.ps.numOwned();
  std::vector<double> dr(n * Dim), byCubic(n), byQuad(n), stored(n);
  for (PetscInt i = 0; i < n; ++i)
    for (int d = 0; d < Dim; ++d) dr[i * Dim + d] = 0.15 * c.h * std::sin(3.0 * c.ps.gid[i] + d);
  ASSERT_EQ(RefitShift(c.ps, c.nl, c.h, 3, v.data(), 1, dr.data(), byCubic.data()), 0);
  ASSERT_EQ(RefitShift(c.ps, c.nl, c.h, 2, v.data(), 1, dr.data(), byQuad.data()), 0);
  op.quadraticShift(v.data(), 1, dr.data(), stored.data());
  for (PetscInt i = 0; i < n; ++i) {
    Point<Dim> x1 = c.ps.x[i];
    for (int d = 0; d < Dim; ++d) x1[d] += dr[i * Dim + d];
    if (c.depth(i) > c.h) {
      ASSERT_NEAR(byCubic[i], cubic(x1), 1e-10) << "cubic refit, particle " << c.ps.gid[i];
    }
    ASSERT_NEAR(byQuad[i], stored[i], 1e-11) << "quadratic refit against the stored fit, particle " << c.ps.gid[i];
  }
}

} // namespace

// A two-component velocity field f(x, d) sampled at the owned and ghost particles.
template <class F>
std::vector<double> SampleVelocity(const Cloud<2> &c, F f)
{
  std::vector<double> u(2 * c.ps.numTotal());
  for (PetscInt i = 0; i < c.ps.numTotal(); ++i)
    for (int d = 0; d < 2; ++d) u[2 * i + d] = f(c.ps.x[i], d);
  return u;
}

// The remeshed step re-samples u at the departure points x - dt a of the advecting velocity a when
// one is given (the corner subtraction advects the smooth part with the full velocity): exact for a
// quadratic u on a jittered cloud, whose own values would put the departure points elsewhere.
TEST(RemeshVelocity, DeparturePointsFollowTheAdvectingVelocity)
{
  Cloud<2> c;
  ASSERT_EQ(c.build(PETSC_COMM_WORLD, 20, 0.2, 2), 0);
  auto f = [](const Point<2> &x, int d) { return d == 0 ? 0.3 + x[0] * x[1] - 0.5 * x[1] * x[1] : -0.2 + 0.7 * x[0] * x[0] + 0.4 * x[1]; };
  const PetscInt      n = c.ps.numOwned();
  const double        dt = 0.4 * c.h;
  std::vector<double> u = SampleVelocity(c, f), a(2 * n), dr, work;
  for (PetscInt i = 0; i < n; ++i) {
    a[2 * i]     = 1.0 - u[2 * i]; // not u: the test fails if the departure points use u
    a[2 * i + 1] = 0.5 * std::cos(3.0 * c.ps.gid[i]);
  }
  ASSERT_EQ(RemeshVelocity(c.ps, c.st, dt, 0.0, 2, false, u.data(), a.data(), dr, work), 0);
  for (PetscInt i = 0; i < n; ++i) {
    const Point<2> xd = c.ps.x[i] - dt * Point<2>(a[2 * i], a[2 * i + 1]);
    for (int d = 0; d < 2; ++d) {
      ASSERT_NEAR(dr[2 * i + d], xd[d] - c.ps.x[i][d], 1e-15);
      ASSERT_NEAR(u[2 * i + d], f(xd, d), 1e-11) << "particle " << c.ps.gid[i] << " component " << d;
    }
  }
}

// -remesh_limit_radius: the limiter clips the flagged particles as it clips every particle without
// flags, and leaves the others as the unlimited re-sampling has them. A field the fit overshoots
// over a long step, so that the clip does act.
TEST(RemeshVelocity, LimiterClipsOnlyTheFlaggedParticles)
{
  Cloud<2> c;
  ASSERT_EQ(c.build(PETSC_COMM_WORLD, 20, 0.2, 2), 0);
  auto f = [](const Point<2> &x, int d) { return std::sin((d == 0 ? 9.0 : 7.0) * x[0] + 5.0 * x[1]); };
  const PetscInt      n  = c.ps.numOwned();
  const double        dt = 1.5 * c.h;
  const std::vector<double> u = SampleVelocity(c, f);
  std::vector<char>   flag(n);
  for (PetscInt i = 0; i < n; ++i) flag[i] = c.ps.gid[i] % 2;
  std::vector<double> free = u, all = u, some = u, dr, work;
  ASSERT_EQ(RemeshVelocity(c.ps, c.st, dt, 0.0, 2, false, free.data(), nullptr, dr, work), 0);
  ASSERT_EQ(RemeshVelocity(c.ps, c.st, dt, 1.5, 2, false, all.data(), nullptr, dr, work), 0);
  ASSERT_EQ(RemeshVelocity(c.ps, c.st, dt, 1.5, 2, false, some.data(), nullptr, dr, work, flag.data()), 0);
  PetscInt clipped[2] = {0, 0};
  for (PetscInt i = 0; i < n; ++i)
    for (int d = 0; d < 2; ++d) {
      const PetscInt k = 2 * i + d;
      ASSERT_EQ(some[k], flag[i] ? all[k] : free[k]) << "particle " << c.ps.gid[i];
      if (all[k] != free[k]) ++clipped[flag[i]];
    }
  MPI_Allreduce(MPI_IN_PLACE, clipped, 2, MPIU_INT, MPI_SUM, PETSC_COMM_WORLD);
  EXPECT_GT(clipped[0], 0) << "the clip never acts on the unflagged particles: the test shows nothing";
  EXPECT_GT(clipped[1], 0);
}

// -remesh_departure midpoint: in a solid-body rotation u = Omega x (x - c), which the fit holds
// exactly, the exact departure point is x rotated back by Omega dt. x - dt u(x) misses it by
// Omega^2 dt^2 r / 2; x - dt u(x - dt/2 u) by Omega^3 dt^3 r / 6 (r the distance from c), so the
// trajectory is second order. Checked to that leading term on a jittered cloud for two steps.
TEST(RemeshVelocity, MidpointDeparturePointsAreSecondOrderInTime)
{
  Cloud<2> c;
  ASSERT_EQ(c.build(PETSC_COMM_WORLD, 20, 0.2, 2), 0);
  const double omega = 1.3;
  auto         f     = [omega](const Point<2> &x, int d) { return d == 0 ? -omega * (x[1] - 0.5) : omega * (x[0] - 0.5); };
  const PetscInt n   = c.ps.numOwned();
  const std::vector<double> u = SampleVelocity(c, f);
  for (const double dt : {0.4 * c.h, 0.2 * c.h}) {
    std::vector<double> half, mid, dr, work, v = u;
    ASSERT_EQ(MidpointVelocity(c.ps, c.st, dt, 0.0, u.data(), nullptr, half, work, mid), 0);
    ASSERT_EQ(RemeshVelocity(c.ps, c.st, dt, 0.0, 2, false, v.data(), mid.data(), dr, work), 0);
    double worst = 0;
    for (PetscInt i = 0; i < n; ++i) {
      const Point<2> r  = c.ps.x[i] - Point<2>(0.5, 0.5);
      const double   th = -omega * dt;
      const Point<2> exact(std::cos(th) * r[0] - std::sin(th) * r[1], std::sin(th) * r[0] + std::cos(th) * r[1]);
      const Point<2> euler = r - dt * Point<2>(u[2 * i], u[2 * i + 1]);
      const Point<2> midp  = r + Point<2>(dr[2 * i], dr[2 * i + 1]);
      const double   rn    = r.norm(), w = omega * dt;
      ASSERT_NEAR((euler - exact).norm(), w * w * rn / 2, 0.1 * w * w * w * rn) << "particle " << c.ps.gid[i];
      ASSERT_NEAR((midp - exact).norm(), w * w * w * rn / 6, 0.1 * w * w * w * w * rn) << "particle " << c.ps.gid[i];
      for (int d = 0; d < 2; ++d) worst = std::max(worst, std::abs(v[2 * i + d] - f(exact + Point<2>(0.5, 0.5), d)));
    }
    MPI_Allreduce(MPI_IN_PLACE, &worst, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
    const double w = omega * dt;
    EXPECT_LT(worst, omega * w * w * w * 0.75 / 6) << "re-sampled velocity off the exact departure point's by more than the trajectory's error";
  }
}

// -remesh_degree 3 re-samples from the cubic fit: exact for a cubic velocity at the departure points
// (one particle spacing in from the free cloud's edge, where the cubic is determined), which the
// quadratic fit is not.
TEST(RemeshVelocity, CubicDegreeIsExactForCubicFields)
{
  Cloud<2> c;
  ASSERT_EQ(c.build(PETSC_COMM_WORLD, 20, 0.2, 2), 0);
  auto f = [](const Point<2> &x, int d) {
    return d == 0 ? 0.3 + x[0] * x[1] - 0.9 * x[1] * x[1] * x[0] + 0.6 * std::pow(x[1], 3) : -0.2 + 0.7 * std::pow(x[0], 3) - 0.5 * x[0] * x[1] * x[1];
  };
  const PetscInt      n  = c.ps.numOwned();
  const double        dt = 0.4 * c.h;
  std::vector<double> u0 = SampleVelocity(c, f), a(2 * n), dr, work;
  for (PetscInt i = 0; i < n; ++i) {
    a[2 * i]     = 0.8 + 0.2 * std::sin(2.0 * c.ps.gid[i]);
    a[2 * i + 1] = 0.5 * std::cos(3.0 * c.ps.gid[i]);
  }
  std::vector<double> u3 = u0, u2 = u0;
  ASSERT_EQ(RemeshVelocity(c.ps, c.st, dt, 0.0, 3, false, u3.data(), a.data(), dr, work), 0);
  ASSERT_EQ(RemeshVelocity(c.ps, c.st, dt, 0.0, 2, false, u2.data(), a.data(), dr, work), 0);
  double worst3 = 0, worst2 = 0;
  for (PetscInt i = 0; i < n; ++i) {
    if (c.depth(i) <= c.h) continue;
    const Point<2> xd = c.ps.x[i] - dt * Point<2>(a[2 * i], a[2 * i + 1]);
    for (int d = 0; d < 2; ++d) {
      worst3 = std::max(worst3, std::abs(u3[2 * i + d] - f(xd, d)));
      worst2 = std::max(worst2, std::abs(u2[2 * i + d] - f(xd, d)));
    }
  }
  MPI_Allreduce(MPI_IN_PLACE, &worst3, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &worst2, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  EXPECT_LT(worst3, 1e-11);
  EXPECT_GT(worst2, 1e-5) << "the quadratic fit should not be exact for this cubic field";
}

// Moving least squares centred at the shifted point reproduces polynomials of its degree exactly
// (two spacings in from the free cloud's edge), and a degree lower does not.
TEST(GfdOperators, MovingLeastSquaresAtShiftedPointsExactForQuartics)
{
  Cloud<2> c;
  ASSERT_EQ(c.build(PETSC_COMM_WORLD, 20, 0.2, 2), 0);
  auto quartic = [](const Point<2> &x) { return 0.3 - 0.2 * x[0] + 0.9 * x[0] * x[1] - 0.4 * std::pow(x[1], 3) + 0.7 * std::pow(x[0], 4) - 0.5 * x[0] * x[0] * x[1] * x[1]; };
  const auto          v = c.scalar(quartic);
  const PetscInt      n = c.ps.numOwned();
  std::vector<double> dr(2 * n), by4(n), by3(n);
  for (PetscInt i = 0; i < n; ++i)
    for (int d = 0; d < 2; ++d) dr[i * 2 + d] = 0.2 * c.h * std::sin(3.0 * c.ps.gid[i] + d);
  ASSERT_EQ(MlsAtShiftedPoints(c.ps, c.nl, c.h, 4, v.data(), 1, dr.data(), by4.data()), 0);
  ASSERT_EQ(MlsAtShiftedPoints(c.ps, c.nl, c.h, 3, v.data(), 1, dr.data(), by3.data()), 0);
  double worst4 = 0, worst3 = 0;
  for (PetscInt i = 0; i < n; ++i) {
    if (c.depth(i) <= 2 * c.h) continue;
    const Point<2> x1(c.ps.x[i][0] + dr[2 * i], c.ps.x[i][1] + dr[2 * i + 1]);
    worst4 = std::max(worst4, std::abs(by4[i] - quartic(x1)));
    worst3 = std::max(worst3, std::abs(by3[i] - quartic(x1)));
  }
  MPI_Allreduce(MPI_IN_PLACE, &worst4, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &worst3, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  EXPECT_LT(worst4, 1e-11);
  EXPECT_GT(worst3, 1e-6) << "the cubic fit should not reproduce this quartic";
}

TEST(GfdOperators, RefitExactForCubics2D) { CheckRefit<2>(); }
TEST(GfdOperators, RefitExactForCubics3D) { CheckRefit<3>(); }

// Rms error of the shifted value of sin(pi x) cos(pi y) at s = 0.15 h on a jittered cloud as h
// halves: O(h^3) for the quadratic fit, O(h^4) for the cubic one. (The maximum over the cloud picks
// the worst jitter pattern among ever more particles, which hides the order.)
TEST(GfdOperators, RefitConvergenceOrder)
{
  const double        pi = M_PI;
  std::vector<double> e2, e3;
  for (int n : {20, 40, 80}) {
    Cloud<2> c;
    ASSERT_EQ(c.build(PETSC_COMM_WORLD, n, 0.2), 0);
    auto                f  = [&](const Point<2> &x) { return std::sin(pi * x[0]) * std::cos(pi * x[1]); };
    const auto          v  = c.scalar(f);
    const PetscInt      no = c.ps.numOwned();
    std::vector<double> dr(2 * no), q(no), k(no);
    for (PetscInt i = 0; i < no; ++i)
      for (int d = 0; d < 2; ++d) dr[2 * i + d] = 0.15 * c.h * std::sin(3.0 * c.ps.gid[i] + d);
    ASSERT_EQ(RefitShift(c.ps, c.nl, c.h, 2, v.data(), 1, dr.data(), q.data()), 0);
    ASSERT_EQ(RefitShift(c.ps, c.nl, c.h, 3, v.data(), 1, dr.data(), k.data()), 0);
    double sum[3] = {0, 0, 0}, glob[3];
    for (PetscInt i = 0; i < no; ++i) {
      if (c.depth(i) < 0.2) continue;
      const Point<2> x1(c.ps.x[i][0] + dr[2 * i], c.ps.x[i][1] + dr[2 * i + 1]);
      sum[0] += std::pow(q[i] - f(x1), 2);
      sum[1] += std::pow(k[i] - f(x1), 2);
      sum[2] += 1;
    }
    MPI_Allreduce(sum, glob, 3, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
    e2.push_back(std::sqrt(glob[0] / glob[2]));
    e3.push_back(std::sqrt(glob[1] / glob[2]));
  }
  const double o2 = std::log2(e2[1] / e2[2]), o3 = std::log2(e3[1] / e3[2]);
  PetscPrintf(PETSC_COMM_WORLD, "shift refit rms error: quadratic %.3e %.3e %.3e (order %.2f), cubic %.3e %.3e %.3e (order %.2f)\n", e2[0], e2[1], e2[2], o2, e3[0],
              e3[1], e3[2], o3);
  EXPECT_GT(o2, 2.8);
  EXPECT_GT(o3, 3.8);
}

TEST(GfdOperators, SecondOrderFitExactForQuadratics2D) { CheckSecondOrderFit<2>(); }
TEST(GfdOperators, SecondOrderFitExactForQuadratics3D) { CheckSecondOrderFit<3>(); }
TEST(GfdOperators, ExactForLinearAndRadialQuadratic2D) { CheckLinearAndQuadraticExactness<2>(0.0); }
TEST(GfdOperators, ExactForLinearAndRadialQuadratic2DJittered) { CheckLinearAndQuadraticExactness<2>(0.2); }
TEST(GfdOperators, ExactForLinearAndRadialQuadratic3D) { CheckLinearAndQuadraticExactness<3>(0.0); }
TEST(GfdOperators, ExactForLinearAndRadialQuadratic3DJittered) { CheckLinearAndQuadraticExactness<3>(0.2); }

// x^2 alone is not reproduced exactly by eq. 11 on a disordered cloud; away from walls it is close.
TEST(GfdOperators, LaplacianOfXSquaredInInterior)
{
  for (double jitter : {0.0, 0.2}) {
    Cloud<2> c;
    ASSERT_EQ(c.build(PETSC_COMM_WORLD, 30, jitter), 0);
    GfdOperators<2>     op(c.ps, c.st);
    const auto          f = c.scalar([](const Point<2> &x) { return x[0] * x[0]; });
    std::vector<double> lap(c.ps.numOwned());
    op.laplacian(f.data(), 1, lap.data());
    double worst = 0;
    for (PetscInt i = 0; i < c.ps.numOwned(); ++i)
      if (c.depth(i) > 3 * c.h) worst = std::max(worst, std::abs(lap[i] - 2.0));
    double all = 0;
    MPI_Allreduce(&worst, &all, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
    if (jitter == 0.0) EXPECT_LT(all, 1e-9) << "a regular lattice is symmetric: exact";
    else EXPECT_LT(all, 0.5) << "jittered interior";
    PetscPrintf(PETSC_COMM_WORLD, "lap(x^2) interior max |err|, jitter %.1f: %.3e\n", jitter, all);
  }
}

// -viscous_laplacian fit: the explicit Laplacian comes from the quadratic fit and is exact for x^2 on
// the jittered cloud, up to the walls, while the PPE rows (laplacianRow) keep eq. 13.
TEST(GfdOperators, FitLaplacianExactForXSquaredPpeRowsUnchanged)
{
  Cloud<2> c;
  ASSERT_EQ(c.build(PETSC_COMM_WORLD, 30, 0.2, 1, true), 0);
  c.st.laplacianFromFit = true;
  GfdOperators<2>     op(c.ps, c.st);
  const auto          f = c.scalar([](const Point<2> &x) { return x[0] * x[0] - 0.5 * x[0] * x[1]; });
  std::vector<double> lap(c.ps.numOwned()), ppe(c.ps.numOwned());
  op.laplacian(f.data(), 1, lap.data());
  op.weightedLaplacian(f.data(), nullptr, ppe.data());
  double worstFit = 0, worstPpe = 0;
  for (PetscInt i = 0; i < c.ps.numOwned(); ++i) {
    worstFit = std::max(worstFit, std::abs(lap[i] - 2.0));
    if (c.depth(i) > 3 * c.h) worstPpe = std::max(worstPpe, std::abs(ppe[i] - 2.0));
  }
  double fit = 0, rows = 0;
  MPI_Allreduce(&worstFit, &fit, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  MPI_Allreduce(&worstPpe, &rows, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  PetscPrintf(PETSC_COMM_WORLD, "lap(x^2 - xy/2), jitter 0.2: fit max |err| %.3e (all particles), eq. 13 rows %.3e (interior)\n", fit, rows);
  EXPECT_LT(fit, 1e-8) << "the fit is exact for quadratics";
  EXPECT_GT(rows, 1e-3) << "the PPE rows are still eq. 13, which is not";
}

// Gradient and Laplacian of sin(pi x) cos(pi y) in the interior as the spacing halves.
TEST(GfdOperators, ConvergenceOrderForSmoothField)
{
  const double pi = M_PI;
  for (double jitter : {0.0, 0.2}) {
    std::vector<double> eg, el;
    for (int n : {20, 40, 80}) {
      Cloud<2> c;
      ASSERT_EQ(c.build(PETSC_COMM_WORLD, n, jitter), 0);
      GfdOperators<2>     op(c.ps, c.st);
      const auto          f = c.scalar([&](const Point<2> &x) { return std::sin(pi * x[0]) * std::cos(pi * x[1]); });
      std::vector<double> g(2 * c.ps.numOwned()), lap(c.ps.numOwned());
      op.gradient(f.data(), g.data());
      op.laplacian(f.data(), 1, lap.data());
      double errG = 0, errL = 0;
      for (PetscInt i = 0; i < c.ps.numOwned(); ++i) {
        if (c.depth(i) < 0.2) continue;
        const Point<2> &x = c.ps.x[i];
        errG = std::max({errG, std::abs(g[2 * i] - pi * std::cos(pi * x[0]) * std::cos(pi * x[1])),
                         std::abs(g[2 * i + 1] + pi * std::sin(pi * x[0]) * std::sin(pi * x[1]))});
        errL = std::max(errL, std::abs(lap[i] + 2 * pi * pi * f[i]));
      }
      double gG, gL;
      MPI_Allreduce(&errG, &gG, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
      MPI_Allreduce(&errL, &gL, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
      eg.push_back(gG);
      el.push_back(gL);
    }
    const double orderG = std::log2(eg[1] / eg[2]), orderL = std::log2(el[1] / el[2]);
    PetscPrintf(PETSC_COMM_WORLD, "jitter %.1f: grad err %.3e %.3e %.3e (order %.2f); lap err %.3e %.3e %.3e (order %.2f)\n", jitter, eg[0], eg[1], eg[2], orderG,
                el[0], el[1], el[2], orderL);
    if (jitter == 0.0) {
      EXPECT_GT(orderG, 1.9);
      EXPECT_GT(orderL, 1.9);
    } else {
      EXPECT_GT(orderG, 0.9) << "first-order consistent gradient on a disordered cloud";
    }
  }
}

// The distributed operators equal a serial evaluation of the same cloud to round-off.
TEST(GfdOperators, DistributedEqualsSerial)
{
  Cloud<2> par, ser;
  ASSERT_EQ(par.build(PETSC_COMM_WORLD, 32, 0.2), 0);
  ASSERT_EQ(ser.build(PETSC_COMM_SELF, 32, 0.2), 0);
  auto field = [](const Point<2> &x) { return std::exp(x[0]) * std::cos(3 * x[1]); };
  auto eval  = [&](Cloud<2> &c, std::vector<double> &g, std::vector<double> &lap) {
    GfdOperators<2> op(c.ps, c.st);
    const auto      f = c.scalar(field);
    g.resize(2 * c.ps.numOwned());
    lap.resize(c.ps.numOwned());
    op.gradient(f.data(), g.data());
    op.laplacian(f.data(), 1, lap.data());
  };
  std::vector<double> gp, lp, gs, ls;
  eval(par, gp, lp);
  eval(ser, gs, ls);
  // The serial cloud holds every particle in gid order after Migrate.
  for (PetscInt i = 0; i < par.ps.numOwned(); ++i) {
    const PetscInt s = par.ps.gid[i];
    ASSERT_EQ(ser.ps.gid[s], s);
    EXPECT_NEAR(gp[2 * i], gs[2 * s], 1e-12);
    EXPECT_NEAR(gp[2 * i + 1], gs[2 * s + 1], 1e-12);
    if (par.st.hasLaplacian(i)) {
      EXPECT_NEAR(lp[i], ls[s], 1e-10);
    } else {
      EXPECT_FALSE(ser.st.hasLaplacian(s));
    }
  }
}

// Density-weighted forms (eqs. 14, 22): constant gamma scales the plain operators; for a linear
// gamma and pressure, div(gamma grad p) is recovered in the interior of a lattice.
TEST(GfdOperators, WeightedOperators)
{
  Cloud<2> c;
  ASSERT_EQ(c.build(PETSC_COMM_WORLD, 40, 0.0), 0);
  GfdOperators<2> op(c.ps, c.st);
  const auto      p     = c.scalar([](const Point<2> &x) { return x[0] + 0.25 * x[1] * x[1]; });
  const auto      g2    = c.scalar([](const Point<2> &) { return 2.5; });
  const auto      glin  = c.scalar([](const Point<2> &x) { return 1 + 0.5 * x[0]; });
  const PetscInt  n     = c.ps.numOwned();
  std::vector<double> a(2 * n), b(2 * n), la(n), lb(n), lw(n);
  op.gradient(p.data(), a.data());
  op.weightedGradient(p.data(), g2.data(), b.data());
  op.laplacian(p.data(), 1, la.data());
  op.weightedLaplacian(p.data(), g2.data(), lb.data());
  const auto plin = c.scalar([](const Point<2> &x) { return x[0]; });
  op.weightedLaplacian(plin.data(), glin.data(), lw.data());
  for (PetscInt i = 0; i < n; ++i) {
    EXPECT_NEAR(b[2 * i], 2.5 * a[2 * i], 1e-12);
    if (!c.st.hasLaplacian(i)) continue;
    EXPECT_NEAR(lb[i], 2.5 * la[i], 1e-9);
    if (c.depth(i) > 3 * c.h) {
      EXPECT_NEAR(lw[i], 0.5, 1e-3) << "div((1 + x/2) grad x) = 1/2";
    }
  }
}

TEST(GfdOperators, SingularMomentMatrixIsAnError)
{
  ParticleSet<2> ps;
  for (int k = 0; k < 4; ++k) ps.addOwned(Point<2>(0.1 * k, 0.05 * k), k, Kind::Fluid); // collinear
  NeighborList nl;
  ASSERT_EQ(BuildNeighborList(ps, 1.0, &nl), 0);
  Stencils<2> st;
  PetscCallAbort(PETSC_COMM_SELF, PetscPushErrorHandler(PetscReturnErrorHandler, nullptr));
  const PetscErrorCode ierr = BuildStencils(ps, nl, 0.3, &st);
  PetscCallAbort(PETSC_COMM_SELF, PetscPopErrorHandler());
  EXPECT_EQ(ierr, PETSC_ERR_MAT_LU_ZRPVT);
}
