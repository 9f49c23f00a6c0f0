// Decomposition, migration and halo at 1, 2 and 3 ranks: particles are conserved with their fields,
// ghosts equal their owners and are complete, and a clustered cloud is balanced by METIS.
#include "test_clouds.hpp"
#include <gtest/gtest.h>
#include <algorithm>

using namespace gfdmix;
using gfdmix::test::Hash01;

namespace {

double FieldValue(PetscInt gid, int comp) { return std::sin(0.37 * gid + comp) + 0.001 * gid; }

struct World {
  MPI_Comm comm = PETSC_COMM_WORLD;
  int      rank = 0, size = 1;
  World()
  {
    MPI_Comm_rank(comm, &rank);
    MPI_Comm_size(comm, &size);
  }
};

// Every global id 0..n-1 exists exactly once, and its fields are the ones it was created with.
void ExpectConservedAndIntact(const ParticleSet<2> &ps, int vel, long n)
{
  World               w;
  std::vector<double> mine;
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    mine.push_back(static_cast<double>(ps.gid[i]));
    EXPECT_EQ(ps.data(vel)[2 * i], FieldValue(ps.gid[i], 0));
    EXPECT_EQ(ps.data(vel)[2 * i + 1], FieldValue(ps.gid[i], 1));
  }
  int count = static_cast<int>(mine.size());
  std::vector<int> counts(w.size), displ(w.size + 1, 0);
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, w.comm);
  for (int r = 0; r < w.size; ++r) displ[r + 1] = displ[r] + counts[r];
  std::vector<double> all(displ[w.size]);
  MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), displ.data(), MPI_DOUBLE, w.comm);
  ASSERT_EQ(static_cast<long>(all.size()), n);
  std::sort(all.begin(), all.end());
  for (long g = 0; g < n; ++g) ASSERT_EQ(all[g], static_cast<double>(g));
}

} // namespace

TEST(Decomposition, MigrationConservesParticlesAndFields)
{
  World          w;
  ParticleSet<2> ps;
  int            vel;
  ASSERT_EQ(ps.registerField("velocity", 2, true, &vel), 0);
  const long n = 3000;
  for (long g = w.rank; g < n; g += w.size) {
    ps.addOwned(Point<2>(Hash01(g, 1), Hash01(g, 2)), g, Kind::Fluid);
    PetscInt i              = ps.numOwned() - 1;
    ps.data(vel)[2 * i]     = FieldValue(g, 0);
    ps.data(vel)[2 * i + 1] = FieldValue(g, 1);
  }
  Decomposition<2> decomp;
  Box<2>           box;
  ASSERT_EQ(decomp.setUp(w.comm, box, 0.1), 0);
  ASSERT_EQ(decomp.balance(ps), 0);
  for (int round = 0; round < 3; ++round) {
    ASSERT_EQ(Migrate(decomp, ps), 0);
    ExpectConservedAndIntact(ps, vel, n);
    for (PetscInt i = 0; i < ps.numOwned(); ++i) EXPECT_EQ(decomp.rankOf(ps.x[i]), w.rank);
    // Random displacements of up to a quarter of the box, kept inside it.
    for (PetscInt i = 0; i < ps.numOwned(); ++i)
      for (int d = 0; d < 2; ++d) ps.x[i][d] = std::clamp(ps.x[i][d] + 0.5 * (Hash01(ps.gid[i], 10 + 3 * round + d) - 0.5), 0.0, 1.0);
  }
}

TEST(Decomposition, GhostsAreCompleteAndEqualTheirOwners)
{
  World          w;
  ParticleSet<2> ps;
  int            vel;
  ASSERT_EQ(ps.registerField("velocity", 2, true, &vel), 0);
  test::AddLattice(ps, 40, 0.2, w.rank, w.size);
  const PetscReal    radius = 3 * 0.025;
  Decomposition<2>   decomp;
  Halo<2>            halo;
  ASSERT_EQ(test::Distribute(w.comm, ps, radius, decomp, halo), 0);
  // Owners write a new value; ghosts must see it after a refresh.
  for (PetscInt i = 0; i < ps.numOwned(); ++i)
    for (int c = 0; c < 2; ++c) ps.data(vel)[2 * i + c] = FieldValue(ps.gid[i], c) * 3;
  ASSERT_EQ(halo.refresh(ps, {vel}), 0);
  for (PetscInt g = ps.numOwned(); g < ps.numTotal(); ++g)
    for (int c = 0; c < 2; ++c) ASSERT_EQ(ps.data(vel)[2 * g + c], FieldValue(ps.gid[g], c) * 3);
  // Completeness by brute force: every foreign particle within radius of an owned one is a ghost.
  std::vector<double> mine;
  for (PetscInt i = 0; i < ps.numOwned(); ++i) mine.insert(mine.end(), {ps.x[i][0], ps.x[i][1], double(ps.gid[i])});
  int              count = static_cast<int>(mine.size());
  std::vector<int> counts(w.size), displ(w.size + 1, 0);
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, w.comm);
  for (int r = 0; r < w.size; ++r) displ[r + 1] = displ[r] + counts[r];
  std::vector<double> all(displ[w.size]);
  MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, all.data(), counts.data(), displ.data(), MPI_DOUBLE, w.comm);
  std::vector<PetscInt> ghostIds(ps.gid.begin() + ps.numOwned(), ps.gid.end());
  std::sort(ghostIds.begin(), ghostIds.end());
  EXPECT_TRUE(std::adjacent_find(ghostIds.begin(), ghostIds.end()) == ghostIds.end()) << "a ghost appears twice";
  long needed = 0;
  for (int r = 0; r < w.size; ++r) {
    if (r == w.rank) continue;
    for (int k = displ[r]; k < displ[r + 1]; k += 3) {
      const Point<2> y(all[k], all[k + 1]);
      bool           near = false;
      for (PetscInt i = 0; i < ps.numOwned() && !near; ++i) near = (ps.x[i] - y).norm() < radius;
      if (!near) continue;
      ++needed;
      EXPECT_TRUE(std::binary_search(ghostIds.begin(), ghostIds.end(), static_cast<PetscInt>(all[k + 2]))) << "missing ghost " << all[k + 2];
    }
  }
  if (w.size > 1) {
    EXPECT_GT(needed, 0);
  }
  ASSERT_EQ(halo.destroy(), 0);
}

TEST(Decomposition, ClusteredCloudIsBalanced)
{
  World          w;
  ParticleSet<2> ps;
  const long     n = 20000;
  // 80 % of the particles in a small blob at (0.3, 0.3), the rest uniform: slabs would be far off.
  for (long g = w.rank; g < n; g += w.size) {
    Point<2> x(Hash01(g, 1), Hash01(g, 2));
    if (g % 5 != 0) x = Point<2>(0.3, 0.3) + 0.15 * (x - Point<2>(0.5, 0.5));
    ps.addOwned(x, g, Kind::Fluid);
  }
  Decomposition<2> decomp;
  Box<2>           box;
  ASSERT_EQ(decomp.setUp(w.comm, box, 0.01), 0);
  ASSERT_EQ(decomp.balance(ps), 0);
  ASSERT_EQ(Migrate(decomp, ps), 0);
  PetscReal imbalance;
  ASSERT_EQ(ParticleImbalance(w.comm, ps, &imbalance), 0);
  EXPECT_LE(imbalance, 0.10) << "max/mean - 1 of owned particle counts";
  if (w.rank == 0) std::printf("clustered cloud, %d ranks: particle imbalance %.4f\n", w.size, imbalance);
}
