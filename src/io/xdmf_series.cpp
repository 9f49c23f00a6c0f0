// XDMF 3 time-series index: rewritten whole after every snapshot (it is small), and read back by
// a minimal tag scanner that understands exactly the layout written here.
#include <gfdmix/io/xdmf_series.hpp>
#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace gfdmix {
namespace {

// Shortest text that reads back to the same double, so load() recovers times exactly.
std::string Num(double v)
{
  char b[32];
  std::snprintf(b, sizeof(b), "%.17g", v);
  return b;
}

void DataItem(std::ostream &os, const SnapshotInfo &s, const std::string &dset, int ncomp, const char *type, int precision)
{
  os << "<DataItem Dimensions=\"" << s.numParticles;
  if (ncomp > 1) os << ' ' << ncomp;
  // The file name is relative, so the output folder can be moved or copied as a whole.
  os << "\" NumberType=\"" << type << "\" Precision=\"" << precision << "\" Format=\"HDF\">" << s.file << ":/" << dset << "</DataItem>\n";
}

void Attribute(std::ostream &os, const SnapshotInfo &s, const std::string &name, int ncomp, const char *type, int precision)
{
  const char *kind = ncomp == 1 ? "Scalar" : ncomp == 3 ? "Vector" : ncomp == 6 ? "Tensor6" : ncomp == 9 ? "Tensor" : "Matrix";
  os << "        <Attribute Name=\"" << name << "\" AttributeType=\"" << kind << "\" Center=\"Node\">\n          ";
  DataItem(os, s, name, ncomp, type, precision);
  os << "        </Attribute>\n";
}

std::string XdmfText(const std::vector<SnapshotInfo> &list)
{
  std::ostringstream os;
  os << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n";
  os << "  <Domain>\n    <Grid Name=\"gfdmix\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const SnapshotInfo &s : list) {
    os << "      <Grid Name=\"" << s.file.substr(0, s.file.rfind('.')) << "\" GridType=\"Uniform\">\n";
    os << "        <Time Value=\"" << Num(s.time) << "\"/>\n";
    os << "        <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << s.numParticles << "\" NodesPerElement=\"1\">\n          ";
    DataItem(os, s, "connectivity", 1, "Int", 8);
    os << "        </Topology>\n";
    os << "        <Geometry GeometryType=\"XYZ\">\n          ";
    DataItem(os, s, "position", 3, "Float", 8);
    os << "        </Geometry>\n";
    for (const SnapshotField &f : s.fields) Attribute(os, s, f.name, f.ncomp, "Float", 8);
    Attribute(os, s, "kind", 1, "Int", 4);
    Attribute(os, s, "gid", 1, "Int", 8);
    os << "      </Grid>\n";
  }
  os << "    </Grid>\n  </Domain>\n</Xdmf>\n";
  return os.str();
}

// Value of key="..." inside one tag's text.
bool TagAttr(const std::string &tag, const char *key, std::string *val)
{
  const std::string k = std::string(" ") + key + "=\"";
  const size_t p = tag.find(k);
  if (p == std::string::npos) return false;
  const size_t q = tag.find('"', p + k.size());
  if (q == std::string::npos) return false;
  *val = tag.substr(p + k.size(), q - p - k.size());
  return true;
}

} // namespace

PetscErrorCode XdmfSeries::append(MPI_Comm comm, const std::string &dir, PetscReal time, const SnapshotInfo &info)
{
  PetscMPIInt rank;
  int err[2] = {0, 0}; // {errno, 1 = cannot write temp file, 2 = cannot rename}
  PetscFunctionBeginUser;
  for (const SnapshotField &f : info.fields)
    PetscCheck(IsValidOutputFieldName(f.name), comm, PETSC_ERR_ARG_WRONG, "Field name '%s' cannot appear in %s", f.name.c_str(), kFileName);
  entries_.erase(std::remove_if(entries_.begin(), entries_.end(), [&](const SnapshotInfo &s) { return s.time >= time || s.file == info.file; }),
                 entries_.end());
  entries_.push_back(info);
  entries_.back().time = time;

  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  const std::string final = dir + "/" + kFileName, tmp = final + ".tmp";
  if (rank == 0) {
    std::ofstream out(tmp, std::ios::trunc);
    if (out) out << XdmfText(entries_);
    out.close();
    if (!out) err[0] = errno, err[1] = 1;
    else if (std::rename(tmp.c_str(), final.c_str()) != 0) err[0] = errno, err[1] = 2;
    if (err[1]) std::remove(tmp.c_str());
  }
  PetscCallMPI(MPI_Bcast(err, 2, MPI_INT, 0, comm));
  PetscCheck(err[1] != 1, comm, PETSC_ERR_FILE_WRITE, "Cannot write %s: %s", tmp.c_str(), std::strerror(err[0]));
  PetscCheck(err[1] != 2, comm, PETSC_ERR_FILE_WRITE, "Cannot rename %s to %s: %s", tmp.c_str(), final.c_str(), std::strerror(err[0]));
  PetscFunctionReturn(PETSC_SUCCESS);
}

PetscErrorCode XdmfSeries::load(const std::string &dir)
{
  const std::string path = dir + "/" + kFileName;
  std::vector<SnapshotInfo> list;
  PetscFunctionBeginUser;
  entries_.clear();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) PetscFunctionReturn(PETSC_SUCCESS);
  std::ifstream in(path);
  PetscCheck(in, PETSC_COMM_SELF, PETSC_ERR_FILE_OPEN, "Cannot open %s", path.c_str());
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();

  // Tag by tag: a Uniform Grid opens an entry, its Time/Topology/Geometry/Attribute children fill it.
  SnapshotInfo cur;
  bool inGrid = false, haveTime = false;
  std::string owner, attrName, val; // owner: the Geometry/Topology/Attribute a DataItem sits in
  for (size_t pos = text.find('<'); pos != std::string::npos; pos = text.find('<', pos)) {
    const size_t end = text.find('>', pos);
    PetscCheck(end != std::string::npos, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: unterminated tag at byte %zu", path.c_str(), pos);
    const std::string tag = text.substr(pos + 1, end - pos - 1);
    pos                   = end + 1;
    if (tag.empty() || tag[0] == '?' || tag[0] == '!') continue;
    const std::string name = tag.substr(0, tag.find_first_of(" \t\r\n/", tag[0] == '/' ? 1 : 0));
    if (name == "Grid") {
      if (TagAttr(tag, "GridType", &val) && val == "Uniform") cur = SnapshotInfo(), inGrid = true, haveTime = false;
    } else if (!inGrid) {
      continue;
    } else if (name == "Time") {
      PetscCheck(TagAttr(tag, "Value", &val), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: Time without Value", path.c_str());
      cur.time = std::strtod(val.c_str(), nullptr), haveTime = true;
    } else if (name == "Topology" || name == "Geometry" || name == "Attribute") {
      owner = tag.back() == '/' ? "" : name;
      if (name == "Topology") {
        PetscCheck(TagAttr(tag, "NumberOfElements", &val), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: Topology without NumberOfElements", path.c_str());
        cur.numParticles = std::strtoll(val.c_str(), nullptr, 10);
      } else if (name == "Attribute") {
        PetscCheck(TagAttr(tag, "Name", &attrName), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: Attribute without Name", path.c_str());
      }
    } else if (name == "/Topology" || name == "/Geometry" || name == "/Attribute") {
      owner.clear();
    } else if (name == "DataItem" && !owner.empty() && owner != "Topology") {
      PetscCheck(TagAttr(tag, "Dimensions", &val), PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: DataItem without Dimensions", path.c_str());
      long long n = 0, ncomp = 1;
      const int got = std::sscanf(val.c_str(), "%lld %lld", &n, &ncomp);
      PetscCheck(got >= 1, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: bad Dimensions \"%s\"", path.c_str(), val.c_str());
      const std::string ref = text.substr(pos, text.find('<', pos) - pos);
      const size_t colon    = ref.find(':');
      PetscCheck(colon != std::string::npos, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED, "%s: DataItem \"%s\" is not file:/dataset", path.c_str(), ref.c_str());
      const size_t start    = ref.find_first_not_of(" \t\r\n");
      if (owner == "Geometry") cur.file = ref.substr(start, colon - start);
      else if (attrName != "kind" && attrName != "gid") cur.fields.push_back({attrName, got == 2 ? static_cast<int>(ncomp) : 1});
    } else if (name == "/Grid") {
      long long step = -1;
      PetscCheck(haveTime && !cur.file.empty() && std::sscanf(cur.file.c_str(), "snapshot_%lld.h5", &step) == 1, PETSC_COMM_SELF, PETSC_ERR_FILE_UNEXPECTED,
                 "%s: grid %zu lacks a Time or a snapshot_<step>.h5 geometry", path.c_str(), list.size());
      cur.step = static_cast<PetscInt>(step);
      list.push_back(cur);
      inGrid = false;
    }
  }
  entries_ = std::move(list);
  PetscFunctionReturn(PETSC_SUCCESS);
}

} // namespace gfdmix
