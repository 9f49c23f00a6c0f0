// Cell-list neighbour search against brute force, serial and across ranks (owned + ghosts).
#include "test_clouds.hpp"
#include <gtest/gtest.h>
#include <algorithm>

using namespace gfdmix;
using gfdmix::test::Hash01;

TEST(NeighborList, MatchesBruteForceOnRandomCloud)
{
  MPI_Comm comm = PETSC_COMM_WORLD;
  int      rank, size;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  const long n = 2500;
  // Every rank knows the whole cloud for the brute-force reference.
  std::vector<Point<2>> all(n);
  for (long g = 0; g < n; ++g) all[g] = Point<2>(Hash01(g, 5), Hash01(g, 6));
  ParticleSet<2> ps;
  for (long g = rank; g < n; g += size) ps.addOwned(all[g], g, Kind::Fluid);
  const PetscReal  radius = 0.061;
  Decomposition<2> decomp;
  Halo<2>          halo;
  ASSERT_EQ(test::Distribute(comm, ps, radius, decomp, halo), 0);
  NeighborList nl;
  ASSERT_EQ(BuildNeighborList(ps, radius, &nl), 0);
  long pairs = 0;
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    std::vector<PetscInt> found, expected;
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) found.push_back(ps.gid[nl.index[k]]);
    for (long g = 0; g < n; ++g)
      if (g != ps.gid[i] && (all[g] - ps.x[i]).norm() < radius) expected.push_back(g);
    EXPECT_TRUE(std::is_sorted(found.begin(), found.end())) << "rows are sorted by global id";
    std::sort(found.begin(), found.end());
    ASSERT_EQ(found, expected) << "particle " << ps.gid[i];
    pairs += static_cast<long>(found.size());
  }
  // Owned/ghost split used for exact preallocation agrees with the list.
  std::vector<PetscInt> nd, no;
  nl.countOwnedGhost(ps.numOwned(), nd, no);
  long sum = 0;
  for (PetscInt i = 0; i < ps.numOwned(); ++i) sum += nd[i] + no[i];
  EXPECT_EQ(sum, static_cast<long>(nl.index.size()));
  long total = 0;
  MPI_Allreduce(&pairs, &total, 1, MPI_LONG, MPI_SUM, comm);
  EXPECT_GT(total, n * 20); // about pi r^2 n = 29 neighbours each
  ASSERT_EQ(halo.destroy(), 0);
}
