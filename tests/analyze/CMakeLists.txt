# Tests of analyze/: one grancorr_add_test block per concept (each helper adds its own block).
# Force–force correlation (issue 4): direct, FFT, block errors, the corr command.
grancorr_add_test(test_corr
  SOURCES test_pair_correlation.cpp test_block_errors.cpp test_fft_correlation.cpp test_hybrid_correlation.cpp test_frame_source.cpp test_helper_threads.cpp
  LIBS grancorr_analyze)
grancorr_add_test(test_corr_command
  SOURCES test_corr_command.cpp
  LIBS grancorr_analyze nlohmann_json::nlohmann_json)
target_compile_definitions(test_corr_command PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>")
add_dependencies(test_corr_command grancorr-analyze)
# Correlation-length estimators and the anisotropy ξ(θ) (issue 5).
grancorr_add_test(test_xi
  SOURCES test_xi_estimators.cpp test_xi_bootstrap.cpp test_xi_coverage.cpp test_anisotropy.cpp test_xi_chain.cpp
  LIBS grancorr_analyze)
grancorr_add_test(test_xi_command
  SOURCES test_xi_command.cpp test_xi_trajectory_chain.cpp
  LIBS grancorr_analyze nlohmann_json::nlohmann_json)
target_compile_definitions(test_xi_command PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>")
add_dependencies(test_xi_command grancorr-analyze)
# Contact-force statistics (issue 6): binary-collision forces, KDE f_max, P(f), clusters.
grancorr_add_test(test_forces
  SOURCES test_force_binary_collision.cpp test_kde.cpp test_force_statistics.cpp test_force_clusters.cpp
  LIBS grancorr_analyze)
grancorr_add_test(test_forces_command
  SOURCES test_forces_command.cpp
  LIBS grancorr_formats nlohmann_json::nlohmann_json)
target_compile_definitions(test_forces_command PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>")
add_dependencies(test_forces_command grancorr-analyze)
# Force statistics on simulator output (test-only dependency on grancorr_sim).
grancorr_add_test(test_force_simulated
  SOURCES test_force_simulated.cpp
  LIBS grancorr_analyze grancorr_sim nlohmann_json::nlohmann_json)
target_compile_definitions(test_force_simulated PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>"
                           GRANCORR_SIM_EXE="$<TARGET_FILE:grancorr-sim>")
add_dependencies(test_force_simulated grancorr-analyze grancorr-sim)
grancorr_add_test(test_snapshot SOURCES test_snapshot.cpp LIBS grancorr_analyze PkgConfig::CAIRO)
grancorr_add_test(test_figure SOURCES test_figure.cpp LIBS grancorr_analyze PkgConfig::CAIRO)
# The MPI world (issue 7): collectives under mpirun when built with MPI.
grancorr_add_test(test_mpi_world SOURCES test_mpi_world.cpp LIBS grancorr_analyze)
if(GRANCORR_WITH_MPI)
  add_executable(grancorr-mpi-world-probe mpi_world_probe.cpp)
  target_link_libraries(grancorr-mpi-world-probe PRIVATE grancorr_analyze)
  grancorr_warnings(grancorr-mpi-world-probe)
  target_compile_definitions(test_mpi_world PRIVATE GRANCORR_MPIEXEC="${GRANCORR_MPIEXEC}"
                             GRANCORR_MPI_PROBE_EXE="$<TARGET_FILE:grancorr-mpi-world-probe>")
  add_dependencies(test_mpi_world grancorr-mpi-world-probe)
endif()
# Batch analysis (issue 7): quantities derived across runs.
grancorr_add_test(test_batch_state_diagram SOURCES test_batch_state_diagram.cpp LIBS grancorr_analyze GSL::gsl)
if(GRANCORR_WITH_MPI)  # corr frame blocks under mpirun equal serial
  grancorr_add_test(test_corr_mpi SOURCES test_corr_mpi.cpp LIBS grancorr_formats grancorr_hdf5)
  target_compile_definitions(test_corr_mpi PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>"
                             GRANCORR_MPIEXEC="${GRANCORR_MPIEXEC}")
  add_dependencies(test_corr_mpi grancorr-analyze)
endif()
# Batch-table figures (issue 8): known points at their pixels.
grancorr_add_test(test_batch_plots SOURCES test_batch_plots.cpp LIBS grancorr_analyze PkgConfig::CAIRO)
