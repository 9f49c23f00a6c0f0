// The outermost eigenvalue of a linear map known only by its action, by Arnoldi iteration: the
// frozen-step operators at spacings where assembling them densely is too slow (the dense probe
// takes one projection per unknown; this one per Krylov vector).
#pragma once
#include <gfdmix/core/petsc_compat.hpp>
#include <complex>
#include <functional>

namespace gfdmix {

struct ArnoldiEstimate {
  std::complex<double> value;        // Ritz value of largest modulus
  double               residual = 0; // ||A y - value y|| of its unit Ritz vector
  PetscInt             steps    = 0; // Krylov vectors used
  bool                 confirmed = false; // held over twice the steps it first took (below)
};

// y = A x for vectors of length n held alike by every rank of the caller (the map reduces across
// ranks itself, so every rank takes the same steps and gets the same estimate).
using LinearMap = std::function<PetscErrorCode(const double *x, double *y)>;
// Called with the estimate at every check (a progress line for long probes).
using ArnoldiMonitor = std::function<PetscErrorCode(const ArnoldiEstimate &)>;

struct ArnoldiSettings {
  PetscInt maxSteps   = 1000; // applications of the map at most
  PetscInt checkEvery = 25;   // steps between the first checks of the Ritz values
  PetscInt basis      = 0;    // Krylov vectors held before a restart (0: never restart)
  double   tol        = 1e-8; // residual of a converged Ritz pair
};

// Up to maxSteps Arnoldi steps from a fixed pseudo-random start vector, with the Gram-Schmidt pass
// repeated (the basis stays orthogonal to round-off over thousands of steps). The Ritz pair of
// largest modulus is taken every checkEvery steps, later every tenth of the steps so far. A pair that
// converges (residual below tol) at step k is only the outermost eigenvalue the Krylov space has
// resolved so far: a dense cluster nearer the unit circle (the slow modes of a step) can surface much
// later. So the iteration goes on to step 2k and stops there only if the outermost pair is still the
// same one and still converged (confirmed); otherwise the count starts again. An invariant Krylov
// space ends it too. With a basis of m < maxSteps vectors, a full basis is restarted as a
// Krylov-Schur decomposition (Stewart, SIAM J. Matrix Anal. Appl. 23, 2001) that keeps the
// invariant subspace of its m/2 outermost Ritz values: memory n m and work per step O(n m) instead
// of growing with the steps, for more steps to converge; the pair is also checked at every restart.
PetscErrorCode ArnoldiOutermost(const LinearMap &apply, PetscInt n, const ArnoldiSettings &set, ArnoldiEstimate *out, const ArnoldiMonitor &monitor = nullptr);

} // namespace gfdmix
