// Restart: a run stopped at a snapshot and continued with -restart (on the same ranks, or on one
// rank) ends where the uninterrupted run ends, to round-off; the XDMF series goes on from the
// restart time; a snapshot of another case is refused with a message instead of being read into
// the wrong particles.
#include <gfdmix/app/simulation.hpp>
#include <gfdmix/io/xdmf_series.hpp>
#include <gtest/gtest.h>
#include <string>

using namespace gfdmix;

namespace {

// A fixed step, so the restarted run takes the same steps (the adaptive step reads the last
// correction's acceleration, which a snapshot does not hold).
const std::string kCase = "-scene cavity -re 100 -dx 0.05 -dt 0.005 -output_interval 0.1 -monitor_interval 1000 -ppe_ksp_rtol 1e-12";

PetscErrorCode RunCase(const std::string &extra, std::vector<double> *state, MPI_Comm comm = PETSC_COMM_WORLD)
{
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsClear(nullptr));
  PetscCall(PetscOptionsInsertString(nullptr, (kCase + " " + extra).c_str()));
  Simulation<2> sim;
  PetscCall(sim.setUp(comm));
  PetscCall(sim.run());
  if (state) PetscCall(sim.gatherState(state));
  PetscCall(sim.destroy());
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

TEST(Restart, ContinuedRunEqualsUninterruptedRun)
{
  std::vector<double> whole, continued;
  ASSERT_EQ(RunCase("-t_end 0.2 -output_dir test_restart_whole", &whole), 0);
  ASSERT_EQ(RunCase("-t_end 0.1 -output_dir test_restart_split", nullptr), 0);
  ASSERT_EQ(RunCase("-t_end 0.2 -output_dir test_restart_split -restart test_restart_split", &continued), 0);
  ASSERT_EQ(whole.size(), continued.size());
  double diff = 0;
  for (size_t k = 0; k < whole.size(); ++k) diff = std::max(diff, std::abs(whole[k] - continued[k]));
  PetscPrintf(PETSC_COMM_WORLD, "max |restarted - uninterrupted| over positions, velocities, pressures at t = 0.2: %.3e\n", diff);
  EXPECT_LT(diff, 1e-9) << "round-off only: KSP rtol is 1e-12";
  XdmfSeries series;
  ASSERT_EQ(series.load("test_restart_split"), 0);
  ASSERT_EQ(series.entries().size(), 3u) << "t = 0, 0.1 (the restart) and 0.2";
  EXPECT_NEAR(series.entries().back().time, 0.2, 1e-12);
  EXPECT_EQ(series.entries().back().step, 40);
  // A snapshot written on every rank continues on one rank just as well.
  int rank, size;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  double serial = 0;
  if (size > 1 && rank == 0) {
    std::vector<double> one;
    ASSERT_EQ(RunCase("-t_end 0.2 -output_dir test_restart_serial -restart test_restart_split/snapshot_000020.h5", &one, PETSC_COMM_SELF), 0);
    ASSERT_EQ(one.size(), whole.size());
    for (size_t k = 0; k < whole.size(); ++k) serial = std::max(serial, std::abs(whole[k] - one[k]));
    std::printf("max |restarted on 1 rank - uninterrupted on %d| at t = 0.2: %.3e\n", size, serial);
  }
  MPI_Bcast(&serial, 1, MPI_DOUBLE, 0, PETSC_COMM_WORLD);
  EXPECT_LT(serial, 1e-9);
}

TEST(Restart, SnapshotOfAnotherCaseIsRefused)
{
  ASSERT_EQ(RunCase("-t_end 0.005 -output_dir test_restart_other", nullptr), 0);
  PetscCallAbort(PETSC_COMM_WORLD, PetscPushErrorHandler(PetscReturnErrorHandler, nullptr));
  const PetscErrorCode ierr = RunCase("-t_end 0.01 -dx 0.1 -output_dir test_restart_other_dx -restart test_restart_other", nullptr);
  PetscCallAbort(PETSC_COMM_WORLD, PetscPopErrorHandler());
  EXPECT_EQ(ierr, PETSC_ERR_FILE_UNEXPECTED);
}

// A run with `opts` continued from its own snapshot at t = 0.1 ends at t = 0.2 where the
// uninterrupted run does; continued from a snapshot of `other` (written without the field that
// `opts` reads, which falls back to another dataset) it is read without error and ends elsewhere.
static void CheckContinuedRunWithAField(const std::string &opts, const std::string &other, const std::string &tag)
{
  const std::string   dir = "test_restart_" + tag;
  std::vector<double> whole, continued, fromOther;
  ASSERT_EQ(RunCase(opts + " -t_end 0.2 -output_dir " + dir + "_whole", &whole), 0);
  ASSERT_EQ(RunCase(opts + " -t_end 0.1 -output_dir " + dir + "_split", nullptr), 0);
  ASSERT_EQ(RunCase(opts + " -t_end 0.2 -output_dir " + dir + "_split -restart " + dir + "_split", &continued), 0);
  ASSERT_EQ(RunCase(other + " -t_end 0.1 -output_dir " + dir + "_other", nullptr), 0);
  ASSERT_EQ(RunCase(opts + " -t_end 0.2 -output_dir " + dir + "_other -restart " + dir + "_other", &fromOther), 0);
  ASSERT_EQ(whole.size(), continued.size());
  ASSERT_EQ(whole.size(), fromOther.size());
  double diff = 0, away = 0;
  for (size_t k = 0; k < whole.size(); ++k) diff = std::max(diff, std::abs(whole[k] - continued[k])), away = std::max(away, std::abs(whole[k] - fromOther[k]));
  PetscPrintf(PETSC_COMM_WORLD, "%s: max |restarted - uninterrupted| at t = 0.2: %.3e; from a snapshot of [%s]: %.3e\n", tag.c_str(), diff, other.c_str(), away);
  EXPECT_LT(diff, 1e-9) << "positions, velocities, pressures";
  EXPECT_GT(away, 1e-9) << "the other run is another state, read without error";
}

// -dummy_tangential_curvature_pressure predictor: the next step's dummies read the field
// balance_pressure, which the snapshot holds; a snapshot written without it (another wall closure)
// continues from its pressure instead.
TEST(Restart, BalancePressureContinuedRunEqualsUninterruptedRun)
{
  const std::string full = "-eulerian -eulerian_convection remesh -dummy_tangential_curvature_source pressure";
  CheckContinuedRunWithAField(full + " -dummy_tangential_curvature_pressure predictor", full, "bal");
}

// The remeshed step's relaxation reads what each PPE row left after the last projection: it is
// written (`relaxed_divergence`); a snapshot of the unrelaxed run continues from its `divergence`.
TEST(Restart, RelaxedDivergenceContinuedRunEqualsUninterruptedRun)
{
  const std::string plain = "-eulerian -eulerian_convection remesh -singular_subtraction";
  CheckContinuedRunWithAField(plain + " -ppe_divergence_relaxation 0.05", plain, "rel");
}

// The two-phase cavity: the solid fraction and the acceleration the drift reads come back from the
// snapshot, so the continued run ends where the uninterrupted one does, solid fraction included.
TEST(Restart, MixtureContinuedRunEqualsUninterruptedRun)
{
  const std::string   mix = "-mixture -mix_c0 0.02 ";
  std::vector<double> whole, continued;
  ASSERT_EQ(RunCase(mix + "-t_end 0.2 -output_dir test_restart_mix_whole", &whole), 0);
  ASSERT_EQ(RunCase(mix + "-t_end 0.1 -output_dir test_restart_mix_split", nullptr), 0);
  ASSERT_EQ(RunCase(mix + "-t_end 0.2 -output_dir test_restart_mix_split -restart test_restart_mix_split", &continued), 0);
  ASSERT_EQ(whole.size(), continued.size());
  double diff = 0;
  for (size_t k = 0; k < whole.size(); ++k) diff = std::max(diff, std::abs(whole[k] - continued[k]));
  EXPECT_LT(diff, 1e-9) << "positions, velocities, pressures";
  std::vector<double> a0, a1;
  for (const char *dir : {"test_restart_mix_whole", "test_restart_mix_split"}) {
    PetscOptionsClear(nullptr);
    PetscOptionsInsertString(nullptr, (kCase + " " + mix + "-t_end 0.2 -output_dir /tmp/unused -restart " + dir).c_str());
    Simulation<2> sim;
    ASSERT_EQ(sim.setUp(PETSC_COMM_WORLD), 0);
    ASSERT_EQ(sim.gatherState(a0.empty() ? &a0 : &a1, "solid_fraction"), 0);
    ASSERT_EQ(sim.destroy(), 0);
  }
  ASSERT_EQ(a0.size(), a1.size());
  double da = 0, moved = 0;
  for (size_t k = 1; k < a0.size(); k += 2) da = std::max(da, std::abs(a0[k] - a1[k])), moved = std::max(moved, std::min(a0[k], 0.5 - a0[k]));
  PetscPrintf(PETSC_COMM_WORLD, "mixture: max |restarted - uninterrupted| at t = 0.2: state %.3e, solid fraction %.3e\n", diff, da);
  EXPECT_GT(moved, 1e-6) << "the solid fraction changed from its initial 0 | 0.5";
  EXPECT_LT(da, 1e-12);
}
