grancorr_add_test(test_formats
  SOURCES test_lees_edwards.cpp test_names.cpp test_trajectory_io.cpp test_bad_input.cpp test_swmr_kill.cpp
          test_external_readers.cpp test_results_file.cpp test_results_groups.cpp test_sweep_manifest.cpp
          test_checksums.cpp
  LIBS grancorr_formats grancorr_hdf5)
