cmake_minimum_required(VERSION 3.18)
project(IcePIC VERSION 0.1.0 LANGUAGES C)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(PkgConfig REQUIRED)
# PETSc 3.18 from Debian ships a pkg-config module named PETSc.
pkg_check_modules(PETSc REQUIRED IMPORTED_TARGET PETSc>=3.18)
# petscviewerhdf5.h includes <hdf5.h>, which lives under the Open MPI flavour of HDF5.
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5-openmpi)
# The output's dimension scales (netCDF-4's dimensions, which xarray reads) are HDF5's high-level library.
find_library(HDF5_HL_LIB NAMES hdf5_hl PATHS ${HDF5_LIBRARY_DIRS} NO_DEFAULT_PATH REQUIRED)
# Forcing files: netCDF-C built on the same (Open MPI) HDF5 as PETSc (Debian's libnetcdf-mpi-dev); its header is
# the one under its own prefix.
pkg_check_modules(NETCDF REQUIRED IMPORTED_TARGET netcdf-mpi)
pkg_get_variable(NETCDF_PREFIX netcdf-mpi prefix)
find_package(MPI REQUIRED COMPONENTS C)
find_library(MATH_LIB m)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)
# No code reads errno after a math call, and with errno out of the way sqrt() is one instruction rather than a test and
# a branch around a library call: the momentum kernels take several square roots a cell. The results are the same.
add_compile_options(-fno-math-errno)

# Everything but the driver is a library, so unit tests link the same code the application runs.
add_library(icepic_core STATIC
  src/log.c
  src/options.c
  src/grid.c
  src/particles.c
  src/particles_state.c
  src/interp.c
  src/density.c
  src/fit.c
  src/rheology.c
  src/forcing.c
  src/bandilu.c
  src/momentum/momentum.c
  src/momentum/residual.c
  src/momentum/scales.c
  src/momentum/jacobian.c
  src/momentum/matrix.c
  src/momentum/dual.c
  src/momentum/pc.c
  src/momentum/mg.c
  src/checkpoint.c
  src/checkpoint_options.c
  src/momentum/step.c
  src/momentum/evp.c
  src/files.c
  src/output.c
  src/json.c
  src/diagnostics.c
  src/probes.c
  src/tide.c
  src/eulerian.c
  src/mms.c
  src/ridging.c
  src/momentum/interface.c
  src/clock.c
  src/calendar.c
  src/gridded.c
  src/report.c
  src/cycle.c
  src/icepic.c)
target_include_directories(icepic_core PUBLIC include PRIVATE src)
target_include_directories(icepic_core BEFORE PRIVATE ${NETCDF_PREFIX}/include)
target_compile_definitions(icepic_core PRIVATE ICEPIC_VERSION_STRING="${PROJECT_VERSION}")
# The SPH sums of Eq. 16 (src/interp.c) select each term after computing it, branch-free so that they vectorise; the
# compiler does so only where a floating-point comparison may not trap. No term can raise an exception the select drops:
# the exponent is clamped and the smoothing lengths are positive.
set_source_files_properties(src/interp.c PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
target_link_libraries(icepic_core PUBLIC PkgConfig::PETSc PkgConfig::NETCDF ${HDF5_HL_LIB} PkgConfig::HDF5 MPI::MPI_C ${MATH_LIB})

add_executable(icepic src/main.c)
target_link_libraries(icepic PRIVATE icepic_core)

enable_testing()
add_subdirectory(tests)

# Benchmarks print figures; they are not tests.
add_executable(bench_pic tools/bench-pic.c)
target_include_directories(bench_pic PRIVATE src)
target_link_libraries(bench_pic PRIVATE icepic_core)

add_executable(bench_ilu tools/bench-ilu.c)
target_include_directories(bench_ilu PRIVATE src)
target_link_libraries(bench_ilu PRIVATE icepic_core)
