// Snapshot reader for restarts: whole datasets on every rank, rows matched to particles by gid.
#include <gfdmix/io/snapshot_reader.hpp>
#include <gfdmix/io/xdmf_series.hpp>
#include "h5_id.hpp"
#include <cstdint>
#include <filesystem>
#include <unordered_map>

namespace gfdmix {
namespace {

// Reads dataset `name` whole as doubles (or int64 for gid) and checks its shape: rows x cols.
PetscErrorCode ReadWhole(hid_t file, const std::string &path, const char *name, hid_t memType, hsize_t rows, int cols, void *buf)
{
  PetscFunctionBeginUser;
  PetscCheck(H5Lexists(file, name, H5P_DEFAULT) > 0, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Restart file %s has no dataset /%s (written by another case or version)", path.c_str(),
             name);
  H5Id dset(H5Dopen2(file, name, H5P_DEFAULT), H5Dclose);
  PetscCheck(dset.ok(), PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "HDF5: cannot open dataset /%s in %s", name, path.c_str());
  H5Id    space(H5Dget_space(dset.get()), H5Sclose);
  hsize_t dims[2] = {0, 1};
  const int rank  = H5Sget_simple_extent_ndims(space.get());
  PetscCheck(rank == (cols > 1 ? 2 : 1) && H5Sget_simple_extent_dims(space.get(), dims, nullptr) >= 0 && dims[0] == rows && (cols == 1 || dims[1] == static_cast<hsize_t>(cols)),
             PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Dataset /%s in %s is not %llu x %d", name, path.c_str(), (unsigned long long)rows, cols);
  if (rows > 0) PetscCheck(H5Dread(dset.get(), memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf) >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "HDF5: cannot read /%s in %s", name, path.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ReadAttr(hid_t file, const std::string &path, const char *name, hid_t memType, void *value)
{
  PetscFunctionBeginUser;
  H5Id attr(H5Aopen(file, name, H5P_DEFAULT), H5Aclose);
  PetscCheck(attr.ok(), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Restart file %s has no attribute %s: not a gfdmix snapshot", path.c_str(), name);
  PetscCheck(H5Aread(attr.get(), memType, value) >= 0, PETSC_COMM_SELF, PETSC_ERR_FILE_READ, "HDF5: cannot read attribute %s of %s", name, path.c_str());
  PetscFunctionReturn(PETSC_SUCCESS);
}

// This rank's part: reads the file and fills the owned particles; *missingGid is the first owned gid
// the file lacks (-1: none), and the fields are then left as they were.
template <int Dim>
PetscErrorCode ReadLocal(const std::string &path, ParticleSet<Dim> &ps, int64_t *step, double *time, int64_t *total, PetscInt *missingGid)
{
  PetscFunctionBeginUser;
  H5Id file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  PetscCheck(file.ok(), PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "HDF5: cannot open restart file %s", path.c_str());
  int dim = 0;
  PetscCall(ReadAttr(file.get(), path, "dim", H5T_NATIVE_INT, &dim));
  PetscCheck(dim == Dim, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "Restart file %s is %dD, the run is %dD", path.c_str(), dim, Dim);
  PetscCall(ReadAttr(file.get(), path, "step", H5T_NATIVE_INT64, step));
  PetscCall(ReadAttr(file.get(), path, "time", H5T_NATIVE_DOUBLE, time));
  PetscCall(ReadAttr(file.get(), path, "num_particles", H5T_NATIVE_INT64, total));
  const hsize_t        n = static_cast<hsize_t>(*total);
  std::vector<int64_t> gid(n);
  std::vector<double>  buf(3 * n);
  PetscCall(ReadWhole(file.get(), path, "gid", H5T_NATIVE_INT64, n, 1, gid.data()));
  std::unordered_map<int64_t, size_t> row;
  row.reserve(n);
  for (size_t r = 0; r < n; ++r) row[gid[r]] = r;
  std::vector<size_t> mine(ps.numOwned());
  *missingGid = -1;
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    const auto it = row.find(ps.gid[i]);
    if (it == row.end()) {
      *missingGid = ps.gid[i];
      PetscFunctionReturn(PETSC_SUCCESS);
    }
    mine[i] = it->second;
  }
  PetscCall(ReadWhole(file.get(), path, "position", H5T_NATIVE_DOUBLE, n, 3, buf.data()));
  for (PetscInt i = 0; i < ps.numOwned(); ++i)
    for (int d = 0; d < Dim; ++d) ps.x[i][d] = buf[3 * mine[i] + d];
  for (int f = 0; f < ps.numFields(); ++f) {
    Field &fld = ps.field(f);
    if (!fld.output) continue;
    const int   wc     = SnapshotComponents<Dim>(fld.ncomp);
    const bool  absent = !fld.restartFrom.empty() && H5Lexists(file.get(), fld.name.c_str(), H5P_DEFAULT) <= 0;
    const char *source = absent ? fld.restartFrom.c_str() : fld.name.c_str();
    buf.resize(wc * n);
    PetscCall(ReadWhole(file.get(), path, source, H5T_NATIVE_DOUBLE, n, wc, buf.data()));
    for (PetscInt i = 0; i < ps.numOwned(); ++i)
      for (int c = 0; c < fld.ncomp; ++c) fld.v[i * fld.ncomp + c] = buf[wc * mine[i] + c];
  }
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace

template <int Dim>
PetscErrorCode ReadSnapshot(MPI_Comm comm, const std::string &path, ParticleSet<Dim> &ps, PetscInt *step, PetscReal *time)
{
  int64_t  st = 0, total = 0, local = ps.numOwned(), global = 0;
  double   t  = 0;
  PetscInt missing = -1, anyMissing = -1;
  PetscFunctionBeginUser;
  PetscCheck(ps.numGhost() == 0, PETSC_COMM_SELF, PETSC_ERR_ARG_WRONGSTATE, "ReadSnapshot needs a particle set without ghosts");
  int exists = std::filesystem::is_regular_file(path), all = 0;
  PetscCallMPI(MPI_Allreduce(&exists, &all, 1, MPI_INT, MPI_MIN, comm));
  PetscCheck(all, comm, PETSC_ERR_FILE_OPEN, "Restart file %s does not exist (on every rank)", path.c_str());
  PetscCall(ReadLocal<Dim>(path, ps, &st, &t, &total, &missing));
  PetscCallMPI(MPI_Allreduce(&missing, &anyMissing, 1, MPIU_INT, MPI_MAX, comm));
  PetscCheck(anyMissing < 0, comm, PETSC_ERR_FILE_UNEXPECTED, "Restart file %s has no particle gid %" PetscInt_FMT " of this case: it was written by another case (-scene, -dx, walls)",
             path.c_str(), anyMissing);
  PetscCallMPI(MPI_Allreduce(&local, &global, 1, MPIU_INT64, MPI_SUM, comm));
  PetscCheck(global == total, comm, PETSC_ERR_FILE_UNEXPECTED, "Restart file %s holds %lld particles, this case has %lld: it was written by another case", path.c_str(),
             (long long)total, (long long)global);
  *step = static_cast<PetscInt>(st);
  *time = t;
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode ResolveRestartFile(const std::string &arg, std::string *file)
{
  PetscFunctionBeginUser;
  if (!std::filesystem::is_directory(arg)) {
    *file = arg;
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  XdmfSeries series;
  PetscCall(series.load(arg));
  PetscCheck(!series.entries().empty(), PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "-restart %s: the folder has no %s listing a snapshot", arg.c_str(), XdmfSeries::kFileName);
  *file = arg + "/" + series.entries().back().file;
  PetscFunctionReturn(PETSC_SUCCESS);
}

template PetscErrorCode ReadSnapshot<2>(MPI_Comm, const std::string &, ParticleSet<2> &, PetscInt *, PetscReal *);
template PetscErrorCode ReadSnapshot<3>(MPI_Comm, const std::string &, ParticleSet<3> &, PetscInt *, PetscReal *);

} // namespace gfdmix
