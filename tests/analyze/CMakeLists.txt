# Tests of analyze/: one grancorr_add_test block per concept (each helper adds its own block).
# Force–force correlation (issue 4): direct, FFT, block errors, the corr command.
grancorr_add_test(test_corr
  SOURCES test_pair_correlation.cpp test_block_errors.cpp test_fft_correlation.cpp
  LIBS grancorr_analyze)
grancorr_add_test(test_corr_command
  SOURCES test_corr_command.cpp
  LIBS grancorr_analyze nlohmann_json::nlohmann_json)
target_compile_definitions(test_corr_command PRIVATE GRANCORR_ANALYZE_EXE="$<TARGET_FILE:grancorr-analyze>")
add_dependencies(test_corr_command grancorr-analyze)
