// Restart input: reads a snapshot written by WriteSnapshot back into the particles a scene created.
#pragma once
#include <gfdmix/io/snapshot_writer.hpp>

namespace gfdmix {

// Collective on comm. Overwrites the position and every output field of each owned particle of ps
// with the row of the same gid in the snapshot at `path`, and returns the snapshot's step and time.
// Fields that are not written (wall normals, wall velocities, layer indices) are the scene's own and
// stay as created. It is an error if the snapshot lacks an output field of ps, if its dimension
// differs, or if the gids of the file and of ps are not the same set (a snapshot of another case,
// e.g. another -dx): the message names the file and the first mismatch.
// Every rank reads the gid, position and field datasets whole: O(N) memory per rank, once.
template <int Dim>
PetscErrorCode ReadSnapshot(MPI_Comm comm, const std::string &path, ParticleSet<Dim> &ps, PetscInt *step, PetscReal *time);

// The snapshot a restart argument names: a snapshot file as is, or a folder holding gfdmix.xmf,
// whose newest snapshot is taken. Not collective.
PetscErrorCode ResolveRestartFile(const std::string &arg, std::string *file);

} // namespace gfdmix
