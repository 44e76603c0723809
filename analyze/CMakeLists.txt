# grancorr_analyze: the analysis library, and grancorr-analyze. Uses formats only.
# Library: one concept per file (see README, architecture). Add sources to the list of their issue.
add_library(grancorr_analyze
  src/frame_source.cpp
  src/snapshot.cpp
  src/figure.cpp
  src/binary_collision.cpp
  src/kde.cpp
  src/force_statistics.cpp
  src/force_clusters.cpp
  src/correlation_result.cpp
  src/block_errors.cpp
  src/helper_threads.cpp
  src/pair_correlation.cpp
  src/fft_correlation.cpp
  src/hybrid_correlation.cpp
  src/bootstrap.cpp
  src/linear_fit.cpp
  src/xi_estimators.cpp
  src/anisotropy.cpp
  src/mpi_world.cpp
  src/state_diagram.cpp
  src/frame_block_reduction.cpp
  src/batch_plots.cpp
  src/batch_row.cpp
  src/batch_table.cpp
  src/manifest.cpp
  src/command_support.cpp
)
add_library(grancorr::analyze ALIAS grancorr_analyze)
target_include_directories(grancorr_analyze PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(grancorr_analyze PUBLIC grancorr_formats grancorr_support Eigen3::Eigen PkgConfig::FFTW3 GSL::gsl
                      Threads::Threads PkgConfig::CAIRO PkgConfig::PLPLOT PRIVATE fmt::fmt grancorr_mpi nlohmann_json::nlohmann_json)
grancorr_warnings(grancorr_analyze)
set_target_properties(grancorr_analyze PROPERTIES EXPORT_NAME analyze POSITION_INDEPENDENT_CODE ON)

# The executable: main.cpp dispatches to one NAME_command.cpp per subcommand.
add_executable(grancorr-analyze
  src/main.cpp
  src/info_command.cpp
  src/snapshot_command.cpp
  src/plot_command.cpp
  src/corr_command.cpp
  src/forces_command.cpp
  src/xi_command.cpp
  src/aniso_command.cpp
  src/run_subcommand.cpp
  src/batch_run.cpp
  src/batch_command.cpp
)
target_link_libraries(grancorr-analyze PRIVATE grancorr_analyze CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
grancorr_warnings(grancorr-analyze)

install(TARGETS grancorr_analyze grancorr-analyze EXPORT grancorrTargets)
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The direct pair kernel needs sqrt without errno to vectorise (corr, issue 4).
set_source_files_properties(src/pair_correlation.cpp src/fft_correlation.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
