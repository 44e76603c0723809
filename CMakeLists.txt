cmake_minimum_required(VERSION 3.25)
project(grancorr VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Contact Dynamics simulation and force-correlation analysis of granular shear flow")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GRANCORR_WERROR "Treat compiler warnings as errors (CI turns this on)" OFF)
option(GRANCORR_BUILD_TESTS "Build the Catch2 test suite" ON)
option(GRANCORR_BUILD_BENCH "Build the benchmark programs in tests/bench" ON)
option(GRANCORR_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(GRANCORR_FUZZ "Build the libFuzzer target tests/fuzz (clang only; instruments everything with ASan + UBSan)" OFF)

include(GNUInstallDirs)
include(cmake/Dependencies.cmake)
include(cmake/Warnings.cmake)
include(cmake/Revision.cmake)

add_subdirectory(formats)
add_subdirectory(support)
add_subdirectory(sim)
add_subdirectory(analyze)

if(GRANCORR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# --- install: executables, public headers, CMake package config -------------------------
include(CMakePackageConfigHelpers)
install(EXPORT grancorrTargets NAMESPACE grancorr:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/grancorr)
configure_package_config_file(cmake/grancorrConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/grancorrConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/grancorr)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/grancorrConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/grancorrConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/grancorrConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/grancorr)
