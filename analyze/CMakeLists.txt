# grancorr_analyze: the analysis library, and grancorr-analyze. Uses formats only.
# Library: one concept per file, in concept folders (src/<concept>/, public headers in
# include/grancorr/analyze/<concept>/); the command line is src/cli/.
add_library(grancorr_analyze
  # frames/: which frames of which runs an analysis reads, and only the datasets it needs
  src/frames/frame_source.cpp
  # correlation/: C(ℓ), C(ℓ,θ) by direct pair sums, FFT and both (hybrid) behind one Correlator, the
  # method choice (cost model); results and block reduction
  src/correlation/correlation_result.cpp
  src/correlation/pair_correlation.cpp
  src/correlation/fft_correlation.cpp
  src/correlation/hybrid_correlation.cpp
  src/correlation/correlation_method.cpp
  src/correlation/correlator.cpp
  src/correlation/frame_block_reduction.cpp
  # xi/: correlation-length estimators, their curves from /corr, and the anisotropy ξ(θ)
  src/xi/xi_estimators.cpp
  src/xi/corr_curves.cpp
  src/xi/anisotropy.cpp
  # forces/: binary-collision forces, P(f) and f_max, force clusters
  src/forces/binary_collision.cpp
  src/forces/force_statistics.cpp
  src/forces/force_clusters.cpp
  # stats/: bootstrap, linear fits, kernel density estimates (block errors: support/block_statistics)
  src/stats/bootstrap.cpp
  src/stats/linear_fit.cpp
  src/stats/kde.cpp
  # batch/: one row per run, the table across runs, the state diagram
  src/batch/batch_row.cpp
  src/batch/batch_table.cpp
  src/batch/state_diagram.cpp
  # pictures/: figures (PLplot), frame snapshots (cairo), batch-table plots
  src/pictures/figure.cpp
  src/pictures/snapshot.cpp
  src/pictures/batch_plots.cpp
  src/pictures/results_figures.cpp
  src/pictures/comparison_figures.cpp
  src/pictures/panels.cpp
  # import/: LAMMPS and LIGGGHTS text dumps converted into grancorr trajectories
  src/import/dump_reader.cpp
  src/import/lammps_log.cpp
  src/import/dump_import.cpp
)
add_library(grancorr::analyze ALIAS grancorr_analyze)
# The importer's glob-pattern captures are the only std::regex of the libraries (cmake/Warnings.cmake).
grancorr_gcc_regex_workaround(src/import/dump_reader.cpp)
target_include_directories(grancorr_analyze PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(grancorr_analyze PUBLIC grancorr_formats grancorr_support Eigen3::Eigen PkgConfig::FFTW3 GSL::gsl
                      Threads::Threads PkgConfig::CAIRO PkgConfig::PLPLOT PRIVATE ZLIB::ZLIB fmt::fmt nlohmann_json::nlohmann_json)
grancorr_warnings(grancorr_analyze)
set_target_properties(grancorr_analyze PROPERTIES EXPORT_NAME analyze POSITION_INDEPENDENT_CODE ON)

# The executable: main.cpp dispatches to one NAME_command.cpp per subcommand.
add_executable(grancorr-analyze
  src/cli/main.cpp
  src/cli/command_support.cpp
  src/cli/option_table.cpp
  src/cli/info_command.cpp
  src/cli/snapshot_command.cpp
  src/cli/plot_command.cpp
  src/cli/figure_command.cpp
  src/cli/corr_command.cpp
  src/cli/forces_command.cpp
  src/cli/xi_command.cpp
  src/cli/aniso_command.cpp
  src/cli/run_subcommand.cpp
  src/cli/batch_run.cpp
  src/cli/batch_command.cpp
  src/cli/import_command.cpp
)
target_link_libraries(grancorr-analyze PRIVATE grancorr_analyze CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
grancorr_warnings(grancorr-analyze)

install(TARGETS grancorr_analyze grancorr-analyze EXPORT grancorrTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The direct pair kernel needs sqrt without errno to vectorise.
set_source_files_properties(src/correlation/pair_correlation.cpp src/correlation/fft_correlation.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
