# Snapshot I/O tests: the GoogleTest suite at 1 and 2 ranks, and an end-to-end check in which a
# 2-rank run writes a known series and Python reads it back through gfdmix.xmf with h5py,
# sharing no code with the C++ writer or reader.
gfdmix_add_test(NAME snapshot_io SOURCES unit/test_snapshot_io.cpp RANKS 1 2 LABELS io)

# numpy and h5py come from Debian's interpreter, which need not be the first python3 on PATH.
set(GFDMIX_IO_PYTHON "" CACHE FILEPATH "Python 3 with numpy and h5py for the XDMF readback check")
if(NOT GFDMIX_IO_PYTHON)
  foreach(_py /usr/bin/python3 ${GFDMIX_PYTHON})
    execute_process(COMMAND ${_py} -c "import numpy, h5py" RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
    if(_rc EQUAL 0)
      set(GFDMIX_IO_PYTHON ${_py} CACHE FILEPATH "Python 3 with numpy and h5py for the XDMF readback check" FORCE)
      break()
    endif()
  endforeach()
endif()

set(_xdmf_dir ${CMAKE_CURRENT_BINARY_DIR}/xdmf_readback)
add_test(NAME xdmf_write_np2
         COMMAND ${GFDMIX_MPIEXEC} ${MPIEXEC_NUMPROC_FLAG} 2 ${GFDMIX_MPI_FLAGS} $<TARGET_FILE:test_snapshot_io> ${MPIEXEC_POSTFLAGS}
                 --gtest_filter=SnapshotIO.SeriesOfTwoSnapshots2D -output_dir ${_xdmf_dir})
set_tests_properties(xdmf_write_np2 PROPERTIES TIMEOUT 120 PROCESSORS 2 LABELS "io;np2" FIXTURES_SETUP xdmf_series ENVIRONMENT "${GFDMIX_TEST_ENV}")

if(GFDMIX_IO_PYTHON)
  add_test(NAME xdmf_readback_np2 COMMAND ${GFDMIX_IO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_xdmf_readback.py ${_xdmf_dir})
  set_tests_properties(xdmf_readback_np2 PROPERTIES TIMEOUT 60 LABELS "io;np2" FIXTURES_REQUIRED xdmf_series)
else()
  message(WARNING "No Python 3 with numpy and h5py (Debian: python3-numpy python3-h5py): xdmf_readback_np2 is not registered")
endif()

# -help and docs/options.md list the same gfdmix options (a module whose options -help does not show,
# or an option nobody documented, fails it).
if(GFDMIX_IO_PYTHON)
  add_test(NAME help_lists_documented_options
           COMMAND ${GFDMIX_IO_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_help_options.py $<TARGET_FILE:gfdmix>
                   ${PROJECT_SOURCE_DIR}/docs/options.md ${CMAKE_CURRENT_BINARY_DIR}/help_output)
  set_tests_properties(help_lists_documented_options PROPERTIES TIMEOUT 60 LABELS "tools;np1")
endif()
