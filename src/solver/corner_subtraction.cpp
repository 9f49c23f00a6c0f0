// Singular corner flow subtracted from the operators (see the header for the splitting).
#include <gfdmix/core/options.hpp>
#include <gfdmix/solver/corner_subtraction.hpp>

namespace gfdmix {

template <int Dim>
PetscErrorCode CornerSubtraction<Dim>::setFromOptions(MPI_Comm comm)
{
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, "singular_", "Corner singularity subtraction", "gfdmix");
  PetscCall(PetscOptionsBool("-subtraction", "Subtract the scene's singular corner flow (Stokes) from the viscous term, the PPE divergence and the shifting correction (a diagnostic)", "gfdmix", on_, &on_, nullptr));
  PetscCall(GfdOptionsRangeReal("-radius", "Cut-off: the corner flow is subtracted whole within this distance of the corner [m]", &r0_, 0, Bound::Closed, 10, Bound::Closed, nullptr));
  PetscCall(GfdOptionsRangeReal("-taper", "Cut-off: distance from the corner beyond which nothing is subtracted [m]", &r1_, 0, Bound::Open, 10, Bound::Closed, nullptr));
  PetscOptionsEnd();
  PetscCheck(r1_ > r0_, comm, PETSC_ERR_ARG_OUTOFRANGE, "-singular_taper %g must exceed -singular_radius %g", (double)r1_, (double)r0_);
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
PetscErrorCode CornerSubtraction<Dim>::setUp(MPI_Comm comm, const Scene<Dim> &scene, const WallMirror<Dim> &mirror, PetscReal nu)
{
  SingularFlow<Dim> sf;
  PetscFunctionBeginUser;
  nu_ = nu;
  if (!on_) PetscFunctionReturn(PETSC_SUCCESS);
  PetscCheck(scene.singularFlow(scene.fluidRegion().lo, &sf), comm, PETSC_ERR_SUP, "-singular_subtraction: scene %s has no singular corner flow", scene.name());
  PetscCheck(mirror.mirroredInPpe(), comm, PETSC_ERR_SUP, "-singular_subtraction needs mirrored dummies in the PPE divergence (-dummy_mirror 1 -dummy_mirror_ppe 1)");
  PetscFunctionReturn(PETSC_SUCCESS);
}

// chi = 1 - S(t), t = (rho - r0) / (r1 - r0), with the quintic smoothstep S = 10 t^3 - 15 t^4 + 6 t^5
// (S' and S'' vanish at both ends, so lap(chi) is continuous).
template <int Dim>
void CornerSubtraction<Dim>::cutoff(double rho, double *c, double *c1, double *c2) const
{
  const double w = r1_ - r0_, t = (rho - r0_) / w;
  if (t <= 0 || t >= 1) {
    *c  = t <= 0 ? 1.0 : 0.0;
    *c1 = *c2 = 0;
    return;
  }
  *c  = 1 - t * t * t * (10 - 15 * t + 6 * t * t);
  *c1 = -30 * t * t * (1 - t) * (1 - t) / w;
  *c2 = -60 * t * (1 - t) * (1 - 2 * t) / (w * w);
}

template <int Dim>
PetscErrorCode CornerSubtraction<Dim>::sample(ParticleSet<Dim> &ps, Halo<Dim> &halo, const Scene<Dim> &scene, const WallMirror<Dim> &mirror, const GfdOperators<Dim> &op)
{
  PetscFunctionBeginUser;
  const PetscInt nt = ps.numTotal(), n = ps.numOwned();
  r_.assign(static_cast<size_t>(nt) * Dim, 0.0);
  uw_.assign(static_cast<size_t>(nt) * Dim, 0.0);
  force_.assign(static_cast<size_t>(n) * Dim, 0.0);
  g_.assign(n, 0.0);
  SingularFlow<Dim> sf;
  double            c, c1, c2;
  for (PetscInt i = 0; i < nt; ++i) {
    Point<Dim> x = ps.x[i], xm;
    double    *dst = &r_[i * Dim];
    if (ps.kind[i] == static_cast<int>(Kind::Dummy)) { // the dummy's wall point, halfway to its mirror image
      if (!scene.mirrorPoint(x, &xm)) continue;
      x   = 0.5 * (x + xm);
      dst = &uw_[i * Dim];
    }
    scene.singularFlow(x, &sf);
    const Point<Dim> e   = x - sf.corner;
    const double     rho = e.norm();
    cutoff(rho, &c, &c1, &c2);
    for (int d = 0; d < Dim; ++d) dst[d] = c * sf.u[d];
    if (i >= n || c1 == 0) continue;
    const double lapchi = c2 + (Dim - 1) * c1 / rho;
    for (int d = 0; d < Dim; ++d) force_[i * Dim + d] = nu_ * sf.u[d] * lapchi - sf.p * c1 * e[d] / rho;
    g_[i] = c1 * sf.u.dot(e) / rho;
  }
  PetscCall(mirror.applyWith(ps, halo, r_.data(), uw_.data()));
  // tau = D(r) - g on fluid particles; positions and stencils stand for the whole step.
  tau_.resize(n);
  op.divergence(r_.data(), tau_.data());
  for (PetscInt i = 0; i < n; ++i) tau_[i] = isFluid(ps.kind[i]) ? tau_[i] - g_[i] : 0.0;
  PetscFunctionReturn(PETSC_SUCCESS);
}

template <int Dim>
void CornerSubtraction<Dim>::addViscous(const ParticleSet<Dim> &ps, const GfdOperators<Dim> &op, double *acc) const
{
  const PetscInt n = ps.numOwned();
  lap_.resize(static_cast<size_t>(n) * Dim);
  op.laplacian(r_.data(), Dim, lap_.data());
  for (PetscInt i = 0; i < n; ++i)
    if (isFluid(ps.kind[i]))
      for (int d = 0; d < Dim; ++d) acc[i * Dim + d] += force_[i * Dim + d] - nu_ * lap_[i * Dim + d];
}

template <int Dim>
Point<Dim> CornerSubtraction<Dim>::value(const Scene<Dim> &scene, const Point<Dim> &x) const
{
  SingularFlow<Dim> sf;
  double            c, c1, c2;
  scene.singularFlow(x, &sf);
  cutoff((x - sf.corner).norm(), &c, &c1, &c2);
  return c * sf.u;
}

template <int Dim>
void CornerSubtraction<Dim>::removeFrom(const ParticleSet<Dim> &ps, const Scene<Dim> &scene, double *u)
{
  removed_.resize(static_cast<size_t>(ps.numTotal()) * Dim);
  for (PetscInt i = 0; i < ps.numTotal(); ++i) {
    const Point<Dim> v = ps.kind[i] == static_cast<int>(Kind::Dummy) ? Point<Dim>(&r_[i * Dim]) : value(scene, ps.x[i]);
    for (int d = 0; d < Dim; ++d) {
      removed_[i * Dim + d] = v[d];
      u[i * Dim + d] -= v[d];
    }
  }
}

template <int Dim>
void CornerSubtraction<Dim>::restoreTo(const ParticleSet<Dim> &ps, const Scene<Dim> &scene, double *u, const double *offset) const
{
  for (PetscInt i = 0; i < ps.numTotal(); ++i) {
    const bool fluid = i < ps.numOwned() && isFluid(ps.kind[i]);
    const Point<Dim> x = fluid && offset ? Point<Dim>(ps.x[i] + Point<Dim>(&offset[i * Dim])) : ps.x[i];
    const Point<Dim> v = fluid ? value(scene, x) : Point<Dim>(&removed_[i * Dim]);
    for (int d = 0; d < Dim; ++d) u[i * Dim + d] += v[d];
  }
}

template class CornerSubtraction<2>;
template class CornerSubtraction<3>;

} // namespace gfdmix
