// Snapshot output: one parallel-HDF5 file per output step holding every owned particle.
#pragma once
#include <gfdmix/core/petsc_compat.hpp>
#include <gfdmix/particles/particle_set.hpp>
#include <string>
#include <vector>

namespace gfdmix {

// One dataset as it sits in the file: N values (ncomp == 1) or an N x ncomp array.
struct SnapshotField {
  std::string name;
  int ncomp = 1; // components as written (a Dim-vector is padded to 3 in 2D)
};

// What the XDMF index needs to describe a snapshot without opening it.
struct SnapshotInfo {
  std::string file;   // file name relative to the output folder, e.g. snapshot_000010.h5
  PetscInt step = 0;
  PetscReal time = 0;
  PetscInt64 numParticles = 0;        // global N
  std::vector<SnapshotField> fields;  // output fields in write order; the writer's own datasets excluded
};

// Components a field has in the file: a Dim-vector is padded to 3 so 2D and 3D files look alike.
template <int Dim>
constexpr int SnapshotComponents(int ncomp)
{
  return ncomp == Dim && Dim < 3 ? 3 : ncomp;
}

// Whether a field name can become a dataset and an XDMF attribute as is: [A-Za-z0-9_.-], not
// starting with '.', and none of the writer's own datasets (position, gid, kind, connectivity).
bool IsValidOutputFieldName(const std::string &name);

// Collective on comm. Writes the owned particles to <dir>/snapshot_<step %06d>.h5: /position
// (N x 3), /gid, /kind, /connectivity (0..N-1, for XDMF readers) and one dataset per output
// field. The file is written as .tmp and renamed once complete, so a failed write never leaves
// a damaged snapshot. Creates dir if needed. info may be NULL. See docs/output-format.md.
template <int Dim>
PetscErrorCode WriteSnapshot(MPI_Comm comm, const std::string &dir, PetscInt step, PetscReal time, const ParticleSet<Dim> &ps, SnapshotInfo *info);

// File name of a step's snapshot, relative to the output folder.
std::string SnapshotFileName(PetscInt step);

// Collective on comm: rank 0 creates dir (mkdir -p) and checks it is writable; every rank
// returns the same PETSC_ERR_FILE_OPEN error naming the folder if not.
PetscErrorCode EnsureOutputDir(MPI_Comm comm, const std::string &dir);

} // namespace gfdmix
