// Parallel-HDF5 snapshot writer: every rank writes its owned particles as one contiguous row
// slice of each dataset, in collective transfers, so the file is one global array per quantity.
#include <gfdmix/core/log_events.hpp>
#include <gfdmix/io/snapshot_writer.hpp>
#include "h5_id.hpp"
#include <cctype>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <numeric>
#include <system_error>
#include <unistd.h>

namespace gfdmix {
namespace {

// This rank's rows [offset, offset + count) of the N = total rows of every dataset.
struct Slab {
  hsize_t offset = 0, count = 0, total = 0;
};

// Creates dataset `name` (N values if ncols == 0, else N x ncols) and writes this rank's rows.
PetscErrorCode WriteRows(hid_t file, hid_t dxpl, const std::string &path, const char *name, hid_t fileType, hid_t memType, int ncols, const Slab &s,
                         const void *buf)
{
  PetscFunctionBeginUser;
  const int rank = ncols > 0 ? 2 : 1;
  const hsize_t dims[2] = {s.total, static_cast<hsize_t>(ncols)}, start[2] = {s.offset, 0}, count[2] = {s.count, static_cast<hsize_t>(ncols)};
  H5Id fspace(H5Screate_simple(rank, dims, nullptr), H5Sclose);
  PetscCheck(fspace.ok(), PETSC_COMM_SELF, PETSC_ERR_LIB, "HDF5: cannot create the file space of dataset /%s in %s", name, path.c_str());
  H5Id dset(H5Dcreate2(file, name, fileType, fspace.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Dclose);
  PetscCheck(dset.ok(), PETSC_COMM_SELF, PETSC_ERR_LIB, "HDF5: cannot create dataset /%s in %s", name, path.c_str());
  H5Id mspace(H5Screate_simple(rank, count, nullptr), H5Sclose);
  PetscCheck(mspace.ok(), PETSC_COMM_SELF, PETSC_ERR_LIB, "HDF5: cannot create the memory space of dataset /%s in %s", name, path.c_str());
  herr_t e;
  if (s.count > 0) e = H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start, nullptr, count, nullptr);
  else e = (H5Sselect_none(fspace.get()) < 0 || H5Sselect_none(mspace.get()) < 0) ? -1 : 0;
  PetscCheck(e >= 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "HDF5: cannot select rows %llu..+%llu of dataset /%s in %s", (unsigned long long)s.offset,
             (unsigned long long)s.count, name, path.c_str());
  // A rank without particles still joins the collective write with an empty selection; HDF5
  // rejects a null buffer in some versions even then, so hand it a valid dummy address. An empty
  // dataset (N = 0 on every rank, so all skip together) has no storage and HDF5 1.10 fails
  // writing nothing to it.
  static const double dummy = 0;
  if (s.total > 0) {
    e = H5Dwrite(dset.get(), memType, mspace.get(), fspace.get(), dxpl, s.count > 0 ? buf : &dummy);
    PetscCheck(e >= 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "HDF5: cannot write dataset /%s in %s", name, path.c_str());
  }
  PetscCheck(dset.release() >= 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "HDF5: cannot close dataset /%s in %s", name, path.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Scalar attribute on the root group; every rank passes the same value (metadata is collective).
PetscErrorCode WriteAttr(hid_t file, const std::string &path, const char *name, hid_t fileType, hid_t memType, const void *value)
{
  PetscFunctionBeginUser;
  H5Id space(H5Screate(H5S_SCALAR), H5Sclose);
  PetscCheck(space.ok(), PETSC_COMM_SELF, PETSC_ERR_LIB, "HDF5: cannot create the space of attribute %s in %s", name, path.c_str());
  H5Id attr(H5Acreate2(file, name, fileType, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  PetscCheck(attr.ok(), PETSC_COMM_SELF, PETSC_ERR_LIB, "HDF5: cannot create attribute %s in %s", name, path.c_str());
  PetscCheck(H5Awrite(attr.get(), memType, value) >= 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "HDF5: cannot write attribute %s in %s", name, path.c_str());
  PetscCheck(attr.release() >= 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "HDF5: cannot close attribute %s in %s", name, path.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

// Collective: writes the complete file at `path` and closes it.
template <int Dim>
PetscErrorCode WriteFile(MPI_Comm comm, const std::string &path, PetscInt step, PetscReal time, const ParticleSet<Dim> &ps, const std::vector<int> &out,
                         const Slab &slab)
{
  const size_t n = slab.count;
  PetscFunctionBeginUser;
  H5Id fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  PetscCheck(fapl.ok() && H5Pset_fapl_mpio(fapl.get(), comm, MPI_INFO_NULL) >= 0, PETSC_COMM_SELF, PETSC_ERR_LIB, "HDF5: cannot set up MPI-IO access for %s",
             path.c_str());
  // Collective metadata I/O: otherwise every rank reads and writes the same metadata itself.
  PetscCheck(H5Pset_all_coll_metadata_ops(fapl.get(), true) >= 0 && H5Pset_coll_metadata_write(fapl.get(), true) >= 0, PETSC_COMM_SELF, PETSC_ERR_LIB,
             "HDF5: cannot enable collective metadata for %s", path.c_str());
  H5Id file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
  PetscCheck(file.ok(), PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "HDF5: cannot create %s", path.c_str());
  H5Id dxpl(H5Pcreate(H5P_DATASET_XFER), H5Pclose);
  PetscCheck(dxpl.ok() && H5Pset_dxpl_mpio(dxpl.get(), H5FD_MPIO_COLLECTIVE) >= 0, PETSC_COMM_SELF, PETSC_ERR_LIB,
             "HDF5: cannot request collective transfers for %s", path.c_str());

  const double t = time;
  const int64_t st = step, nglob = static_cast<int64_t>(slab.total);
  const int dim = Dim;
  PetscCall(WriteAttr(file.get(), path, "time", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &t));
  PetscCall(WriteAttr(file.get(), path, "step", H5T_STD_I64LE, H5T_NATIVE_INT64, &st));
  PetscCall(WriteAttr(file.get(), path, "dim", H5T_STD_I32LE, H5T_NATIVE_INT, &dim));
  PetscCall(WriteAttr(file.get(), path, "num_particles", H5T_STD_I64LE, H5T_NATIVE_INT64, &nglob));

  // Owned particles are the first n entries of every array, so scalar data can go out in place;
  // positions and Dim-vectors are padded to 3 columns in a staging buffer.
  std::vector<double> buf(3 * n);
  for (size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) buf[3 * i + d] = d < Dim ? ps.x[i][d] : 0.0;
  PetscCall(WriteRows(file.get(), dxpl.get(), path, "position", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, 3, slab, buf.data()));
  std::vector<int64_t> gid(ps.gid.begin(), ps.gid.begin() + n);
  PetscCall(WriteRows(file.get(), dxpl.get(), path, "gid", H5T_STD_I64LE, H5T_NATIVE_INT64, 0, slab, gid.data()));
  PetscCall(WriteRows(file.get(), dxpl.get(), path, "kind", H5T_STD_I32LE, H5T_NATIVE_INT, 0, slab, ps.kind.data()));
  // ParaView's Xdmf3 readers build cells only from explicit connectivity: without it a Polyvertex
  // grid loads with zero cells and draws nothing. Row r of the file is vertex r.
  std::vector<int64_t> conn(n);
  std::iota(conn.begin(), conn.end(), static_cast<int64_t>(slab.offset));
  PetscCall(WriteRows(file.get(), dxpl.get(), path, "connectivity", H5T_STD_I64LE, H5T_NATIVE_INT64, 0, slab, conn.data()));
  for (int f : out) {
    const Field &fld = ps.field(f);
    const int wc = SnapshotComponents<Dim>(fld.ncomp);
    const double *src = fld.v.data();
    if (wc != fld.ncomp) {
      for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < wc; ++c) buf[wc * i + c] = c < fld.ncomp ? fld.v[fld.ncomp * i + c] : 0.0;
      src = buf.data();
    }
    PetscCall(WriteRows(file.get(), dxpl.get(), path, fld.name.c_str(), H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, wc == 1 ? 0 : wc, slab, src));
  }
  // Closing flushes the last buffered data, so its failure is a failed write too.
  PetscCheck(file.release() >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "HDF5: cannot close %s", path.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

bool IsValidOutputFieldName(const std::string &name)
{
  if (name.empty() || name[0] == '.' || name == "position" || name == "gid" || name == "kind" || name == "connectivity") return false;
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
  return true;
}

std::string SnapshotFileName(PetscInt step)
{
  char name[64];
  std::snprintf(name, sizeof(name), "snapshot_%06lld.h5", static_cast<long long>(step));
  return name;
}

PetscErrorCode EnsureOutputDir(MPI_Comm comm, const std::string &dir)
{
  PetscMPIInt rank;
  int err[2] = {0, 0}; // {errno, 1 = cannot create, 2 = not writable}
  PetscFunctionBeginUser;
  PetscCheck(!dir.empty(), comm, PETSC_ERR_ARG_WRONG, "The output folder name is empty");
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  // One rank touches the file system so the ranks cannot race each other creating the folder.
  if (rank == 0) {
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) err[0] = ec.value(), err[1] = 1;
    else if (!std::filesystem::is_directory(dir, ec)) err[0] = ENOTDIR, err[1] = 1;
    else if (access(dir.c_str(), W_OK | X_OK) != 0) err[0] = errno, err[1] = 2;
  }
  PetscCallMPI(MPI_Bcast(err, 2, MPI_INT, 0, comm));
  PetscCheck(err[1] != 1, comm, PETSC_ERR_FILE_OPEN, "Cannot create output folder %s: %s", dir.c_str(), std::strerror(err[0]));
  PetscCheck(err[1] != 2, comm, PETSC_ERR_FILE_OPEN, "Output folder %s is not writable: %s", dir.c_str(), std::strerror(err[0]));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode WriteSnapshot(MPI_Comm comm, const std::string &dir, PetscInt step, PetscReal time, const ParticleSet<Dim> &ps, SnapshotInfo *info)
{
  const LogEvents *ev;
  PetscMPIInt rank;
  std::vector<int> out;
  SnapshotInfo res;
  PetscFunctionBeginUser;
  PetscCheck(step >= 0, comm, PETSC_ERR_ARG_OUTOFRANGE, "Snapshot step %" PetscInt_FMT " is negative", step);
  // The registry is identical on every rank, so these checks fail everywhere or nowhere.
  for (int f = 0; f < ps.numFields(); ++f) {
    const Field &fld = ps.field(f);
    if (!fld.output) continue;
    PetscCheck(IsValidOutputFieldName(fld.name), comm, PETSC_ERR_ARG_WRONG,
               "Output field name '%s' cannot be a snapshot dataset: use [A-Za-z0-9_.-], not starting with '.', and not position/gid/kind/connectivity",
               fld.name.c_str());
    out.push_back(f);
    res.fields.push_back({fld.name, SnapshotComponents<Dim>(fld.ncomp)});
  }
  PetscCall(EnsureOutputDir(comm, dir));
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->write, 0, 0, 0, 0));

  int64_t nloc = ps.numOwned(), offset = 0, nglob = 0;
  PetscCallMPI(MPI_Exscan(&nloc, &offset, 1, MPIU_INT64, MPI_SUM, comm));
  if (rank == 0) offset = 0; // MPI_Exscan leaves rank 0's result undefined
  PetscCallMPI(MPI_Allreduce(&nloc, &nglob, 1, MPIU_INT64, MPI_SUM, comm));
  Slab slab;
  slab.offset = static_cast<hsize_t>(offset), slab.count = static_cast<hsize_t>(nloc), slab.total = static_cast<hsize_t>(nglob);

  // Write under a temporary name and rename only a complete file: a crash or error mid-write
  // leaves at most a stray .tmp, never a truncated snapshot and never a touched earlier one.
  res.file = SnapshotFileName(step);
  const std::string final = dir + "/" + res.file, tmp = final + ".tmp";
  const PetscErrorCode ierr = WriteFile<Dim>(comm, tmp, step, time, ps, out, slab);
  // The reduction is the barrier between every rank's close and the rename, and it keeps rank 0
  // from publishing a file another rank failed to write.
  int bad = ierr != PETSC_SUCCESS, anyBad = 0, renameErr = 0;
  PetscCallMPI(MPI_Allreduce(&bad, &anyBad, 1, MPI_INT, MPI_MAX, comm));
  if (rank == 0) {
    if (anyBad) unlink(tmp.c_str()); // best effort; unlink never removes a folder in the way
    else if (std::rename(tmp.c_str(), final.c_str()) != 0) renameErr = errno;
  }
  PetscCallMPI(MPI_Bcast(&renameErr, 1, MPI_INT, 0, comm));
  PetscCall(PetscLogEventEnd(ev->write, 0, 0, 0, 0));
  PetscCall(ierr);
  PetscCheck(!anyBad, PETSC_COMM_SELF, PETSC_ERR_FILE_WRITE, "Snapshot %s not written: the write failed on another rank", final.c_str());
  PetscCheck(!renameErr, comm, PETSC_ERR_FILE_WRITE, "Cannot rename %s to %s: %s", tmp.c_str(), final.c_str(), std::strerror(renameErr));
  if (info) {
    res.step         = step;
    res.time         = time;
    res.numParticles = nglob;
    *info            = std::move(res);
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

template PetscErrorCode WriteSnapshot<2>(MPI_Comm, const std::string &, PetscInt, PetscReal, const ParticleSet<2> &, SnapshotInfo *);
template PetscErrorCode WriteSnapshot<3>(MPI_Comm, const std::string &, PetscInt, PetscReal, const ParticleSet<3> &, SnapshotInfo *);

} // namespace gfdmix
