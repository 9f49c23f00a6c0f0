// ParticleSet: storage, field registry and (un)packing of particle state.
#include <gfdmix/particles/particle_set.hpp>

namespace gfdmix {

template <int Dim>
PetscErrorCode ParticleSet<Dim>::registerField(const std::string &name, int ncomp, bool output, int *index)
{
  PetscFunctionBeginUser;
  PetscCheck(ncomp >= 1, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "Field %s: %d components, need >= 1", name.c_str(), ncomp);
  auto it = index_.find(name);
  if (it != index_.end()) {
    PetscCheck(fields_[it->second].ncomp == ncomp, PETSC_COMM_SELF, PETSC_ERR_ARG_INCOMP, "Field %s registered with %d and %d components", name.c_str(),
               fields_[it->second].ncomp, ncomp);
    if (index) *index = it->second;
    PetscFunctionReturn(PETSC_SUCCESS);
  }
  Field f;
  f.name   = name;
  f.ncomp  = ncomp;
  f.output = output;
  f.v.assign(x.size() * ncomp, 0.0);
  fields_.push_back(std::move(f));
  index_[name] = static_cast<int>(fields_.size()) - 1;
  if (index) *index = index_[name];
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
int ParticleSet<Dim>::fieldIndex(const std::string &name) const
{
  auto it = index_.find(name);
  return it == index_.end() ? -1 : it->second;
}

template <int Dim>
PetscInt ParticleSet<Dim>::addOwned(const Point<Dim> &pos, PetscInt globalId, Kind k)
{
  resize(nOwned_ + 1, 0);
  const PetscInt i = nOwned_ - 1;
  x[i]             = pos;
  gid[i]           = globalId;
  kind[i]          = static_cast<int>(k);
  return i;
}

template <int Dim>
void ParticleSet<Dim>::clearGhosts()
{
  resize(nOwned_, 0);
}

template <int Dim>
void ParticleSet<Dim>::resize(PetscInt nOwned, PetscInt nGhost)
{
  const size_t n = static_cast<size_t>(nOwned + nGhost);
  x.resize(n, Point<Dim>::Zero());
  gid.resize(n, -1);
  kind.resize(n, 0);
  for (auto &f : fields_) f.v.resize(n * f.ncomp, 0.0);
  nOwned_ = nOwned;
}

template <int Dim>
int ParticleSet<Dim>::packedSize() const
{
  int s = Dim + 2;
  for (const auto &f : fields_) s += f.ncomp;
  return s;
}

template <int Dim>
void ParticleSet<Dim>::pack(PetscInt i, double *buf) const
{
  for (int d = 0; d < Dim; ++d) *buf++ = x[i][d];
  *buf++ = static_cast<double>(gid[i]);
  *buf++ = static_cast<double>(kind[i]);
  for (const auto &f : fields_)
    for (int c = 0; c < f.ncomp; ++c) *buf++ = f.v[i * f.ncomp + c];
}

template <int Dim>
void ParticleSet<Dim>::unpack(PetscInt i, const double *buf)
{
  for (int d = 0; d < Dim; ++d) x[i][d] = *buf++;
  gid[i]  = static_cast<PetscInt>(*buf++);
  kind[i] = static_cast<int>(*buf++);
  for (auto &f : fields_)
    for (int c = 0; c < f.ncomp; ++c) f.v[i * f.ncomp + c] = *buf++;
}

template class ParticleSet<2>;
template class ParticleSet<3>;

} // namespace gfdmix
