# Every dependency is a Debian 12 package; a missing one stops configuration with the package name.
find_package(PkgConfig QUIET)

macro(grancorr_require found debian_package what)
  if(NOT ${found})
    message(FATAL_ERROR "grancorr: ${what} not found. Install the Debian package '${debian_package}' "
                        "(or run scripts/install-deps.sh).")
  endif()
endmacro()

if(NOT PkgConfig_FOUND)
  message(FATAL_ERROR "grancorr: pkg-config not found. Install the Debian package 'pkg-config'.")
endif()

set(HDF5_PREFER_PARALLEL OFF)
find_package(HDF5 1.10 COMPONENTS C QUIET)
grancorr_require(HDF5_FOUND libhdf5-dev "HDF5 (C API)")
if(NOT TARGET grancorr_hdf5)
  add_library(grancorr_hdf5 INTERFACE)
  target_include_directories(grancorr_hdf5 SYSTEM INTERFACE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
  target_link_libraries(grancorr_hdf5 INTERFACE ${HDF5_C_LIBRARIES})
  target_compile_definitions(grancorr_hdf5 INTERFACE ${HDF5_C_DEFINITIONS})
  install(TARGETS grancorr_hdf5 EXPORT grancorrTargets)
endif()

find_package(Eigen3 3.4 QUIET NO_MODULE)
grancorr_require(Eigen3_FOUND libeigen3-dev "Eigen 3.4")

pkg_check_modules(FFTW3 QUIET IMPORTED_TARGET fftw3)
grancorr_require(FFTW3_FOUND libfftw3-dev "FFTW3")

pkg_check_modules(CAIRO QUIET IMPORTED_TARGET cairo)
grancorr_require(CAIRO_FOUND libcairo2-dev "cairo")

# PLplot draws the figures; its cairo driver (plplot-driver-cairo) writes PNG, SVG and PDF.
pkg_check_modules(PLPLOT QUIET IMPORTED_TARGET plplot)
grancorr_require(PLPLOT_FOUND libplplot-dev "PLplot")

find_package(GSL QUIET)
grancorr_require(GSL_FOUND libgsl-dev "GSL")

find_package(CLI11 QUIET CONFIG)
grancorr_require(CLI11_FOUND libcli11-dev "CLI11")

find_package(fmt QUIET CONFIG)
grancorr_require(fmt_FOUND libfmt-dev "fmt")

find_package(nlohmann_json 3 QUIET CONFIG)
grancorr_require(nlohmann_json_FOUND nlohmann-json3-dev "nlohmann-json")

find_package(tomlplusplus QUIET CONFIG)
grancorr_require(tomlplusplus_FOUND libtomlplusplus-dev "toml++")

find_package(Threads REQUIRED)

# zlib reads gzip-compressed LAMMPS / LIGGGHTS dumps (grancorr-analyze import).
find_package(ZLIB QUIET)
grancorr_require(ZLIB_FOUND zlib1g-dev "zlib")

# MPI distributes sweeps, batches and frame blocks across ranks. A build option, on by
# default when OpenMPI is found; without it the same commands run serially. The C API is used
# from C++: the CXX component without the deprecated C++ bindings (MPI_CXX_SKIP_MPICXX), so that
# a C++-only project consuming the installed package finds it too. grancorr_mpi carries the
# compile definition.
option(GRANCORR_WITH_MPI "Build MPI support (mpirun distributes runs and frame blocks)" ON)
add_library(grancorr_mpi INTERFACE)
if(GRANCORR_WITH_MPI)
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    target_link_libraries(grancorr_mpi INTERFACE MPI::MPI_CXX)
    target_compile_definitions(grancorr_mpi INTERFACE GRANCORR_HAVE_MPI=1)
    find_program(GRANCORR_MPIEXEC NAMES mpirun mpiexec HINTS ${MPI_CXX_COMPILER_DIR})
    message(STATUS "grancorr: MPI enabled (${MPI_CXX_VERSION}); mpiexec: ${GRANCORR_MPIEXEC}")
  else()
    message(STATUS "grancorr: MPI not found (Debian: libopenmpi-dev openmpi-bin); building without it")
    set(GRANCORR_WITH_MPI OFF)
  endif()
endif()
install(TARGETS grancorr_mpi EXPORT grancorrTargets)

if(GRANCORR_BUILD_TESTS)
  find_package(Catch2 2.13 QUIET CONFIG)
  grancorr_require(Catch2_FOUND catch2 "Catch2 2.13")
endif()
