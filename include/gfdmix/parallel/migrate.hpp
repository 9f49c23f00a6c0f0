// Migration: hands every owned particle to the rank that owns its cell.
#pragma once
#include <gfdmix/parallel/decomposition.hpp>

namespace gfdmix {

// Drops ghosts, sends leaving particles with all their fields, appends arrivals. Owned particles are
// then sorted by global id, so the local order does not depend on the history of moves. Collective.
template <int Dim>
PetscErrorCode Migrate(const Decomposition<Dim> &decomp, ParticleSet<Dim> &ps);

} // namespace gfdmix
