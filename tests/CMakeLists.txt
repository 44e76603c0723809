include(Catch)
# One Catch2 main shared by all test executables (compiling it once saves minutes on 2 cores).
add_library(grancorr_catch_main STATIC catch_main.cpp)
target_link_libraries(grancorr_catch_main PUBLIC Catch2::Catch2)

# grancorr_add_test(NAME SOURCES... LIBS ...): one test executable, its cases registered with ctest.
function(grancorr_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE grancorr_catch_main ${T_LIBS})
  # Tests include their shared helpers from the tests root: "common/temp_dir.hpp", "formats/random_run.hpp".
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE GRANCORR_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             GRANCORR_BINARY_DIR="${CMAKE_BINARY_DIR}")
  grancorr_warnings(${name})
  catch_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} DISCOVERY_MODE PRE_TEST)
endfunction()

add_subdirectory(formats)
add_subdirectory(support)
add_subdirectory(sim)
add_subdirectory(analyze)
add_subdirectory(integration)
add_subdirectory(scripts)
add_subdirectory(fuzz)
if(GRANCORR_BUILD_BENCH)
  add_subdirectory(bench)
endif()
