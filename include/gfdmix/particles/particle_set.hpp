// ParticleSet: positions, kinds, stable global ids and the named fields a scene registers.
// Owned particles come first, ghosts (copies of other ranks' particles) after them.
#pragma once
#include <gfdmix/core/types.hpp>
#include <map>
#include <string>
#include <vector>

namespace gfdmix {

struct Field {
  std::string name;
  int ncomp = 1;
  bool output = true;      // written to snapshots
  bool constant = false;   // never changes after creation: ghosts keep the copy made at halo build
  std::string restartFrom; // dataset a restart reads when the snapshot lacks this field (written before it existed)
  std::vector<double> v;   // (nOwned + nGhost) * ncomp values, particle-major
};

template <int Dim>
class ParticleSet {
public:
  // Fields: registering twice with the same ncomp is allowed and returns the same index.
  PetscErrorCode registerField(const std::string &name, int ncomp, bool output, int *index);
  bool hasField(const std::string &name) const { return index_.count(name) > 0; }
  int fieldIndex(const std::string &name) const; // -1 if absent
  Field &field(int f) { return fields_[f]; }
  const Field &field(int f) const { return fields_[f]; }
  double *data(int f) { return fields_[f].v.data(); }
  const double *data(int f) const { return fields_[f].v.data(); }
  int numFields() const { return static_cast<int>(fields_.size()); }

  PetscInt numOwned() const { return nOwned_; }
  PetscInt numGhost() const { return static_cast<PetscInt>(x.size()) - nOwned_; }
  PetscInt numTotal() const { return static_cast<PetscInt>(x.size()); }

  // Append one owned particle (fields zero-initialised). Only valid while there are no ghosts.
  PetscInt addOwned(const Point<Dim> &pos, PetscInt globalId, Kind kind);
  // Drop all ghosts (before migration or a halo rebuild).
  void clearGhosts();
  // Resize to nOwned owned particles and nGhost ghosts, keeping the first min(old, new) owned entries.
  void resize(PetscInt nOwned, PetscInt nGhost);

  // Serialisation of one particle's full state (position, id, kind, every field) for migration
  // and halo building. Length is packedSize() doubles; ids stay exact below 2^53.
  int packedSize() const;
  void pack(PetscInt i, double *buf) const;
  void unpack(PetscInt i, const double *buf);

  std::vector<Point<Dim>> x;     // positions, owned then ghosts
  std::vector<PetscInt> gid;     // stable global ids
  std::vector<int> kind;         // Kind as int

private:
  PetscInt nOwned_ = 0;
  std::vector<Field> fields_;
  std::map<std::string, int> index_;
};

} // namespace gfdmix
