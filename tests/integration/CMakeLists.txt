# End-to-end tests of the executables.
add_executable(grancorr-sample-writer write_sample.cpp)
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
