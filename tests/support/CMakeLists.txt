# Tests of support/: the machinery beneath sim and analyze, tested without either.
grancorr_add_test(test_support SOURCES test_worker_team.cpp test_block_mean.cpp test_block_series.cpp test_mpi_world.cpp
          test_child_process.cpp test_progress_line.cpp
  LIBS grancorr_support)
# The MPI world's collectives under mpirun when built with MPI (a test cannot run itself there).
if(GRANCORR_WITH_MPI)
  add_executable(grancorr-mpi-world-probe mpi_world_probe.cpp)
  target_link_libraries(grancorr-mpi-world-probe PRIVATE grancorr_support)
  grancorr_warnings(grancorr-mpi-world-probe)
  target_compile_definitions(test_support PRIVATE GRANCORR_MPIEXEC="${GRANCORR_MPIEXEC}"
                             GRANCORR_MPI_PROBE_EXE="$<TARGET_FILE:grancorr-mpi-world-probe>")
  add_dependencies(test_support grancorr-mpi-world-probe)
endif()
