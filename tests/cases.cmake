# Every shipped options file runs a few steps with no unused option, on 2 ranks; bad input stops
# with a message naming the option, the value and the accepted range.
file(GLOB GFDMIX_CASE_FILES ${PROJECT_SOURCE_DIR}/cases/*.opts)
foreach(opts ${GFDMIX_CASE_FILES})
  get_filename_component(name ${opts} NAME_WE)
  add_test(NAME case_${name}_np2
           COMMAND ${GFDMIX_MPIEXEC} ${MPIEXEC_NUMPROC_FLAG} 2 ${GFDMIX_MPI_FLAGS} $<TARGET_FILE:gfdmix> -options_file ${opts}
                   -max_steps 5 -output_dir ${CMAKE_CURRENT_BINARY_DIR}/case_${name} -options_left)
  set_tests_properties(case_${name}_np2 PROPERTIES TIMEOUT 120 PROCESSORS 2 LABELS "cases;np2" ENVIRONMENT "${GFDMIX_TEST_ENV}"
                       FAIL_REGULAR_EXPRESSION "not used|Option left|ERROR" PASS_REGULAR_EXPRESSION "Run finished: max_steps reached")
endforeach()

# name | arguments | expected message
set(GFDMIX_BAD_INPUTS
  "negative_re|-re -5|Option -re = -5"
  "bad_dx|-dx 0.3|Option -dx = 0.3"
  "non_integer_cells|-dx 0.03|1/dx to be an integer"
  "unknown_scene|-scene nowhere|-scene nowhere is not a known scene"
  "bad_cfl|-cfl 2|Option -cfl = 2"
  "missing_options_file|-options_file /nonexistent/case.opts|nonexistent/case.opts"
  "unwritable_output|-output_dir /proc/gfdmix_out|/proc/gfdmix_out"
  "limit_without_fit|-shift_correction 1 -shift_limit|need -shift_correction 2 or 3, not 1"
  "solid_fraction_too_high|-mixture -alpha_right 0.7|-alpha_right 0.7: each must lie in"
  "negative_density|-mixture -rho_s -1|Option -rho_s = -1"
  "unknown_solid_scheme|-mixture -mix_scheme upwind|upwind"
  "lid_ramp_too_wide|-lid_profile ramped -lid_ramp 0.7|Option -lid_ramp = 0.7"
  "ramped_lid_moving_corners|-lid_profile ramped -lid_corners_moving|Options -lid_profile ramped and -lid_corners_moving"
  "mixture_with_subtraction|-mixture -singular_subtraction|-singular_subtraction is single-phase only"
  "mixture_with_balance_curvature|-mixture -dummy_tangential_curvature_source pressure|-dummy_tangential_curvature_source pressure is single-phase only"
  "balance_clip_out_of_range|-dummy_tangential_curvature_clip -1|-dummy_tangential_curvature_clip -1.: accepted 0"
  "balance_pressure_without_balance|-dummy_tangential_curvature_pressure predictor|-dummy_tangential_curvature_pressure predictor needs -dummy_tangential_curvature_source pressure"
  "relaxation_given_twice|-ppe_divergence_relaxation 0.01 -ppe_divergence_relaxation_cfl 0.2|-ppe_divergence_relaxation 0.01 and -ppe_divergence_relaxation_cfl 0.2: give one of the two"
  "bad_gravity|-gravity 1,2,3|-gravity takes 2 components"
  "gravity_with_pressure_increment|-gravity 0,-9.81 -pressure_increment 0.5|its hydrostatic part belongs to the old positions"
  "mixture_eulerian|-mixture -eulerian|-eulerian holds the particles fixed but does not advect"
  "graded_lagrangian|-refine_levels 2|A graded or stretched cloud (scene option -refine_levels > 0 or -stretch > 0) needs -eulerian"
  "dummy_layers_too_few|-dummy_layers 1|Option -dummy_layers = 1 is out of range: accepted [2, 16]"
  "refine_radius_off_lattice|-eulerian -refine_levels 1 -refine_radius 0.03|Option -refine_radius = 0.03: must be a positive multiple of -dx 0.05"
  "too_many_levels|-eulerian -refine_levels 5|Option -refine_levels = 5"
  "remesh_without_eulerian|-eulerian_convection remesh|-eulerian_convection remesh needs -eulerian"
  "remesh_with_hybrid_rows|-eulerian -eulerian_convection remesh -ppe_wall_rhs hybrid -projection_filter 0|-eulerian_convection remesh with -ppe_wall_rhs hybrid and -projection_filter 0"
  "remesh_fit_without_remesh|-remesh_centre departure|-remesh_degree 2 -remesh_centre departure needs -eulerian_convection remesh"
  "limit_radius_without_remesh|-remesh_limit_radius 0.2|-remesh_limit_radius 0.2 needs -eulerian_convection remesh with -remesh_limit"
  "remesh_degree_out_of_range|-eulerian -eulerian_convection remesh -remesh_degree 1|-remesh_degree 1 with -remesh_centre particle: accepted 2 to 4"
  "spectrum_basis_too_small|-frozen_spectrum 100 -frozen_spectrum_basis 3|-frozen_spectrum_basis 3: give 0 (never restart) or at least 4 vectors")
foreach(entry ${GFDMIX_BAD_INPUTS})
  string(REPLACE "|" ";" parts "${entry}")
  list(GET parts 0 name)
  list(GET parts 1 args)
  list(GET parts 2 message)
  add_test(NAME bad_input_${name}
           COMMAND bash -c "out=$($<TARGET_FILE:gfdmix> -max_steps 1 -output_dir ${CMAKE_CURRENT_BINARY_DIR}/bad_${name} ${args} 2>&1); rc=$?; echo \"$out\" | head -5; [ $rc -ne 0 ] && echo \"$out\" | grep -qF -- '${message}'")
  set_tests_properties(bad_input_${name} PROPERTIES ENVIRONMENT "${GFDMIX_TEST_ENV}" TIMEOUT 30 LABELS "cases;np1")
endforeach()

# A KSP that cannot converge (too few iterations allowed) is re-solved by the GMRES fallback, on 2
# ranks with migration changing the local sizes, and the run completes.
add_test(NAME ppe_fallback_np2
         COMMAND ${GFDMIX_MPIEXEC} ${MPIEXEC_NUMPROC_FLAG} 2 ${GFDMIX_MPI_FLAGS} $<TARGET_FILE:gfdmix> -options_file ${PROJECT_SOURCE_DIR}/cases/cavity_single_re100.opts
                 -max_steps 40 -monitor_interval 40 -ppe_ksp_max_it 30 -ppe_fallback_ksp_max_it 2000 -output_dir ${CMAKE_CURRENT_BINARY_DIR}/ppe_fallback)
set_tests_properties(ppe_fallback_np2 PROPERTIES TIMEOUT 120 PROCESSORS 2 LABELS "cases;np2" ENVIRONMENT "${GFDMIX_TEST_ENV}"
                     PASS_REGULAR_EXPRESSION "fallbacks +[1-9][0-9]* .*\nRun finished: max_steps reached")

# A run that blows up stops with a diagnosis and leaves its last good state: an absurd fixed time
# step at Re = 1000 (CFL 10) must stop with the cause, the step and the particle named. (With mirror
# shifting and the quadratic correction the scheme survives CFL 4, dt = 0.2, to t = 50.)
add_test(NAME blowup_diagnosed
         COMMAND bash -c "out=$($<TARGET_FILE:gfdmix> -options_file ${PROJECT_SOURCE_DIR}/cases/cavity_single_re1000.opts -dt 0.5 -t_end 50 -output_dir ${CMAKE_CURRENT_BINARY_DIR}/blowup 2>&1); rc=$?; echo \"$out\" | grep -E 'Run stopped|PPE solve failed' | head -3; [ $rc -ne 0 ] && echo \"$out\" | grep -q 'Run stopped at step' && test -s ${CMAKE_CURRENT_BINARY_DIR}/blowup/gfdmix.xmf")
set_tests_properties(blowup_diagnosed PROPERTIES TIMEOUT 120 LABELS "cases;np1" ENVIRONMENT "${GFDMIX_TEST_ENV}")

# Algebraic multigrid from the command line, on 2 ranks over enough steps that migration changes the
# local sizes (GAMG keeps sized coarse levels: the solver must be rebuilt then).
add_test(NAME ppe_gamg_np2
         COMMAND ${GFDMIX_MPIEXEC} ${MPIEXEC_NUMPROC_FLAG} 2 ${GFDMIX_MPI_FLAGS} $<TARGET_FILE:gfdmix> -options_file ${PROJECT_SOURCE_DIR}/cases/cavity_single_re100.opts
                 -dx 0.025 -max_steps 100 -monitor_interval 100 -ppe_pc_type gamg -output_dir ${CMAKE_CURRENT_BINARY_DIR}/ppe_gamg)
set_tests_properties(ppe_gamg_np2 PROPERTIES TIMEOUT 120 PROCESSORS 2 LABELS "cases;np2" ENVIRONMENT "${GFDMIX_TEST_ENV}"
                     FAIL_REGULAR_EXPRESSION "ERROR" PASS_REGULAR_EXPRESSION "Run finished: max_steps reached")

# Batch jobs: SIGUSR1 sent to mpirun (as a scheduler does before the wall-time limit) stops both
# ranks at the same step with a snapshot of it and exit status 0, and -restart continues from it.
set(_sig ${CMAKE_CURRENT_BINARY_DIR}/stop_on_signal)
add_test(NAME stop_on_signal_np2
         COMMAND bash -c "rm -rf ${_sig}; ${GFDMIX_MPIEXEC} ${MPIEXEC_NUMPROC_FLAG} 2 ${GFDMIX_MPI_FLAGS} $<TARGET_FILE:gfdmix> -options_file ${PROJECT_SOURCE_DIR}/cases/cavity_single_re100.opts -t_end 1000 -monitor_interval 10 -output_dir ${_sig} > ${_sig}.log 2>&1 & pid=$!; for i in $(seq 100); do grep -q '^step' ${_sig}.log 2>/dev/null && break; sleep 0.2; done; kill -USR1 $pid; wait $pid; rc=$?; cat ${_sig}.log | grep -E 'Run finished|restart point'; step=$(sed -n 's/^Run finished: stopped by SIGUSR1 at step \\([0-9]*\\),.*/\\1/p' ${_sig}.log); [ $rc -eq 0 ] && [ -n \"$step\" ] && test -s ${_sig}/snapshot_$(printf %06d $step).h5 && ${GFDMIX_MPIEXEC} ${MPIEXEC_NUMPROC_FLAG} 2 ${GFDMIX_MPI_FLAGS} $<TARGET_FILE:gfdmix> -options_file ${PROJECT_SOURCE_DIR}/cases/cavity_single_re100.opts -t_end 1000 -max_steps $((step + 5)) -output_dir ${_sig} -restart ${_sig} | grep -E \"Restart from .*step $step,|Run finished: max_steps reached at step $((step + 5))\" | wc -l | grep -qx 2")
set_tests_properties(stop_on_signal_np2 PROPERTIES TIMEOUT 120 PROCESSORS 2 LABELS "cases;np2" ENVIRONMENT "${GFDMIX_TEST_ENV}")

# -max_wall_time stops the run with a snapshot before the limit, leaving
# room for one more step (the log prints the wall time to 0.1 s).
add_test(NAME max_wall_time
         COMMAND bash -c "out=$($<TARGET_FILE:gfdmix> -options_file ${PROJECT_SOURCE_DIR}/cases/cavity_single_re100.opts -t_end 1000 -max_wall_time 3 -output_dir ${CMAKE_CURRENT_BINARY_DIR}/max_wall_time 2>&1); rc=$?; echo \"$out\" | grep 'Run finished'; wall=$(echo \"$out\" | sed -n 's/^Run finished: -max_wall_time 3 s reached.*wall time \\([0-9.]*\\) s.*/\\1/p'); [ $rc -eq 0 ] && [ -n \"$wall\" ] && awk -v w=$wall 'BEGIN { exit !(w > 1 && w < 3) }'")
set_tests_properties(max_wall_time PROPERTIES TIMEOUT 60 LABELS "cases;np1" ENVIRONMENT "${GFDMIX_TEST_ENV}")
