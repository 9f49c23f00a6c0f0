// XDMF 3 index over the snapshot files: one Temporal Collection that ParaView opens as a time series.
#pragma once
#include <gfdmix/io/snapshot_writer.hpp>
#include <string>
#include <vector>

namespace gfdmix {

class XdmfSeries {
public:
  static constexpr const char *kFileName = "gfdmix.xmf";

  // Collective on comm. Records the snapshot under `time` and has rank 0 rewrite <dir>/gfdmix.xmf
  // through a temporary file and a rename, so readers never see a half-written index. Entries
  // at or after `time` (or for the same file) are dropped first: after a restart the series
  // continues from the restart time instead of holding the abandoned run's later steps.
  PetscErrorCode append(MPI_Comm comm, const std::string &dir, PetscReal time, const SnapshotInfo &info);

  // Rebuilds the entries from an existing <dir>/gfdmix.xmf written by this class (for restarts).
  // A missing file gives an empty series; an unreadable one is an error. Not collective: every
  // rank reads the file itself, so call it on all ranks before the next append() rewrites it.
  PetscErrorCode load(const std::string &dir);

  const std::vector<SnapshotInfo> &entries() const { return entries_; }

private:
  std::vector<SnapshotInfo> entries_;
};

} // namespace gfdmix
