// Xu et al. (2009) particle shifting with Taylor correction.
#include <gfdmix/core/log_events.hpp>
#include <gfdmix/core/options.hpp>
#include <gfdmix/gfd/kernel.hpp>
#include <gfdmix/solver/shifting.hpp>

namespace gfdmix {

template <int Dim>
PetscErrorCode Shifting<Dim>::setFromOptions(MPI_Comm comm)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, "shift_", "Particle shifting (Xu et al. 2009)", "gfdmix");
  PetscCall(GfdOptionsRangeReal("-coeff", "Shifting coefficient C (0 disables shifting)", &coeff_, 0, Bound::Closed, 1, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-cap", "Largest shift per step in units of h", &cap_, 0, Bound::Open, 1, Bound::Closed, nullptr));
  PetscOptionsEnd();
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
void Shifting<Dim>::compute(const ParticleSet<Dim> &ps, const Stencils<Dim> &st, PetscReal umax, PetscReal dt, const Box<Dim> &fluid, PetscReal margin,
                            std::vector<double> &dr) const
{
  const NeighborList &nl      = *st.nl;
  const double        support = kKernelSupport * st.h, capLen = cap_ * st.h;
  dr.assign(static_cast<size_t>(ps.numOwned()) * Dim, 0.0);
  for (PetscInt i = 0; i < ps.numOwned(); ++i) {
    if (!isFluid(ps.kind[i])) continue;
    double rbar = 0;
    int    cnt  = 0;
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const double r = (ps.x[i] - ps.x[nl.index[k]]).norm();
      if (r < support) {
        rbar += r;
        ++cnt;
      }
    }
    if (!cnt) continue;
    rbar /= cnt;
    Point<Dim> s = Point<Dim>::Zero();
    for (PetscInt k = nl.offset[i]; k < nl.offset[i + 1]; ++k) {
      const Point<Dim> r  = ps.x[i] - ps.x[nl.index[k]];
      const double     rn = r.norm();
      if (rn < support && rn > 0) s += (rbar * rbar / (rn * rn)) * (r / rn);
    }
    s *= coeff_ * umax * dt;
    if (s.norm() > capLen) s *= capLen / s.norm();
    // Never through a wall: clip the shift so the particle stays `margin` inside the fluid box.
    for (int d = 0; d < Dim; ++d) {
      const double lo = fluid.lo[d] + margin, hi = fluid.hi[d] - margin, x = ps.x[i][d];
      if (x + s[d] < lo) s[d] = x >= lo ? lo - x : std::max(s[d], 0.0);
      if (x + s[d] > hi) s[d] = x <= hi ? hi - x : std::min(s[d], 0.0);
    }
    for (int d = 0; d < Dim; ++d) dr[i * Dim + d] = s[d];
  }
}

template <int Dim>
PetscErrorCode Shifting<Dim>::apply(ParticleSet<Dim> &ps, const GfdOperators<Dim> &op, const std::vector<int> &fields, const std::vector<double> &dr) const
{
  const LogEvents *ev;
  PetscFunctionBeginUser;
  PetscCall(GetLogEvents(&ev));
  PetscCall(PetscLogEventBegin(ev->shifting, 0, 0, 0, 0));
  const PetscInt      n = ps.numOwned();
  std::vector<double> grad, f;
  for (int fi : fields) {
    const int nc = ps.field(fi).ncomp;
    grad.resize(static_cast<size_t>(n) * Dim);
    f.resize(ps.numTotal());
    for (int c = 0; c < nc; ++c) {
      for (PetscInt j = 0; j < ps.numTotal(); ++j) f[j] = ps.data(fi)[j * nc + c];
      op.gradient(f.data(), grad.data());
      for (PetscInt i = 0; i < n; ++i)
        if (isFluid(ps.kind[i]))
          for (int d = 0; d < Dim; ++d) ps.data(fi)[i * nc + c] += grad[i * Dim + d] * dr[i * Dim + d];
    }
  }
  for (PetscInt i = 0; i < n; ++i)
    for (int d = 0; d < Dim; ++d) ps.x[i][d] += dr[i * Dim + d];
  PetscCall(PetscLogEventEnd(ev->shifting, 0, 0, 0, 0));
  PetscFunctionReturn(PETSC_SUCCESS);
}

template class Shifting<2>;
template class Shifting<3>;

} // namespace gfdmix
