// Simulation: sets a case up from the options database and runs its time loop. One step reads
// like the algorithm: neighbours -> stencils -> time step -> predictor -> PPE -> correction ->
// advection -> shifting -> checks -> output.
#pragma once
#include <gfdmix/app/stop_request.hpp>
#include <gfdmix/io/xdmf_series.hpp>
#include <gfdmix/parallel/halo.hpp>
#include <gfdmix/scenes/scene.hpp>
#include <gfdmix/solver/corner_subtraction.hpp>
#include <gfdmix/solver/velocity_filter.hpp>
#include <gfdmix/solver/orthogonal_projection.hpp>
#include <gfdmix/solver/projection.hpp>
#include <gfdmix/solver/shifting.hpp>
#include <gfdmix/solver/time_step.hpp>
#include <gfdmix/solver/wall_mirror.hpp>
#include <deque>
#include <functional>

namespace gfdmix {

struct RunOptions {
  char      scene[64]     = "cavity";
  char      outputDir[PETSC_MAX_PATH_LEN] = "output";
  char      restart[PETSC_MAX_PATH_LEN]   = ""; // snapshot file or output folder to continue from
  PetscReal tEnd = 1.0, outputInterval = 1.0, skin = 0.3, steadyTol = 0, wallGap = 0.25, speedLimit = 20;
  PetscInt  maxSteps = -1, monitorInterval = 50, rebalanceInterval = 100, gfdOrder = 1, ppePasses = 1;
  PetscBool eulerian = PETSC_FALSE; // particles fixed in space, convection as a term
  PetscBool trapezoid = PETSC_FALSE; // positions advance with (u^n + u^{n+1}) / 2 instead of u^{n+1}
  PetscBool remesh   = PETSC_FALSE; // with eulerian (refused without): convection by re-sampling the Lagrangian step at the fixed nodes
  PetscBool reuseOperators = PETSC_TRUE; // keep the fits and the PPE matrix while no particle has moved
  PetscBool projectionFit = PETSC_TRUE; // projection gradient/divergence from the quadratic fit
  PetscBool viscousFit    = PETSC_FALSE; // viscous Laplacian from the quadratic fit (PPE keeps eq. 13)
  PetscInt  wallRhs = 0; // wall rows' PPE source: 0 div of u*, 1 div of u* - u, 2 the same except next to wall-velocity jumps
  PetscReal pressureIncrement = 0;       // theta: share of the previous pressure gradient in the predictor
  PetscReal divergenceRelaxation = 0;    // tau: fluid rows remove the divergence u^n carries in at the rate 1/max(tau, dt)
  PetscReal relaxationCfl = 0;           // tau given as this many dx / U (the step of that CFL number), 0: tau as given
  PetscBool balancePredictor = PETSC_FALSE; // the wall balance reads the pressure of the predictor's change only
  PetscReal maxWallTime = 0;             // stop (with a snapshot) before this many seconds of wall time; 0: no limit
  PetscInt  spectrumSteps = 0;           // -frozen_spectrum: Arnoldi steps of the probe after the run; 0: none
  PetscReal spectrumDt = 0, spectrumTol = 1e-8; // its time step (0: the run's last) and residual tolerance
  PetscInt  spectrumBasis = 1000;        // its Krylov vectors before a restart (0: none)
};

// Diagnostics of one step, for the progress line and the tests.
struct StepReport {
  PetscInt    step = 0;
  PetscReal   t = 0, dt = 0, divMax = 0, divRms = 0, kinetic = 0, keRate = 0, umax = 0;
  // rms of D u^n on the stencils of the step (the divergence the velocity carries into the PPE), and
  // of its change since the last projection, D_{n+1} u^n - D_n u^n (the share the move made)
  PetscReal   carriedRms = 0, movedRms = 0;
  const char *limiter = "";
  PetscInt    wallLimited = 0; // advection steps shortened by the wall condition
  SolveStats  ppe;
};

template <int Dim>
class Simulation {
public:
  PetscErrorCode setUp(MPI_Comm comm);
  PetscErrorCode run();
  // One time step (public for tests).
  PetscErrorCode step();
  PetscErrorCode destroy();

  const StepReport       &lastReport() const { return report_; }
  // How often the GFD fits were built and the PPE matrix assembled (-reuse_operators).
  PetscInt                stencilBuilds() const { return stencilBuilds_; }
  PetscInt                ppeAssemblies() const { return ppeAssemblies_; }
  const ParticleSet<Dim> &particles() const { return ps_; }
  PetscReal               time() const { return t_; }
  // The linear map of one frozen-particle step on fluid velocities, with all wall velocities set to
  // zero: the projection alone (P = I - G A^-1 D) or with the predictor terms (S = P (I + dt T)).
  // Dense, column-major, on every rank; ndof = Dim * (number of fluid particles), in gid order.
  // With -pressure_increment > 0 the pressure is part of the state: the dofs are the fluid
  // velocities followed by the pressure of every particle (rank by rank, in local order).
  PetscErrorCode frozenStepOperator(PetscReal dt, bool withTerms, std::vector<double> *M, PetscInt *ndof);
  // The same map applied without assembling it: Begin freezes the particles (and the advecting
  // velocity) and returns ndof, Apply maps a state vector held alike by every rank, End restores
  // the state Begin found. For Krylov estimates where the dense operator is too large.
  PetscErrorCode frozenStepBegin(PetscReal dt, bool withTerms, PetscInt *ndof);
  PetscErrorCode frozenStepApply(const double *x, double *y);
  PetscErrorCode frozenStepEnd();
  // -frozen_spectrum: the outermost eigenvalues of the frozen projection and step about the
  // current state, by Arnoldi iteration, printed.
  PetscErrorCode reportFrozenSpectrum();
  // Its pieces on one rank (predictor A = I + dt T, gradient G of evenly extended fluid pressures,
  // divergence D of mirrored fluid velocities), for building other projections from them in tests.
  PetscErrorCode frozenPieces(PetscReal dt, std::vector<double> *A, std::vector<double> *G, std::vector<double> *D, PetscInt *nu, PetscInt *np);
  // One projection of a given velocity field on the current particles (fluid particles take
  // field(x), wall particles keep the scene's velocity, dummies are mirrored; u* = u): the change
  // |P u - u| per owned fluid particle, next to its position (x, y, change). A consistent projection
  // leaves a discretely solenoidal field that meets the wall conditions nearly unchanged.
  // homogeneous: every wall at rest (the map that frozenStepOperator takes apart).
  PetscErrorCode projectionChange(const std::function<Point<Dim>(const Point<Dim> &)> &field, PetscReal dt, std::vector<double> *change, bool homogeneous = false);
  // Gathers (gid, position, velocity, pressure) of fluid particles onto every rank, sorted by gid;
  // with a field name, (gid, that field's values) instead.
  PetscErrorCode gatherState(std::vector<double> *state, const char *field = nullptr) const;

private:
  PetscErrorCode updateNeighbours();
  PetscErrorCode fitsCurrent(bool *current);
  PetscErrorCode buildStencils();
  PetscErrorCode predict(PetscReal dt);
  PetscErrorCode project(PetscReal dt);
  PetscErrorCode solvePpe(PetscReal dt, double *x, SolveStats *stats);
  PetscErrorCode filterVelocity();
  PetscErrorCode correctVelocity(PetscReal dt, const GfdOperators<Dim> &op, const double *phi, PetscReal *amax);
  PetscErrorCode projectAgain(PetscReal dt, const GfdOperators<Dim> &op);
  PetscErrorCode subtractOldPressureGradient(PetscReal dt);
  void           markWallJumpRows();
  // A wall row of the PPE takes the velocity form of its source (not the increment u* - u).
  bool           wallRowKeepsVelocityForm(PetscInt i) const { return opt_.wallRhs == 0 || jumpRow_[i]; }
  void           ppeRightHandSide(PetscReal dt, const GfdOperators<Dim> &op, bool bodyForce = true);
  void           relaxCarriedDivergence(PetscReal dt, const GfdOperators<Dim> &op, const double *ud);
  void           carriedDivergence(const GfdOperators<Dim> &op, const double *ud, std::vector<double> &out);
  const double  *ppeVelocity(const double *u, std::vector<double> &copy);
  void           storeRowResidual(const GfdOperators<Dim> &op);
  PetscErrorCode solveBalancePressure(PetscReal dt, const GfdOperators<Dim> &op);
  PetscErrorCode advectAndShift(PetscReal dt);
  PetscErrorCode remeshVelocity(PetscReal dt);
  PetscErrorCode remeshAdvecting(PetscReal dt, const double **a);
  PetscErrorCode diagnose(bool afterProjection);
  PetscErrorCode reportCarried(const double *carried);
  PetscErrorCode checkHealth(PetscReal dt);
  PetscErrorCode checkStencils();
  PetscErrorCode checkParticleCount();
  PetscErrorCode writeOutput();
  PetscErrorCode monitor(bool force);
  PetscErrorCode fail(PetscInt gid, const char *what);
  PetscErrorCode countParticles(PetscInt counts[3]) const;
  PetscErrorCode readRunOptions();
  PetscErrorCode buildPhysics();
  PetscErrorCode setUpSolvers();
  PetscErrorCode checkOptionCombinations();
  PetscErrorCode createCloud();
  PetscErrorCode printStartUp();
  PetscErrorCode restart();
  PetscErrorCode setUpResolution();
  PetscErrorCode collectTermHooks();
  PetscErrorCode beginTermStep();
  PetscErrorCode endTermStep(PetscReal dt);
  TermContext<Dim> termContext(const GfdOperators<Dim> &op, PetscReal dt);
  PetscErrorCode reportConserved();
  PetscErrorCode checkStop(std::string *why);
  PetscErrorCode reportMemory();
  const double  *pressureWeight() const { return weightTerm_ ? weightTerm_->pressureWeight() : nullptr; }

  MPI_Comm                              comm_ = MPI_COMM_NULL;
  PetscMPIInt                           rank_ = 0, size_ = 1;
  RunOptions                            opt_;
  std::unique_ptr<Scene<Dim>>           scene_;
  std::vector<std::unique_ptr<Term<Dim>>> terms_;
  // What the terms ask of the time loop (collectTermHooks): the term whose gamma weights the
  // pressure (eqs. 14, 22; null for one phase), scalar fields extended to the walls, fields the
  // shifting corrects, and a conserved scalar reported at every snapshot.
  Term<Dim>                            *weightTerm_ = nullptr;
  std::vector<int>                      wallExtended_, shifted_;
  int                                   conserved_ = -1;
  const char                           *conservedName_ = "";
  double                                conserved0_ = -1;
  PetscInt                              limitedTotal_ = 0;
  Point<Dim>                            gravity_ = Point<Dim>::Zero(); // the scene's body force, for the PPE's hydrostatic rows
  ParticleSet<Dim>                      ps_;
  Decomposition<Dim>                    decomp_;
  Halo<Dim>                             halo_;
  NeighborList                          nl_;
  Stencils<Dim>                         st_;
  Projection<Dim>                       ppe_;
  ExactRows<Dim>                        exact_;
  OrthogonalProjection<Dim>             orth_;
  Shifting<Dim>                         shifting_;
  WallMirror<Dim>                       mirror_;
  CornerSubtraction<Dim>                corner_;
  VelocityFilter<Dim>                   filter_;
  struct FrozenProbe { // what frozenStepBegin holds until frozenStepEnd
    ParticleSet<Dim>      saved;
    std::vector<PetscInt> fluid;
    std::vector<double>   advecting, col;
    PetscInt              nu = 0, np = 0, nr = 0, offset = 0, total = 0;
    PetscReal             dt = 0;
    bool                  terms = false, remesh = false, active = false;
  } frozen_;
  bool                                  homogeneous_ = false; // wall velocities zero (frozen-operator probes)
  TimeStep                              timeStep_;
  XdmfSeries                            xdmf_;
  int                                   vel_ = -1, p_ = -1, normal_ = -1, div_ = -1, wallVel_ = -1, phi_ = -1, pb_ = -1, res_ = -1;
  // h_ is the largest smoothing length; on a graded cloud (field smoothing_length, hField_ >= 0)
  // each particle has its own and hMin_ is the smallest, which sets the time step.
  int                                   hField_ = -1;
  PetscReal                             hMin_ = 0;
  PetscBool remeshLimit_ = PETSC_TRUE;
  PetscReal remeshReach_ = 1.5; // -remesh_limit_reach, in units of h
  PetscReal remeshLimitRadius_ = 0; // -remesh_limit_radius: 0 clips everywhere
  std::vector<char> remeshLimited_; // the particles the limiter clips, with -remesh_limit_radius
  PetscInt  remeshDegree_ = 2;
  PetscBool remeshAboutDeparture_ = PETSC_FALSE;
  PetscBool remeshMidpoint_       = PETSC_FALSE; // -remesh_departure midpoint
  double    remeshLimitReach() const { return remeshLimit_ ? remeshReach_ : 0.0; }
  const char *remeshLimitedMask(); // null: every fluid particle
  PetscReal hAt(PetscInt i) const { return hField_ >= 0 ? ps_.data(hField_)[i] : h_; }
  double    volumeAt(PetscInt i) const; // the area (volume) particle i stands for
  PetscReal                             h_ = 0, support_ = 0, t_ = 0, tStart_ = 0, nextOutput_ = 0, amax_ = 0, wallStart_ = 0;
  PetscInt                              stepCount_ = 0, rebuilds_ = 0, fallbacks_ = 0, initialCount_[3] = {-1, -1, -1};
  bool                                  rebuilt_ = true;
  std::vector<Point<Dim>>               xBuilt_;  // owned positions at the last neighbour build
  std::vector<Point<Dim>>               xFitted_; // owned positions at the last stencil build
  bool                                  stencilsChanged_ = true; // since the PPE matrix was assembled
  PetscInt                              stencilBuilds_ = 0, ppeAssemblies_ = 0;
  std::vector<PetscInt>                 rowIndex_;
  std::vector<char>                     jumpRow_; // non-fluid particles whose support holds a jump of the wall velocity
  std::vector<double>                   ustar_, uppe_, acc_, rhs_, work_, shift_, tau_, again_, advect_, midpoint_, carried_, filterWall_, increment_, balanceRhs_; // per-step work arrays, kept to reuse their storage
  ParticleSet<Dim>                      good_; // state at the start of the step, written on failure
  PetscReal                             goodT_ = 0;
  std::deque<std::pair<PetscReal, PetscReal>> keHistory_;
  StepReport                            report_;
  StopRequest                           stop_;
  PetscReal                             slowestStep_ = 0, lastWrite_ = 0; // wall seconds, for -max_wall_time
};

} // namespace gfdmix
