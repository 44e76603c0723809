# Tests of analyze/, one executable per concept folder (tests/analyze/<concept>/ mirrors
# analyze/src/<concept>/). Command-line tests run the grancorr-analyze executable.
grancorr_add_test(test_analyze_frames SOURCES frames/test_frame_source.cpp LIBS grancorr_analyze)
grancorr_add_test(test_analyze_correlation
  SOURCES correlation/test_pair_correlation.cpp correlation/test_fft_correlation.cpp
          correlation/test_hybrid_correlation.cpp correlation/test_time_average.cpp
  LIBS grancorr_analyze)
grancorr_add_test(test_analyze_xi
  SOURCES xi/test_xi_estimators.cpp xi/test_xi_bootstrap.cpp xi/test_xi_coverage.cpp xi/test_anisotropy.cpp
          xi/test_xi_chain.cpp
  LIBS grancorr_analyze)
# Issue 20: the estimators on real sheared runs (the data samples through grancorr-analyze corr).
grancorr_add_test(test_analyze_xi_real SOURCES xi/test_xi_real_runs.cpp LIBS grancorr_analyze grancorr_formats)
target_compile_definitions(test_analyze_xi_real PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>")
add_dependencies(test_analyze_xi_real grancorr-analyze)
grancorr_add_test(test_analyze_forces
  SOURCES forces/test_force_binary_collision.cpp forces/test_force_statistics.cpp forces/test_force_clusters.cpp
  LIBS grancorr_analyze)
# Force statistics on simulator output (a test-only dependency on grancorr_sim).
grancorr_add_test(test_analyze_forces_simulated
  SOURCES forces/test_force_simulated.cpp
  LIBS grancorr_analyze grancorr_sim nlohmann_json::nlohmann_json)
target_compile_definitions(test_analyze_forces_simulated PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>"
                           GRANCORR_SIM_EXE="$<TARGET_FILE:grancorr-sim>")
add_dependencies(test_analyze_forces_simulated grancorr-analyze grancorr-sim)
grancorr_add_test(test_analyze_stats SOURCES stats/test_kde.cpp LIBS grancorr_analyze)
grancorr_add_test(test_analyze_batch SOURCES batch/test_batch_state_diagram.cpp LIBS grancorr_analyze GSL::gsl)
grancorr_add_test(test_analyze_pictures
  SOURCES pictures/test_snapshot.cpp pictures/test_figure.cpp pictures/test_batch_plots.cpp
          pictures/test_results_figures.cpp
          pictures/test_comparison_figures.cpp
  LIBS grancorr_analyze PkgConfig::CAIRO)
# The plot figures are made from real results, by the grancorr-analyze executable.
target_compile_definitions(test_analyze_pictures PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>")
add_dependencies(test_analyze_pictures grancorr-analyze)
# The subcommands, run as a user runs them.
grancorr_add_test(test_analyze_cli
  SOURCES cli/test_corr_command.cpp cli/test_xi_command.cpp cli/test_xi_trajectory_chain.cpp
          cli/test_forces_command.cpp cli/test_option_tables.cpp cli/test_corr_time_average.cpp
  LIBS grancorr_analyze nlohmann_json::nlohmann_json)
target_compile_definitions(test_analyze_cli PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>")
add_dependencies(test_analyze_cli grancorr-analyze)
# Issue 19: option checks of both programs, pooled runs, batch inputs, the fft chain (data samples);
# issue 20: corr --forces contacts-persistent|contacts-new on a real run.
grancorr_add_test(test_analyze_cli_checks
  SOURCES cli/test_option_checks.cpp cli/test_pooled_runs_and_batch_inputs.cpp cli/test_fft_empty_bins_chain.cpp
          cli/test_corr_contact_age.cpp
  LIBS grancorr_formats nlohmann_json::nlohmann_json)
target_compile_definitions(test_analyze_cli_checks PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>"
                           GRANCORR_SIM_EXE="$<TARGET_FILE:grancorr-sim>")
add_dependencies(test_analyze_cli_checks grancorr-analyze grancorr-sim)
# figure: several runs on one figure, on results made from the data samples; PNGs read back with cairo.
grancorr_add_test(test_analyze_cli_figure SOURCES cli/test_figure_command.cpp LIBS grancorr_analyze PkgConfig::CAIRO)
target_compile_definitions(test_analyze_cli_figure PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>")
add_dependencies(test_analyze_cli_figure grancorr-analyze)
if(GRANCORR_WITH_MPI)  # corr frame blocks under mpirun equal serial
  grancorr_add_test(test_analyze_cli_mpi SOURCES cli/test_corr_mpi.cpp LIBS grancorr_formats grancorr_hdf5)
  target_compile_definitions(test_analyze_cli_mpi PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>"
                             GRANCORR_MPIEXEC="${GRANCORR_MPIEXEC}")
  add_dependencies(test_analyze_cli_mpi grancorr-analyze)
endif()
# Issue 21: grancorr-analyze import of LAMMPS / LIGGGHTS dumps (data-samples/lammps).
grancorr_add_test(test_analyze_import SOURCES import/test_import.cpp
  LIBS grancorr_analyze nlohmann_json::nlohmann_json ZLIB::ZLIB)
target_compile_definitions(test_analyze_import PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>")
add_dependencies(test_analyze_import grancorr-analyze)
# The frictional pair path (data-samples/lammps-friction).
grancorr_add_test(test_analyze_import_friction SOURCES import/test_import_friction.cpp
  LIBS grancorr_analyze)
target_compile_definitions(test_analyze_import_friction PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>")
add_dependencies(test_analyze_import_friction grancorr-analyze)
