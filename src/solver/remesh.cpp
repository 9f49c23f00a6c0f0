// Remeshed convection: the velocity re-sampled at the departure points from the quadratic fit.
#include <gfdmix/solver/remesh.hpp>
#include <algorithm>

namespace gfdmix {

// Clips each component of the re-sampled value to the range of u over i and the neighbours within
// 1.5 h_i of the departure point x_i + dr_i.
template <int Dim>
static void ClipToDepartureRange(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, PetscInt i, const double *u, const double *dr, double *value)
{
  const NeighborList &nl = *st.nl;
  Point<Dim>          xd;
  for (int d = 0; d < Dim; ++d) xd[d] = ps.x[i][d] + dr[i * Dim + d];
  const double reach2 = 2.25 * st.hOf(i) * st.hOf(i);
  for (int d = 0; d < Dim; ++d) {
    double lo = u[i * Dim + d], hi = lo;
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const PetscInt j = nl.index[k];
      if ((ps.x[j] - xd).squaredNorm() > reach2) continue;
      lo = std::min(lo, u[j * Dim + d]);
      hi = std::max(hi, u[j * Dim + d]);
    }
    value[d] = std::clamp(value[d], lo, hi);
  }
}

template <int Dim>
void RemeshVelocity(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, PetscReal dt, bool limit, double *u, std::vector<double> &dr, std::vector<double> &work)
{
  const PetscInt n = ps.numOwned();
  dr.assign(static_cast<size_t>(n) * Dim, 0.0);
  for (PetscInt i = 0; i < n; ++i)
    if (isFluid(ps.kind[i]))
      for (int d = 0; d < Dim; ++d) dr[i * Dim + d] = -dt * u[i * Dim + d];
  work.resize(static_cast<size_t>(n) * Dim);
  GfdOperators<Dim>(ps, st).quadraticShift(u, Dim, dr.data(), work.data());
  for (PetscInt i = 0; limit && i < n; ++i) // all ranges from the old u, before any is overwritten
    if (isFluid(ps.kind[i])) ClipToDepartureRange(ps, st, i, u, dr.data(), &work[i * Dim]);
  for (PetscInt i = 0; i < n; ++i)
    if (isFluid(ps.kind[i]))
      for (int d = 0; d < Dim; ++d) u[i * Dim + d] = work[i * Dim + d];
}

template void RemeshVelocity<2>(const ParticleSet<2> &, const Stencils<2> &, PetscReal, bool, double *, std::vector<double> &, std::vector<double> &);
template void RemeshVelocity<3>(const ParticleSet<3> &, const Stencils<3> &, PetscReal, bool, double *, std::vector<double> &, std::vector<double> &);

} // namespace gfdmix
