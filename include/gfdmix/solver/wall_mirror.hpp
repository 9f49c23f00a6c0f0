// Antisymmetric (mirrored) dummy velocities for no-slip walls: u_d = 2 u_w - u(x_m), with x_m the
// scene's mirror image of dummy d inside the fluid and u(x_m) a kernel-weighted linear (default) or
// quadratic (-dummy_mirror_fit) MLS fit of the fluid and wall particles around x_m. Dummies that
// carry the plain wall velocity put a kink in the velocity behind the wall, which biases the viscous
// Laplacian at the first fluid layers by O(nu |du/dn| / dx) and weakens the wall shear (the lid
// drives too little). The linear fit misses the profile's curvature by O(h^2 u''); the quadratic fit
// does not, but measured on the cavity it is not more accurate (docs/cavity_results.md).
// The odd reflection also drops the wall-normal velocity's curvature, which makes the divergence of
// the first fluid row first order; -dummy_normal_curvature adds it back from the quadratic fit
// (second order, tests/unit/test_wall_divergence.cpp; a diagnostic, docs/walls.md).
// It drops the tangential velocity's wall-normal curvature as well (u_t,nn = dp/dt / nu at a wall),
// so the first fluid row's viscous Laplacian misses a fixed share of it at every spacing;
// -dummy_tangential_curvature adds it back the same way (tests/unit/test_wall_mirror.cpp), or with
// -dummy_tangential_curvature_source pressure from the wall's momentum balance, nu u_t,nn = dp/dt,
// which does not need the boundary layer to be resolved by the fit.
//
// Parallel: x_m can lie farther from d than the halo reaches (4 dx for the outer layer, 5.7 dx at a
// corner), so every rank adds its owned particles' contributions to the MLS moments of all mirror
// points and one MPI_Allreduce sums them; the cost is one reduction of (Dim+1)(2 Dim+1) doubles
// per dummy and step, fine while dummies are a boundary-sized set.
#pragma once
#include <gfdmix/gfd/stencil.hpp>
#include <gfdmix/parallel/halo.hpp>
#include <gfdmix/scenes/scene.hpp>
#include <unordered_map>

namespace gfdmix {

template <int Dim>
class WallMirror {
public:
  PetscErrorCode setFromOptions(MPI_Comm comm);
  // Registers 'wall_velocity' (the prescribed velocity of wall and dummy particles).
  PetscErrorCode registerFields(ParticleSet<Dim> &ps);
  // After the scene created its particles (which carry the wall velocity): stores the wall velocity
  // and collects the mirror points of every dummy on every rank. Collective.
  // hField: per-particle smoothing lengths on a graded cloud (null: h everywhere); a dummy's fit uses its own.
  PetscErrorCode setUp(MPI_Comm comm, const Scene<Dim> &scene, ParticleSet<Dim> &ps, int vel, PetscReal h, const double *hField = nullptr);
  // Sets the velocity of owned dummies (mirrored, or the wall velocity when disabled) and refreshes
  // the ghosts' velocities. homogeneous: wall velocities taken as zero (frozen-operator probes). Collective.
  PetscErrorCode apply(ParticleSet<Dim> &ps, Halo<Dim> &halo, double *u, bool homogeneous) const;
  // The same with the wall velocity of every dummy taken from uw (Dim per particle, owned entries
  // read; null for zero), for fields other than the velocity itself. Collective.
  PetscErrorCode applyWith(ParticleSet<Dim> &ps, Halo<Dim> &halo, double *u, const double *uw) const;
  // Even extension of a field f (nc values per particle) to wall and dummy particles: zero normal
  // gradient at the walls (the solid fraction, pressures, the filter's L u). Reads the fluid values
  // of owned and ghost particles; refreshes the ghosts. Collective.
  PetscErrorCode applyEven(ParticleSet<Dim> &ps, Halo<Dim> &halo, const Stencils<Dim> &st, double *f, int nc = 1) const;
  // Overwrites dummy entries (owned and ghost) of u with the wall velocity (0 if homogeneous).
  void wallValues(const ParticleSet<Dim> &ps, double *u, bool homogeneous) const;
  // The mirror fit as weights: value at the mirror point of slot s = sum over entries of c u_j,
  // for the owned fluid and wall particles j of this rank (all ranks together give the whole fit).
  struct FitWeight {
    PetscInt slot, j;
    double   c;
  };
  PetscErrorCode fitWeights(const ParticleSet<Dim> &ps, std::vector<FitWeight> *out) const;
  // The global row (rowIndex of its owner) of each slot's dummy, on every rank. Collective.
  PetscErrorCode slotRows(const ParticleSet<Dim> &ps, const std::vector<PetscInt> &rowIndex, std::vector<PetscInt> *rows) const;
  // The mirror point of dummy gid (every rank holds all of them).
  Point<Dim> mirrorPoint(PetscInt gid) const { return xm_[slot_.at(gid)]; }
  // The pressure field and kinematic viscosity for -dummy_tangential_curvature_source pressure
  // (single phase); only apply() on the velocity with its wall values uses them.
  void setMomentumBalance(int pressureField, PetscReal nu) { pressure_ = pressureField, nu_ = nu; }
  bool balanceFromPressure() const { return fromPressure_; } // implies tangential_
  // The frozen step's linear map (pressure in its state): the balance applies with the walls at rest
  // too, and the clip as it acted in the last application before (its Jacobian there: a clipped
  // curvature follows the plain mirror's velocity difference, an unclipped one the balance).
  void setFrozen(bool on) { frozen_ = on; }
  bool mirrored() const { return mirror_; }
  bool mirroredInPpe() const { return mirror_ && ppe_; }

private:
  // MLS value of u (from fluid and wall particles) at the mirror point of every dummy, by slot.
  // curv (optional): Dim per slot behind flat walls, from the quadratic fit: d2u_n/dn2 for the
  // normal component (by continuity), d2u_t/dn2 for the tangential ones (0 at corners).
  // grad (optional, Dim per slot): the gradient of the last of the nc components at the mirror point.
  PetscErrorCode fitAtMirrors(const ParticleSet<Dim> &ps, const double *u, std::vector<double> *fit, std::vector<double> *curv = nullptr, int nc = Dim, std::vector<double> *grad = nullptr) const;
  // taper_ for the pressure source, from the owned dummies' wall axes. Collective.
  PetscErrorCode setUpCornerTaper(const ParticleSet<Dim> &ps);
  // The odd extension of u about uw (null: zero); p non-null: tangential curvature from the balance.
  PetscErrorCode extend(ParticleSet<Dim> &ps, Halo<Dim> &halo, double *u, const double *uw, const double *p) const;
  template <class F>
  void forEachMirrorPoint(const Point<Dim> &x, F &&f) const;

  MPI_Comm                               comm_ = MPI_COMM_NULL;
  PetscBool                              mirror_ = PETSC_TRUE, ppe_ = PETSC_TRUE;
  bool                                   quadratic_ = false; // quadratic MLS at the mirror point
  PetscBool                              curvature_ = PETSC_FALSE; // -dummy_normal_curvature
  PetscBool                              tangential_ = PETSC_FALSE; // -dummy_tangential_curvature
  bool                                   fromPressure_ = false; // ... _source pressure
  bool                                   frozen_ = false;       // setFrozen
  mutable std::vector<signed char>       clipSide_;             // by slot and axis: 0 unclipped, else add = side K (u_m - u_w)
  PetscReal                              cornerRadius_ = 0.1;   // ... _corner
  PetscReal                              clip_ = 0.5;           // ... _clip; 1 grows in the frozen probe at Re = 1000
  PetscBool                              cornerFit_ = PETSC_FALSE; // ... _corner_fit
  Box<Dim>                               region_;
  std::vector<double>                    taper_;  // the pressure source's corner weight, by slot
  mutable std::vector<double>            packed_; // velocity and pressure side by side for one fit
  int                                    pressure_ = -1;
  PetscReal                              nu_ = 0;
  int                                    wallVel_ = -1;
  PetscReal                              h_ = 0;
  std::vector<Point<Dim>>                xm_;   // mirror points of all dummies, by slot
  std::vector<PetscReal>                 hm_;   // the smoothing length of each slot's fit
  std::unordered_map<PetscInt, PetscInt> slot_; // dummy gid -> slot
  // Cell list of the mirror points (they never move): cells of width 3h over their bounding box.
  Point<Dim>                             lo_;
  std::array<int, Dim>                   nc_{};
  std::vector<PetscInt>                  start_, members_;
};

} // namespace gfdmix
