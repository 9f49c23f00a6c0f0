// Snapshot I/O: collective HDF5 writes read back serially with the HDF5 C API value by value,
// the XDMF index round trip, and failed writes that must leave earlier snapshots untouched.
#include <gfdmix/io/snapshot_writer.hpp>
#include <gfdmix/io/xdmf_series.hpp>
#include <gtest/gtest.h>
#include <hdf5.h>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

using namespace gfdmix;
namespace fs = std::filesystem;

namespace {

// Analytic value of every written quantity from gid g and time t. tests/tools/check_xdmf_readback.py
// computes the same formulas on its own, so the two readers share no code with the writer.
double Coord(int64_t g, int d)
{
  static const double a[3] = {0.37, 0.61, 0.83};
  return std::fmod(static_cast<double>(g) * a[d], 1.0);
}
double Velocity(int64_t g, int c, double t)
{
  const double x = static_cast<double>(g);
  return c == 0 ? t * std::sin(x) : c == 1 ? t * std::cos(x) : t * std::sin(0.5 * x);
}
double Pressure(int64_t g, double t) { return 0.5 * static_cast<double>(g) + t; }
double Stress(int64_t g, int c) { return static_cast<double>(g) + 0.25 * c; }
int KindOf(int64_t g) { return static_cast<int>(g % 3); }

// Owners are uneven and interleaved, and rank 0 is empty in layout 2 (when size > 1): the
// readers must go by gid and empty ranks must still take part in the collective write.
int Owner(int64_t g, int size, int layout)
{
  if (layout == 0) return g % 5 < 2 ? 0 : size - 1;
  if (layout == 1) return static_cast<int>((3 * g + 1) % size);
  return size - 1;
}

// n particles over the ranks, in reverse gid order, with output fields velocity (Dim),
// pressure (1), stress (Dim*Dim), a non-output work field, and poisoned ghosts that must not
// reach the file.
template <int Dim>
void BuildCloud(ParticleSet<Dim> &ps, int64_t n, double t, int layout)
{
  PetscMPIInt rank, size;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  MPI_Comm_size(PETSC_COMM_WORLD, &size);
  int vel, p, s, w;
  ASSERT_EQ(ps.registerField("velocity", Dim, true, &vel), 0);
  ASSERT_EQ(ps.registerField("pressure", 1, true, &p), 0);
  ASSERT_EQ(ps.registerField("stress", Dim * Dim, true, &s), 0);
  ASSERT_EQ(ps.registerField("work", 1, false, &w), 0);
  for (int64_t g = n - 1; g >= 0; --g) {
    if (Owner(g, size, layout) != rank) continue;
    Point<Dim> x;
    for (int d = 0; d < Dim; ++d) x[d] = Coord(g, d);
    const PetscInt i = ps.addOwned(x, static_cast<PetscInt>(g), static_cast<Kind>(KindOf(g)));
    for (int c = 0; c < Dim; ++c) ps.data(vel)[Dim * i + c] = Velocity(g, c, t);
    for (int c = 0; c < Dim * Dim; ++c) ps.data(s)[Dim * Dim * i + c] = Stress(g, c);
    ps.data(p)[i] = Pressure(g, t);
    ps.data(w)[i] = -1;
  }
  const PetscInt nOwned = ps.numOwned();
  ps.resize(nOwned, 2);
  for (PetscInt i = nOwned; i < ps.numTotal(); ++i) {
    ps.x[i]   = Point<Dim>::Constant(1e300);
    ps.gid[i] = -7;
    for (int f = 0; f < ps.numFields(); ++f)
      for (int c = 0; c < ps.field(f).ncomp; ++c) ps.data(f)[ps.field(f).ncomp * i + c] = 1e300;
  }
}

// Reads a whole dataset; dims receives its shape.
template <typename T>
std::vector<T> ReadDataset(hid_t file, const char *name, hid_t memType, std::vector<hsize_t> *dims)
{
  std::vector<T> v;
  dims->clear();
  hid_t d = H5Dopen2(file, name, H5P_DEFAULT);
  EXPECT_GE(d, 0) << "no dataset /" << name;
  if (d < 0) return v;
  hid_t sp = H5Dget_space(d);
  dims->resize(H5Sget_simple_extent_ndims(sp));
  H5Sget_simple_extent_dims(sp, dims->data(), nullptr);
  hsize_t n = 1;
  for (hsize_t e : *dims) n *= e;
  v.resize(n);
  if (n > 0) {
    EXPECT_GE(H5Dread(d, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), 0) << "reading /" << name;
  }
  H5Sclose(sp);
  H5Dclose(d);
  return v;
}

template <typename T>
T ReadAttr(hid_t file, const char *name, hid_t memType)
{
  T v{};
  hid_t a = H5Aopen(file, name, H5P_DEFAULT);
  EXPECT_GE(a, 0) << "no attribute " << name;
  if (a < 0) return v;
  EXPECT_GE(H5Aread(a, memType, &v), 0);
  H5Aclose(a);
  return v;
}

// Serial readback on rank 0: every attribute, every dataset shape and every value.
template <int Dim>
void VerifySnapshot(const std::string &path, int64_t step, double t, int64_t n)
{
  hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0) << "cannot open " << path;
  EXPECT_EQ(ReadAttr<double>(f, "time", H5T_NATIVE_DOUBLE), t);
  EXPECT_EQ(ReadAttr<int64_t>(f, "step", H5T_NATIVE_INT64), step);
  EXPECT_EQ(ReadAttr<int>(f, "dim", H5T_NATIVE_INT), Dim);
  EXPECT_EQ(ReadAttr<int64_t>(f, "num_particles", H5T_NATIVE_INT64), n);
  H5G_info_t info;
  ASSERT_GE(H5Gget_info(f, &info), 0);
  EXPECT_EQ(info.nlinks, 7u) << "expected exactly position, gid, kind, connectivity, velocity, pressure, stress";
  EXPECT_EQ(H5Lexists(f, "work", H5P_DEFAULT), 0) << "a non-output field was written";

  using Dims = std::vector<hsize_t>;
  Dims dg, dx, dk, dc, dv, dp, ds;
  const auto gid   = ReadDataset<int64_t>(f, "gid", H5T_NATIVE_INT64, &dg);
  const auto pos   = ReadDataset<double>(f, "position", H5T_NATIVE_DOUBLE, &dx);
  const auto kind  = ReadDataset<int>(f, "kind", H5T_NATIVE_INT, &dk);
  const auto conn  = ReadDataset<int64_t>(f, "connectivity", H5T_NATIVE_INT64, &dc);
  const auto vel   = ReadDataset<double>(f, "velocity", H5T_NATIVE_DOUBLE, &dv);
  const auto pres  = ReadDataset<double>(f, "pressure", H5T_NATIVE_DOUBLE, &dp);
  const auto sigma = ReadDataset<double>(f, "stress", H5T_NATIVE_DOUBLE, &ds);
  H5Fclose(f);
  const hsize_t N = static_cast<hsize_t>(n), DD = Dim * Dim;
  ASSERT_EQ(dg, Dims({N}));
  ASSERT_EQ(dx, Dims({N, 3}));
  ASSERT_EQ(dk, Dims({N}));
  ASSERT_EQ(dc, Dims({N}));
  ASSERT_EQ(dv, Dims({N, 3}));
  ASSERT_EQ(dp, Dims({N}));
  ASSERT_EQ(ds, Dims({N, DD}));

  std::vector<int64_t> sorted(gid);
  std::sort(sorted.begin(), sorted.end());
  for (int64_t g = 0; g < n; ++g) ASSERT_EQ(sorted[g], g) << "gids are not exactly 0..N-1";
  // The writer copies doubles, so the values must match bit for bit.
  int bad = 0;
  for (size_t i = 0; i < N; ++i) {
    const int64_t g = gid[i];
    for (int d = 0; d < 3; ++d) bad += pos[3 * i + d] != (d < Dim ? Coord(g, d) : 0.0);
    for (int c = 0; c < 3; ++c) bad += vel[3 * i + c] != (c < Dim ? Velocity(g, c, t) : 0.0);
    for (size_t c = 0; c < DD; ++c) bad += sigma[DD * i + c] != Stress(g, static_cast<int>(c));
    bad += pres[i] != Pressure(g, t);
    bad += kind[i] != KindOf(g);
    bad += conn[i] != static_cast<int64_t>(i); // one vertex per row
  }
  EXPECT_EQ(bad, 0) << "mismatching values in " << path;
}

std::string BcastString(std::string s)
{
  int len = static_cast<int>(s.size());
  MPI_Bcast(&len, 1, MPI_INT, 0, PETSC_COMM_WORLD);
  s.resize(len);
  MPI_Bcast(s.data(), len, MPI_CHAR, 0, PETSC_COMM_WORLD);
  return s;
}

int Rank()
{
  PetscMPIInt rank;
  MPI_Comm_rank(PETSC_COMM_WORLD, &rank);
  return rank;
}

// A fresh folder under $TMPDIR, the same on every rank.
std::string MakeTempDir()
{
  std::string dir;
  if (Rank() == 0) {
    const char *base = std::getenv("TMPDIR");
    std::string tmpl = std::string(base && *base ? base : "/tmp") + "/gfdmix_io_XXXXXX";
    if (mkdtemp(tmpl.data())) dir = tmpl;
  }
  dir = BcastString(dir);
  EXPECT_FALSE(dir.empty()) << "cannot create a temporary folder";
  return dir;
}

void RemoveDir(const std::string &dir)
{
  MPI_Barrier(PETSC_COMM_WORLD);
  if (Rank() == 0) fs::remove_all(dir);
}

std::string ReadBytes(const std::string &path)
{
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

int CountTmpFiles(const std::string &dir)
{
  int n = 0;
  for (const auto &e : fs::directory_iterator(dir)) n += e.path().extension() == ".tmp";
  return n;
}

} // namespace

// The series checked again by tests/tools/check_xdmf_readback.py: 2D, N = 23 at t = 0.5 (step 5)
// and N = 31 at t = 1.0 (step 10). With -output_dir (or GFDMIX_TEST_OUTPUT_DIR) it is written
// there and kept; otherwise into a temporary folder that is removed.
TEST(SnapshotIO, SeriesOfTwoSnapshots2D)
{
  const MPI_Comm comm = PETSC_COMM_WORLD;
  char opt[PETSC_MAX_PATH_LEN] = "";
  PetscBool given = PETSC_FALSE;
  ASSERT_EQ(PetscOptionsGetString(nullptr, nullptr, "-output_dir", opt, sizeof(opt), &given), 0);
  const char *env = std::getenv("GFDMIX_TEST_OUTPUT_DIR");
  if (!given && env && *env) PetscStrncpy(opt, env, sizeof(opt)), given = PETSC_TRUE;
  const std::string dir = given ? std::string(opt) : MakeTempDir();
  // Remove only what this test writes: the folder may be shared with other output.
  if (given && Rank() == 0 && fs::is_directory(dir))
    for (const auto &e : fs::directory_iterator(dir)) {
      const std::string name = e.path().filename().string();
      if (e.is_regular_file() && (name.rfind("snapshot_", 0) == 0 || name.rfind(XdmfSeries::kFileName, 0) == 0)) fs::remove(e.path());
    }
  MPI_Barrier(comm);

  const int64_t counts[2] = {23, 31};
  const double times[2]   = {0.5, 1.0};
  const PetscInt steps[2] = {5, 10};
  XdmfSeries series;
  for (int k = 0; k < 2; ++k) {
    ParticleSet<2> ps;
    BuildCloud(ps, counts[k], times[k], k);
    SnapshotInfo info;
    ASSERT_EQ(WriteSnapshot(comm, dir, steps[k], times[k], ps, &info), 0);
    EXPECT_EQ(info.file, SnapshotFileName(steps[k]));
    EXPECT_EQ(info.numParticles, counts[k]);
    ASSERT_EQ(info.fields.size(), 3u);
    EXPECT_EQ(info.fields[0].name, "velocity");
    EXPECT_EQ(info.fields[0].ncomp, 3); // 2D vector padded to 3
    EXPECT_EQ(info.fields[1].name, "pressure");
    EXPECT_EQ(info.fields[1].ncomp, 1);
    EXPECT_EQ(info.fields[2].name, "stress");
    EXPECT_EQ(info.fields[2].ncomp, 4);
    ASSERT_EQ(series.append(comm, dir, times[k], info), 0);
  }
  if (Rank() == 0) {
    EXPECT_EQ(SnapshotFileName(5), "snapshot_000005.h5");
    for (int k = 0; k < 2; ++k) VerifySnapshot<2>(dir + "/" + SnapshotFileName(steps[k]), steps[k], times[k], counts[k]);
    EXPECT_TRUE(fs::is_regular_file(dir + "/" + XdmfSeries::kFileName));
    EXPECT_EQ(CountTmpFiles(dir), 0);
  }
  // Every rank reads the index back and must find exactly what was appended.
  XdmfSeries loaded;
  ASSERT_EQ(loaded.load(dir), 0);
  ASSERT_EQ(loaded.entries().size(), 2u);
  for (int k = 0; k < 2; ++k) {
    const SnapshotInfo &a = series.entries()[k], &b = loaded.entries()[k];
    EXPECT_EQ(b.file, a.file);
    EXPECT_EQ(b.step, steps[k]);
    EXPECT_EQ(b.time, times[k]);
    EXPECT_EQ(b.numParticles, counts[k]);
    ASSERT_EQ(b.fields.size(), a.fields.size());
    for (size_t f = 0; f < a.fields.size(); ++f) {
      EXPECT_EQ(b.fields[f].name, a.fields[f].name);
      EXPECT_EQ(b.fields[f].ncomp, a.fields[f].ncomp);
    }
  }
  if (!given) RemoveDir(dir);
}

// 3D (vectors already have 3 components, the stress is a full 9-component tensor); every
// particle on the last rank, so rank 0 writes empty slices; then a snapshot with no particles.
TEST(SnapshotIO, ThreeDimensionalEmptyRanksAndEmptyCloud)
{
  const MPI_Comm comm = PETSC_COMM_WORLD;
  const std::string dir = MakeTempDir();
  ParticleSet<3> ps, none;
  BuildCloud(ps, 17, 0.25, 2);
  BuildCloud(none, 0, 0.75, 2);
  SnapshotInfo info, infoNone;
  ASSERT_EQ(WriteSnapshot(comm, dir, 3, 0.25, ps, &info), 0);
  ASSERT_EQ(WriteSnapshot(comm, dir, 4, 0.75, none, &infoNone), 0);
  EXPECT_EQ(info.fields[0].ncomp, 3);
  EXPECT_EQ(info.fields[2].ncomp, 9);
  EXPECT_EQ(infoNone.numParticles, 0);
  if (Rank() == 0) {
    VerifySnapshot<3>(dir + "/snapshot_000003.h5", 3, 0.25, 17);
    VerifySnapshot<3>(dir + "/snapshot_000004.h5", 4, 0.75, 0);
  }
  RemoveDir(dir);
}

// A failed write returns an error on every rank, publishes nothing and leaves the earlier
// snapshot byte for byte as it was: once when the folder cannot be created (it would sit under
// a regular file) and once when HDF5 itself fails (the temporary name is taken by a folder).
TEST(SnapshotIO, FailedWriteLeavesEarlierSnapshotIntact)
{
  const MPI_Comm comm = PETSC_COMM_WORLD;
  const std::string dir = MakeTempDir(), first = dir + "/snapshot_000001.h5";
  ParticleSet<2> ps;
  BuildCloud(ps, 23, 0.5, 1);
  ASSERT_EQ(WriteSnapshot(comm, dir, 1, 0.5, ps, nullptr), 0);
  std::string before;
  if (Rank() == 0) {
    before = ReadBytes(first);
    std::ofstream(dir + "/blocker") << "a regular file\n";
    fs::create_directory(dir + "/snapshot_000002.h5.tmp");
  }
  MPI_Barrier(comm);

  H5E_auto2_t func;
  void *data;
  H5Eget_auto2(H5E_DEFAULT, &func, &data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); // the HDF5 failure below is intended
  ASSERT_EQ(PetscPushErrorHandler(PetscReturnErrorHandler, nullptr), 0);
  const PetscErrorCode underFile = WriteSnapshot(comm, dir + "/blocker/out", 2, 1.0, ps, nullptr);
  const PetscErrorCode hdf5Fails = WriteSnapshot(comm, dir, 2, 1.0, ps, nullptr);
  ASSERT_EQ(PetscPopErrorHandler(), 0);
  H5Eset_auto2(H5E_DEFAULT, func, data);
  EXPECT_EQ(underFile, PETSC_ERR_FILE_OPEN);
  EXPECT_NE(hdf5Fails, 0);

  if (Rank() == 0) {
    EXPECT_EQ(ReadBytes(first), before);
    VerifySnapshot<2>(first, 1, 0.5, 23);
    EXPECT_FALSE(fs::exists(dir + "/snapshot_000002.h5"));
    EXPECT_FALSE(fs::exists(dir + "/blocker/out"));
  }
  RemoveDir(dir);
}

// Output field names become HDF5 paths and XML attributes, so unusable ones are refused up front.
TEST(SnapshotIO, RejectsUnusableFieldNames)
{
  const MPI_Comm comm = PETSC_COMM_WORLD;
  const std::string dir = MakeTempDir();
  EXPECT_TRUE(IsValidOutputFieldName("alpha_s.2-x"));
  for (const char *bad : {"gid", "kind", "position", "connectivity", "", ".hidden", "a/b", "a b", "a<b", "a\"b"}) {
    EXPECT_FALSE(IsValidOutputFieldName(bad)) << bad;
  }
  ParticleSet<2> ps;
  ASSERT_EQ(ps.registerField("kind", 1, true, nullptr), 0);
  ps.addOwned(Point<2>(0.5, 0.5), Rank(), Kind::Fluid);
  ASSERT_EQ(PetscPushErrorHandler(PetscReturnErrorHandler, nullptr), 0);
  const PetscErrorCode ierr = WriteSnapshot(comm, dir, 0, 0.0, ps, nullptr);
  ASSERT_EQ(PetscPopErrorHandler(), 0);
  EXPECT_NE(ierr, 0);
  if (Rank() == 0) {
    EXPECT_TRUE(fs::is_empty(dir));
  }
  RemoveDir(dir);
}

// On a restart the index is loaded, and appending at an earlier time drops the abandoned entries.
TEST(XdmfSeries, LoadThenAppendTruncatesLaterEntries)
{
  const MPI_Comm comm = PETSC_COMM_WORLD;
  const std::string dir = MakeTempDir();
  XdmfSeries series, empty;
  ASSERT_EQ(empty.load(dir), 0); // no index yet: an empty series
  EXPECT_TRUE(empty.entries().empty());
  // load() is local, so no rank may rewrite the index while another still reads it.
  MPI_Barrier(comm);
  for (int k = 0; k < 4; ++k) {
    SnapshotInfo s;
    s.step         = 10 * k;
    s.file         = SnapshotFileName(s.step);
    s.numParticles = 100 + k;
    s.fields       = {{"velocity", 3}, {"pressure", 1}, {"stress", 6}};
    ASSERT_EQ(series.append(comm, dir, 0.1 * k + 1.0 / 3.0, s), 0);
  }
  XdmfSeries restart;
  ASSERT_EQ(restart.load(dir), 0);
  ASSERT_EQ(restart.entries().size(), 4u);
  EXPECT_EQ(restart.entries()[3].time, 0.3 + 1.0 / 3.0); // %.17g round trip is exact
  EXPECT_EQ(restart.entries()[2].step, 20);
  EXPECT_EQ(restart.entries()[1].fields[2].ncomp, 6);
  MPI_Barrier(comm);
  SnapshotInfo again = restart.entries()[2];
  ASSERT_EQ(restart.append(comm, dir, again.time, again), 0);
  ASSERT_EQ(restart.entries().size(), 3u);
  XdmfSeries reread;
  ASSERT_EQ(reread.load(dir), 0);
  ASSERT_EQ(reread.entries().size(), 3u);
  EXPECT_EQ(reread.entries()[2].file, "snapshot_000020.h5");
  if (Rank() == 0) {
    std::stringstream xmf;
    xmf << std::ifstream(dir + "/" + XdmfSeries::kFileName).rdbuf();
    EXPECT_NE(xmf.str().find("AttributeType=\"Tensor6\""), std::string::npos);
    EXPECT_EQ(xmf.str().find("snapshot_000030"), std::string::npos);
    EXPECT_EQ(CountTmpFiles(dir), 0);
  }
  RemoveDir(dir);
}
