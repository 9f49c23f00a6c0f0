// Remeshed convection: the velocity re-sampled at the departure points from the quadratic fit.
#include <gfdmix/solver/remesh.hpp>

namespace gfdmix {

template <int Dim>
void RemeshVelocity(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, PetscReal dt, bool limit, double *u, const double *a, std::vector<double> &dr, std::vector<double> &work)
{
  const PetscInt n = ps.numOwned();
  dr.assign(static_cast<size_t>(n) * Dim, 0.0);
  for (PetscInt i = 0; i < n; ++i)
    if (isFluid(ps.kind[i]))
      for (int d = 0; d < Dim; ++d) dr[i * Dim + d] = -dt * (a ? a : u)[i * Dim + d];
  work.resize(static_cast<size_t>(n) * Dim);
  GfdOperators<Dim>(ps, st).quadraticShift(u, Dim, dr.data(), work.data());
  for (PetscInt i = 0; limit && i < n; ++i) { // all ranges from the old u, before any is overwritten
    if (!isFluid(ps.kind[i])) continue;
    Point<Dim> xd; // the departure point
    for (int d = 0; d < Dim; ++d) xd[d] = ps.x[i][d] + dr[i * Dim + d];
    ClampToLocalRange(ps, *st.nl, i, xd, 1.5 * st.hOf(i), u, Dim, &work[i * Dim]);
  }
  for (PetscInt i = 0; i < n; ++i)
    if (isFluid(ps.kind[i]))
      for (int d = 0; d < Dim; ++d) u[i * Dim + d] = work[i * Dim + d];
}

template void RemeshVelocity<2>(const ParticleSet<2> &, const Stencils<2> &, PetscReal, bool, double *, const double *, std::vector<double> &, std::vector<double> &);
template void RemeshVelocity<3>(const ParticleSet<3> &, const Stencils<3> &, PetscReal, bool, double *, const double *, std::vector<double> &, std::vector<double> &);

} // namespace gfdmix
