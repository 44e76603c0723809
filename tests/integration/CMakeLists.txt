# End-to-end tests of the executables.
add_executable(grancorr-sample-writer write_sample.cpp)
target_include_directories(grancorr-sample-writer PRIVATE ${CMAKE_SOURCE_DIR}/tests)
target_link_libraries(grancorr-sample-writer PRIVATE grancorr_formats)
grancorr_warnings(grancorr-sample-writer)

grancorr_add_test(test_cli_info
  SOURCES test_cli_info.cpp
  LIBS grancorr_formats nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_info PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>")
add_dependencies(test_cli_info grancorr-analyze)

grancorr_add_test(test_cli_plot
  SOURCES test_cli_plot.cpp
  LIBS grancorr_formats)
target_compile_definitions(test_cli_plot PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>")
add_dependencies(test_cli_plot grancorr-analyze)

grancorr_add_test(test_cli_sweep SOURCES test_cli_sweep.cpp LIBS grancorr_sim)
target_compile_definitions(test_cli_sweep PRIVATE GRANCORR_SIM_EXE="$<TARGET_FILE:grancorr-sim>")
add_dependencies(test_cli_sweep grancorr-sim)
if(GRANCORR_WITH_MPI AND GRANCORR_MPIEXEC)
  grancorr_add_test(test_cli_sweep_mpi SOURCES test_cli_sweep_mpi.cpp LIBS grancorr_sim)
  target_compile_definitions(test_cli_sweep_mpi PRIVATE GRANCORR_SIM_EXE="$<TARGET_FILE:grancorr-sim>"
                             GRANCORR_MPIEXEC="${GRANCORR_MPIEXEC}")
  add_dependencies(test_cli_sweep_mpi grancorr-sim)
endif()
grancorr_add_test(test_cli_batch
  SOURCES test_cli_batch.cpp
  LIBS grancorr_formats nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli_batch PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>")
if(GRANCORR_WITH_MPI AND GRANCORR_MPIEXEC)  # the mpirun -n 2 case
  target_compile_definitions(test_cli_batch PRIVATE GRANCORR_MPIEXEC="${GRANCORR_MPIEXEC}")
endif()
add_dependencies(test_cli_batch grancorr-analyze)

grancorr_add_test(test_cli_run_faults SOURCES test_cli_run_faults.cpp LIBS grancorr_formats)
target_compile_definitions(test_cli_run_faults PRIVATE GRANCORR_SIM_EXE="$<TARGET_FILE:grancorr-sim>")
add_dependencies(test_cli_run_faults grancorr-sim)

grancorr_add_test(test_cli_disk_full SOURCES test_cli_disk_full.cpp LIBS grancorr_formats)
target_compile_definitions(test_cli_disk_full PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>")
add_dependencies(test_cli_disk_full grancorr-analyze)

# Hostile files through every subcommand. The sanitize build runs each command several times
# slower: it takes 8 truncations and 8 flips per base file instead of 24 (the designed cases are
# the same), which keeps it near the release build's time.
grancorr_add_test(test_hostile_files SOURCES test_hostile_files.cpp LIBS grancorr_hdf5)
if(GRANCORR_SANITIZE)
  set(GRANCORR_HOSTILE_RANDOM_CASES 8)
else()
  set(GRANCORR_HOSTILE_RANDOM_CASES 24)
endif()
target_compile_definitions(test_hostile_files PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>"
                           GRANCORR_HOSTILE_RANDOM_CASES=${GRANCORR_HOSTILE_RANDOM_CASES})
add_dependencies(test_hostile_files grancorr-analyze)
