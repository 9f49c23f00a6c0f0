// PPE with a manufactured pressure, at 1 and 2 ranks: (1) a discrete right-hand side A p_e is
// solved back to p_e (assembly, parallel numbering, the compatibility source); (2) the analytic
// Laplacian of p_e = cos(pi x) cos(pi y) (n . grad p_e = 0 on the cavity walls) gives a solution
// that converges to p_e as dx halves.
#include "test_cavity_cloud.hpp"
#include <gfdmix/solver/projection.hpp>
#include <gtest/gtest.h>

using namespace gfdmix;

namespace {

struct PpeCase {
  test::CavityCloud     cloud;
  CavityScene          &scene = cloud.scene;
  ParticleSet<2>       &ps    = cloud.ps;
  Halo<2>              &halo  = cloud.halo;
  NeighborList         &nl    = cloud.nl;
  Stencils<2>          &st    = cloud.st;
  Projection<2>         ppe;
  std::vector<PetscInt> rows;

  // fitGradient: the Neumann rows take the quadratic fit's gradient, as with the shipped
  // -projection_gradient fit (the simulation builds its stencils that way).
  PetscErrorCode setUp(double dx, const char *variant = "", bool fitGradient = false)
  {
    PetscFunctionBeginUser;
    char opts[128];
    PetscCall(PetscSNPrintf(opts, sizeof(opts), "-dx %g -ppe_ksp_rtol 1e-12 -ppe_warm_start 0", dx));
    PetscCall(PetscOptionsClear(nullptr));
    PetscCall(PetscOptionsInsertString(nullptr, opts));
    PetscCall(PetscOptionsInsertString(nullptr, variant));
    PetscCall(cloud.build(PETSC_COMM_WORLD));
    if (fitGradient) {
      PetscCall(BuildStencils(ps, nl, scene.smoothingLength(), &st, 1, true, cloud.hField()));
      st.gradientFromFit = true;
    }
    PetscCall(ppe.setUp(PETSC_COMM_WORLD));
    ppe.setWallLayers(ps.fieldIndex("wall_layer"), scene.wallLayers());
    PetscCall(halo.globalIndices(PETSC_COMM_WORLD, &rows));
    GfdOperators<2> op(ps, st);
    PetscCall(ppe.assemble(ps, st, op, rows, ps.fieldIndex("normal"), nullptr, scene.pinnedParticle(), true));
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  ~PpeCase() { (void)ppe.destroy(); }
  // Value of the solution at the reference particle (the gauge), collective.
  double atReference(const std::vector<double> &p) const
  {
    double v = 0, all = 0;
    for (PetscInt i = 0; i < ps.numOwned(); ++i)
      if (ps.gid[i] == scene.pinnedParticle()) v = p[i];
    MPI_Allreduce(&v, &all, 1, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
    return all;
  }
};

double Exact(const Point<2> &x) { return std::cos(M_PI * x[0]) * std::cos(M_PI * x[1]); }

} // namespace

TEST(PpeManufactured, DiscreteRightHandSideIsSolvedExactly)
{
  PpeCase c;
  ASSERT_EQ(c.setUp(0.05), 0);
  const PetscInt n = c.ps.numOwned();
  Vec            pe, b;
  ASSERT_EQ(MatCreateVecs(c.ppe.matrix(), &pe, &b), 0);
  for (PetscInt i = 0; i < n; ++i) ASSERT_EQ(VecSetValue(pe, c.rows[i], Exact(c.ps.x[i]), INSERT_VALUES), 0);
  ASSERT_EQ(VecAssemblyBegin(pe), 0);
  ASSERT_EQ(VecAssemblyEnd(pe), 0);
  ASSERT_EQ(MatMult(c.ppe.matrix(), pe, b), 0); // the singular matrix: b is compatible by construction
  const PetscScalar *bv;
  std::vector<double> rhs(n), p(n, 0.0);
  ASSERT_EQ(VecGetArrayRead(b, &bv), 0);
  std::copy(bv, bv + n, rhs.begin());
  ASSERT_EQ(VecRestoreArrayRead(b, &bv), 0);
  SolveStats stats;
  ASSERT_EQ(c.ppe.solve(rhs.data(), p.data(), &stats), 0);
  EXPECT_GE(stats.reason, 0);
  double pe0 = 0, loc = 0, err = 0;
  std::vector<double> exact(n);
  for (PetscInt i = 0; i < n; ++i) exact[i] = Exact(c.ps.x[i]);
  pe0 = c.atReference(exact);
  for (PetscInt i = 0; i < n; ++i) loc = std::max(loc, std::abs(p[i] - (exact[i] - pe0)));
  MPI_Allreduce(&loc, &err, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
  EXPECT_LT(err, 1e-7) << "max |p - p_e| with a compatible right-hand side";
  EXPECT_LT(std::abs(stats.source), 1e-6) << "no compatibility source is needed";
  VecDestroy(&pe);
  VecDestroy(&b);
}

// The wall closure is n . grad p = g through the GFD gradient at the outer dummy particles, whose
// stencils are one-sided. With the renormalised gradient (eq. 9, exact for linear fields) it is
// first order, and so is the pressure: measured order 0.76 with Laplacian rows on the inner dummy
// layers (the default, for the Krylov solver's sake) and 0.96 with Neumann rows on every dummy
// layer. With the quadratic fit's gradient (the shipped -projection_gradient fit) it is second
// order: 2.13, and 23x smaller at dx = 0.05 (docs/walls.md).
void CheckAnalyticConvergence(const char *variant, double minOrder, bool fitGradient = false)
{
  std::vector<double> errs;
  for (double dx : {0.1, 0.05, 0.025}) {
    PpeCase c;
    ASSERT_EQ(c.setUp(dx, variant, fitGradient), 0);
    const PetscInt      n = c.ps.numOwned();
    const int           nrm = c.ps.fieldIndex("normal");
    std::vector<double> rhs(n), p(n, 0.0), exact(n);
    for (PetscInt i = 0; i < n; ++i) {
      const Point<2> &x = c.ps.x[i];
      exact[i]          = Exact(x);
      if (c.ppe.laplacianRow(c.ps, i)) rhs[i] = -2 * M_PI * M_PI * Exact(x);
      else {
        // n . grad p_e, scaled by 1/h like the Neumann rows.
        const Point<2> g(-M_PI * std::sin(M_PI * x[0]) * std::cos(M_PI * x[1]), -M_PI * std::cos(M_PI * x[0]) * std::sin(M_PI * x[1]));
        rhs[i] = (c.ps.data(nrm)[2 * i] * g[0] + c.ps.data(nrm)[2 * i + 1] * g[1]) / c.st.h;
      }
    }
    SolveStats stats;
    ASSERT_EQ(c.ppe.solve(rhs.data(), p.data(), &stats), 0);
    EXPECT_GE(stats.reason, 0);
    // Compare up to the constant: remove the mean difference over fluid particles.
    double loc[2] = {0, 0}, glob[2];
    for (PetscInt i = 0; i < n; ++i)
      if (isFluid(c.ps.kind[i])) {
        loc[0] += p[i] - exact[i];
        loc[1] += 1;
      }
    MPI_Allreduce(loc, glob, 2, MPI_DOUBLE, MPI_SUM, PETSC_COMM_WORLD);
    const double shift = glob[0] / glob[1];
    double       e = 0, eAll = 0;
    for (PetscInt i = 0; i < n; ++i)
      if (isFluid(c.ps.kind[i])) e = std::max(e, std::abs(p[i] - shift - exact[i]));
    MPI_Allreduce(&e, &eAll, 1, MPI_DOUBLE, MPI_MAX, PETSC_COMM_WORLD);
    errs.push_back(eAll);
    PetscPrintf(PETSC_COMM_WORLD, "dx %.4f: max |p - p_e| on fluid particles %.3e, source %.2e, %" PetscInt_FMT " iterations\n", dx, eAll, (double)stats.source,
                stats.iterations);
  }
  const double order = std::log2(errs[1] / errs[2]);
  PetscPrintf(PETSC_COMM_WORLD, "[%s] observed order %.2f\n", variant, order);
  EXPECT_LT(errs[1], errs[0]);
  EXPECT_LT(errs[2], errs[1]);
  EXPECT_GT(order, minOrder);
}

TEST(PpeManufactured, AnalyticRightHandSideConverges) { CheckAnalyticConvergence("-ppe_inner_dummy_laplacian 1", 0.7); }
TEST(PpeManufactured, AnalyticRightHandSideConvergesAtSecondOrderWithTheFitGradient) { CheckAnalyticConvergence("-ppe_inner_dummy_laplacian 1", 1.9, true); }
TEST(PpeManufactured, AnalyticRightHandSideConvergesNeumannOnAllDummies) { CheckAnalyticConvergence("-ppe_inner_dummy_laplacian 0 -ppe_ksp_type gmres -ppe_ksp_gmres_restart 200", 0.9); }
