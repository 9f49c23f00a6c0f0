// ParticleSet: field registry, packing round trip, owned/ghost bookkeeping.
#include <gfdmix/particles/particle_set.hpp>
#include <gtest/gtest.h>

using namespace gfdmix;

TEST(ParticleSet, FieldsArePerParticleAndPackRoundTrips)
{
  ParticleSet<2> ps;
  int            vel = -1, p = -1, again = -1;
  ASSERT_EQ(ps.registerField("velocity", 2, true, &vel), 0);
  ASSERT_EQ(ps.registerField("pressure", 1, true, &p), 0);
  ASSERT_EQ(ps.registerField("velocity", 2, true, &again), 0);
  EXPECT_EQ(vel, again);
  EXPECT_FALSE(ps.hasField("alpha_s")); // nothing allocated for a field nobody registered
  for (int i = 0; i < 5; ++i) {
    ps.addOwned(Point<2>(0.1 * i, 0.2 * i), 100 + i, Kind::Fluid);
    ps.data(vel)[2 * i]     = i;
    ps.data(vel)[2 * i + 1] = -i;
    ps.data(p)[i]           = 3.5 * i;
  }
  EXPECT_EQ(ps.field(vel).v.size(), 10u);
  std::vector<double> buf(ps.packedSize());
  EXPECT_EQ(ps.packedSize(), 2 + 2 + 2 + 1);
  ps.pack(3, buf.data());
  ps.resize(5, 1); // one ghost
  EXPECT_EQ(ps.numGhost(), 1);
  ps.unpack(5, buf.data());
  EXPECT_EQ(ps.gid[5], 103);
  EXPECT_DOUBLE_EQ(ps.x[5][1], 0.6);
  EXPECT_DOUBLE_EQ(ps.data(vel)[11], -3.0);
  EXPECT_DOUBLE_EQ(ps.data(p)[5], 10.5);
  ps.clearGhosts();
  EXPECT_EQ(ps.numTotal(), 5);
}

TEST(ParticleSet, RejectsInconsistentRegistration)
{
  ParticleSet<3> ps;
  PetscCallAbort(PETSC_COMM_SELF, PetscPushErrorHandler(PetscReturnErrorHandler, nullptr));
  EXPECT_EQ(ps.registerField("velocity", 3, true, nullptr), 0);
  EXPECT_NE(ps.registerField("velocity", 2, true, nullptr), 0);
  EXPECT_NE(ps.registerField("bad", 0, true, nullptr), 0);
  PetscCallAbort(PETSC_COMM_SELF, PetscPopErrorHandler());
}
