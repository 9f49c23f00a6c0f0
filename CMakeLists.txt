# gfdmix: MPI-parallel meshless GFD solver for incompressible fluid-solid mixtures.
cmake_minimum_required(VERSION 3.22)
project(gfdmix VERSION 0.1.0 LANGUAGES C CXX)

option(GFDMIX_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GFDMIX_WERROR "Treat warnings as errors" OFF)

include(cmake/Dependencies.cmake)

# Core library: explicit source list, one file per concept (see docs/architecture.md).
add_library(gfdmix_core
  src/core/options.cpp
  src/core/log_events.cpp
  src/core/arnoldi.cpp
  src/particles/particle_set.cpp
  src/parallel/decomposition.cpp
  src/parallel/exchange.cpp
  src/parallel/migrate.cpp
  src/parallel/halo.cpp
  src/neighbors/neighbor_list.cpp
  src/gfd/kernel.cpp
  src/gfd/stencil.cpp
  src/gfd/operators.cpp
  src/gfd/polynomial_refit.cpp
  src/io/snapshot_writer.cpp
  src/io/snapshot_reader.cpp
  src/io/xdmf_series.cpp
  src/physics/viscosity.cpp
  src/physics/convection.cpp
  src/physics/body_force.cpp
  src/physics/mixture_material.cpp
  src/physics/solid_fraction.cpp
  src/physics/mixture_viscosity.cpp
  src/physics/interphase_shear.cpp
  src/physics/term_registry.cpp
  src/scenes/cavity.cpp
  src/scenes/scene_registry.cpp
  src/solver/corner_subtraction.cpp
  src/solver/velocity_filter.cpp
  src/solver/exact_rows.cpp
  src/solver/orthogonal_projection.cpp
  src/solver/gradient_matrix.cpp
  src/solver/projection.cpp
  src/solver/remesh.cpp
  src/solver/time_step.cpp
  src/solver/shifting.cpp
  src/solver/wall_mirror.cpp
  src/app/stop_request.cpp
  src/app/simulation.cpp
  src/app/simulation_setup.cpp
  src/app/simulation_projection.cpp
  src/app/simulation_diagnostics.cpp
  src/app/frozen_step_operator.cpp
  src/app/frozen_spectrum.cpp
)
target_include_directories(gfdmix_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(gfdmix_core PUBLIC cxx_std_17)
set_target_properties(gfdmix_core PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_link_libraries(gfdmix_core PUBLIC PkgConfig::PETSC MPI::MPI_CXX gfdmix::hdf5 gfdmix::metis Eigen3::Eigen)
target_compile_options(gfdmix_core PRIVATE -Wall -Wextra $<$<BOOL:${GFDMIX_WERROR}>:-Werror>)

add_executable(gfdmix src/main.cpp)
target_link_libraries(gfdmix PRIVATE gfdmix_core)
target_compile_options(gfdmix PRIVATE -Wall -Wextra $<$<BOOL:${GFDMIX_WERROR}>:-Werror>)
set_target_properties(gfdmix PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
install(TARGETS gfdmix RUNTIME DESTINATION bin)

if(GFDMIX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
