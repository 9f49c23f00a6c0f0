// Remeshed convection: the velocity re-sampled at the departure points, by default from the stored
// quadratic fit about each particle.
#include <gfdmix/gfd/polynomial_refit.hpp>
#include <gfdmix/solver/remesh.hpp>

namespace gfdmix {

template <int Dim>
PetscErrorCode RemeshVelocity(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, PetscReal dt, double limitReach, int degree, bool aboutDeparture, double *u, const double *a, std::vector<double> &dr,
                              std::vector<double> &work, const char *limited)
{
  PetscFunctionBeginUser;
  PetscCheck(degree >= (aboutDeparture ? 1 : 2) && degree <= 4, PETSC_COMM_SELF, PETSC_ERR_ARG_OUTOFRANGE, "-remesh_degree %d: accepted %d to 4 with -remesh_centre %s", degree,
             aboutDeparture ? 1 : 2, aboutDeparture ? "departure" : "particle");
  PetscCheck((degree == 2 && !aboutDeparture) || st.hi.empty(), PETSC_COMM_SELF, PETSC_ERR_SUP,
             "-remesh_degree %d -remesh_centre %s needs a uniform smoothing length (not with -refine_levels or -stretch)", degree, aboutDeparture ? "departure" : "particle");
  const PetscInt n = ps.numOwned();
  dr.assign(static_cast<size_t>(n) * Dim, 0.0);
  for (PetscInt i = 0; i < n; ++i)
    if (isFluid(ps.kind[i]))
      for (int d = 0; d < Dim; ++d) dr[i * Dim + d] = -dt * (a ? a : u)[i * Dim + d];
  work.resize(static_cast<size_t>(n) * Dim);
  if (aboutDeparture) PetscCall(MlsAtShiftedPoints(ps, *st.nl, st.h, degree, u, Dim, dr.data(), work.data()));
  else if (degree == 2) GfdOperators<Dim>(ps, st).quadraticShift(u, Dim, dr.data(), work.data());
  else PetscCall(RefitShift(ps, *st.nl, st.h, degree, u, Dim, dr.data(), work.data()));
  for (PetscInt i = 0; limitReach > 0 && i < n; ++i) { // all ranges from the old u, before any is overwritten
    if (!isFluid(ps.kind[i]) || (limited && !limited[i])) continue;
    Point<Dim> xd; // the departure point
    for (int d = 0; d < Dim; ++d) xd[d] = ps.x[i][d] + dr[i * Dim + d];
    ClampToLocalRange(ps, *st.nl, i, xd, limitReach * st.hOf(i), u, Dim, &work[i * Dim]);
  }
  for (PetscInt i = 0; i < n; ++i)
    if (isFluid(ps.kind[i]))
      for (int d = 0; d < Dim; ++d) u[i * Dim + d] = work[i * Dim + d];
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode MidpointVelocity(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, PetscReal dt, double limitReach, const double *u, const double *a, std::vector<double> &half, std::vector<double> &work,
                                std::vector<double> &out, const char *limited)
{
  PetscFunctionBeginUser;
  out.assign(u, u + ps.numTotal() * Dim);
  PetscCall(RemeshVelocity(ps, st, 0.5 * dt, limitReach, 2, false, out.data(), a ? a : u, half, work, limited));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template PetscErrorCode RemeshVelocity<2>(const ParticleSet<2> &, const Stencils<2> &, PetscReal, double, int, bool, double *, const double *, std::vector<double> &, std::vector<double> &, const char *);
template PetscErrorCode RemeshVelocity<3>(const ParticleSet<3> &, const Stencils<3> &, PetscReal, double, int, bool, double *, const double *, std::vector<double> &, std::vector<double> &, const char *);

template PetscErrorCode MidpointVelocity<2>(const ParticleSet<2> &, const Stencils<2> &, PetscReal, double, const double *, const double *, std::vector<double> &, std::vector<double> &, std::vector<double> &, const char *);
template PetscErrorCode MidpointVelocity<3>(const ParticleSet<3> &, const Stencils<3> &, PetscReal, double, const double *, const double *, std::vector<double> &, std::vector<double> &, std::vector<double> &, const char *);

} // namespace gfdmix
