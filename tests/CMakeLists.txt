# gfdmix test suite: GoogleTest binaries run under mpiexec at several rank counts, plus case runs.
set(GFDMIX_MPIEXEC ${MPIEXEC_EXECUTABLE})
set(GFDMIX_MPI_FLAGS --oversubscribe ${MPIEXEC_PREFLAGS})
# Open MPI refuses root without these; harmless otherwise.
set(GFDMIX_TEST_ENV "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")

# LAPACK (a dependency of petsc-dev) for the dense eigenvalues of the frozen-step tests.
find_package(LAPACK REQUIRED)
add_library(gfdmix_test_main STATIC unit/petsc_gtest_main.cpp)
target_link_libraries(gfdmix_test_main PUBLIC gfdmix_core GTest::gtest LAPACK::LAPACK)
set_target_properties(gfdmix_test_main PROPERTIES CXX_STANDARD 17)

# gfdmix_add_test(NAME <name> SOURCES <files> RANKS <n...> [LABELS <l...>] [TIMEOUT <s>])
function(gfdmix_add_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT" "SOURCES;RANKS;LABELS" ${ARGN})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 120)
  endif()
  add_executable(test_${T_NAME} ${T_SOURCES})
  target_link_libraries(test_${T_NAME} PRIVATE gfdmix_test_main)
  target_compile_options(test_${T_NAME} PRIVATE -Wall -Wextra)
  set_target_properties(test_${T_NAME} PROPERTIES CXX_STANDARD 17)
  foreach(n ${T_RANKS})
    add_test(NAME ${T_NAME}_np${n}
             COMMAND ${GFDMIX_MPIEXEC} ${MPIEXEC_NUMPROC_FLAG} ${n} ${GFDMIX_MPI_FLAGS}
                     $<TARGET_FILE:test_${T_NAME}> ${MPIEXEC_POSTFLAGS})
    set_tests_properties(${T_NAME}_np${n} PROPERTIES TIMEOUT ${T_TIMEOUT} PROCESSORS ${n}
                         LABELS "${T_LABELS};np${n}" ENVIRONMENT "${GFDMIX_TEST_ENV}")
  endforeach()
endfunction()

gfdmix_add_test(NAME particle_set SOURCES unit/test_particle_set.cpp RANKS 1 LABELS unit)
gfdmix_add_test(NAME decomposition SOURCES unit/test_decomposition.cpp RANKS 1 2 3 LABELS parallel)
gfdmix_add_test(NAME neighbor_list SOURCES unit/test_neighbor_list.cpp RANKS 1 2 LABELS unit)
gfdmix_add_test(NAME gfd_operators SOURCES unit/test_gfd_operators.cpp RANKS 1 2 LABELS numerics)
gfdmix_add_test(NAME shifting SOURCES unit/test_shifting.cpp RANKS 1 2 LABELS numerics)
gfdmix_add_test(NAME singular_flow SOURCES unit/test_singular_flow.cpp RANKS 1 LABELS numerics)
gfdmix_add_test(NAME lid_profile SOURCES unit/test_lid_profile.cpp RANKS 1 LABELS numerics)
gfdmix_add_test(NAME wall_mirror SOURCES unit/test_wall_mirror.cpp RANKS 1 2 LABELS numerics)
gfdmix_add_test(NAME velocity_filter SOURCES unit/test_velocity_filter.cpp RANKS 1 2 LABELS numerics)
gfdmix_add_test(NAME graded_cloud SOURCES unit/test_graded_cloud.cpp RANKS 1 2 LABELS numerics)
gfdmix_add_test(NAME wall_divergence SOURCES unit/test_wall_divergence.cpp RANKS 1 2 LABELS numerics)
gfdmix_add_test(NAME ppe_manufactured SOURCES unit/test_ppe_manufactured.cpp RANKS 1 2 LABELS numerics TIMEOUT 300)
gfdmix_add_test(NAME projection_spectrum SOURCES unit/test_projection_spectrum.cpp RANKS 1 2 LABELS numerics TIMEOUT 900)
gfdmix_add_test(NAME frozen_spectrum SOURCES unit/test_frozen_spectrum.cpp RANKS 1 2 LABELS numerics TIMEOUT 300)
gfdmix_add_test(NAME stokes_decay SOURCES unit/test_stokes_decay.cpp RANKS 1 2 LABELS numerics TIMEOUT 600)
gfdmix_add_test(NAME projection_constructions SOURCES unit/test_projection_constructions.cpp RANKS 1 LABELS numerics TIMEOUT 600)
gfdmix_add_test(NAME mixture SOURCES unit/test_mixture.cpp RANKS 1 2 LABELS numerics)
gfdmix_add_test(NAME mixture_run SOURCES unit/test_mixture_run.cpp RANKS 1 2 LABELS cases TIMEOUT 300)
gfdmix_add_test(NAME cavity_run SOURCES unit/test_cavity_run.cpp RANKS 1 2 LABELS cases TIMEOUT 300)
gfdmix_add_test(NAME restart SOURCES unit/test_restart.cpp RANKS 1 2 LABELS cases TIMEOUT 300)
include(io.cmake OPTIONAL)
if(GFDMIX_IO_PYTHON)
  add_test(NAME tool_cavity_centerlines COMMAND ${GFDMIX_IO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_cavity_centerlines.py)
  set_tests_properties(tool_cavity_centerlines PROPERTIES TIMEOUT 120 LABELS "tools;np1")
  add_test(NAME tool_cavity_study COMMAND ${GFDMIX_IO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_cavity_study.py)
  set_tests_properties(tool_cavity_study PROPERTIES TIMEOUT 60 LABELS "tools;np1")
  add_test(NAME tool_cavity_mass_balance COMMAND ${GFDMIX_IO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_cavity_mass_balance.py)
  set_tests_properties(tool_cavity_mass_balance PROPERTIES TIMEOUT 60 LABELS "tools;np1")
  add_test(NAME tool_mac_richardson COMMAND ${GFDMIX_IO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_mac_richardson.py)
  set_tests_properties(tool_mac_richardson PROPERTIES TIMEOUT 60 LABELS "tools;np1")
  add_test(NAME tool_mac_swirl COMMAND ${GFDMIX_IO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_mac_swirl.py)
  set_tests_properties(tool_mac_swirl PROPERTIES TIMEOUT 60 LABELS "tools;np1")
  add_test(NAME tool_lattice_noise COMMAND ${GFDMIX_IO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_lattice_noise.py)
  set_tests_properties(tool_lattice_noise PROPERTIES TIMEOUT 60 LABELS "tools;np1")
  add_test(NAME tool_benchmark COMMAND ${GFDMIX_IO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_benchmark.py $<TARGET_FILE:gfdmix> ${CMAKE_CURRENT_BINARY_DIR}/tool_benchmark)
  set_tests_properties(tool_benchmark PROPERTIES TIMEOUT 60 LABELS "tools;np1" ENVIRONMENT "${GFDMIX_TEST_ENV}")
  # The two-phase cavity for 2 s on 2 ranks, then tools/mixture_cavity.py on its output.
  set(_mix ${CMAKE_CURRENT_BINARY_DIR}/tool_mixture_cavity)
  add_test(NAME tool_mixture_cavity_np2
           COMMAND bash -c "${GFDMIX_MPIEXEC} ${MPIEXEC_NUMPROC_FLAG} 2 ${GFDMIX_MPI_FLAGS} $<TARGET_FILE:gfdmix> -options_file ${PROJECT_SOURCE_DIR}/cases/cavity.opts -t_end 2 -output_interval 0.5 -output_dir ${_mix} > ${_mix}.log 2>&1 && ${GFDMIX_IO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_mixture_cavity.py ${_mix} ${_mix}.log")
  set_tests_properties(tool_mixture_cavity_np2 PROPERTIES TIMEOUT 120 PROCESSORS 2 LABELS "tools;np2" ENVIRONMENT "${GFDMIX_TEST_ENV}")
endif()
include(cases.cmake)

# Accuracy against published data: the shipped Re = 100 case at dx = 0.05 run to t = 30 on 2 ranks,
# scored against Ghia et al. (1982) through the XDMF by tools/cavity_centerlines.py. The score moves
# with round-off: 2.42 % in the study run, 3.08 % after a change of the code at round-off level, with
# the renormalised projection gradient; 2.45 % (2.2-2.8 % over t = 20-30) with the fit gradient
# (docs/cavity_results.md). The bound, 4 %, is above that spread and below the 5.57 % of the old
# wall-particle shifting, which it is there to catch. About 40 s.
if(GFDMIX_IO_PYTHON)
  set(_acc ${CMAKE_CURRENT_BINARY_DIR}/cavity_re100_accuracy)
  add_test(NAME cavity_re100_accuracy_np2
           COMMAND bash -c "${GFDMIX_MPIEXEC} ${MPIEXEC_NUMPROC_FLAG} 2 ${GFDMIX_MPI_FLAGS} $<TARGET_FILE:gfdmix> -options_file ${PROJECT_SOURCE_DIR}/cases/cavity_single_re100.opts -t_end 30 -monitor_interval 3000 -output_dir ${_acc} && ${GFDMIX_IO_PYTHON} ${PROJECT_SOURCE_DIR}/tools/cavity_centerlines.py --re 100 --json ${_acc}/centerlines.json ${_acc} && ${GFDMIX_IO_PYTHON} -c \"import json, sys; r = json.load(open('${_acc}/centerlines.json')); e = r['references']['ghia1982']['worst_max']; print('larger max error against Ghia: %.2f %%' % (100 * e)); sys.exit(0 if e < 0.04 else 1)\"")
  set_tests_properties(cavity_re100_accuracy_np2 PROPERTIES TIMEOUT 300 PROCESSORS 2 LABELS "cases;np2;accuracy" ENVIRONMENT "${GFDMIX_TEST_ENV}")
endif()
gfdmix_add_test(NAME shift_amplification SOURCES unit/test_shift_amplification.cpp RANKS 1 LABELS numerics)
