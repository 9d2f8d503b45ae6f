# sphfdem — SPH–FDEM debris-flow / check-dam solver and its verification harness.
cmake_minimum_required(VERSION 3.25)
project(sphfdem VERSION 0.1.0 LANGUAGES C CXX)  # C: FindHDF5 probes with a C compiler

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SPHFDEM_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SPHFDEM_WERROR "Treat compiler warnings as errors" OFF)
# libFuzzer harnesses of the input readers (tests/fuzz/, the `fuzz` preset): clang only, since
# libFuzzer is part of clang's runtime. The replay of their committed corpora is built always.
option(SPHFDEM_FUZZ "Build the libFuzzer harnesses of the readers (needs clang)" OFF)
if(SPHFDEM_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SPHFDEM_FUZZ=ON needs clang (libFuzzer); configure with the fuzz preset "
                      "(CMAKE_CXX_COMPILER=clang++-14), not ${CMAKE_CXX_COMPILER_ID}")
endif()

# All binaries land in build/bin so that the documented path build/bin/sphfdem holds.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

# --- Dependencies: all from Debian packages (scripts/install-deps.sh installs them) ---------
find_package(Eigen3 3.3 REQUIRED NO_MODULE)   # Vec3, small dense linear algebra, eigenvalues
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)  # the debug preset is slow on purpose
find_package(CGAL REQUIRED)                   # Voronoi blocks (geometry/, one translation unit)
find_package(HDF5 REQUIRED COMPONENTS C)      # snapshots read by ParaView through XDMF
find_package(GSL REQUIRED)                    # seeded random numbers with a defined sequence
find_package(GDAL 3 REQUIRED)                 # DEM rasters: ESRI ASCII grids and GeoTIFF (io/dem_raster.cpp only)
find_package(OpenMP REQUIRED COMPONENTS CXX)  # threads over particles/elements (gather form)
find_package(tomlplusplus 3 REQUIRED)         # scene files (TOML, with line numbers per key)
find_package(CLI11 REQUIRED)                  # command-line interface
find_package(nlohmann_json 3 REQUIRED)        # result.json, run.json, summary.json
find_package(GTest REQUIRED)                  # unit tests

set(SPHFDEM_WARNINGS -Wall -Wextra -Wpedantic)
if(SPHFDEM_WERROR)
  list(APPEND SPHFDEM_WARNINGS -Werror)
endif()
set(SPHFDEM_SANITIZER_FLAGS "")
if(SPHFDEM_SANITIZE)
  set(SPHFDEM_SANITIZER_FLAGS -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_compile_options(${SPHFDEM_SANITIZER_FLAGS})
  add_link_options(${SPHFDEM_SANITIZER_FLAGS})
endif()

# Build information (git revision, compiler, flags) regenerated at every build, so
# `sphfdem --version` and run.json never report a stale revision.
string(TOUPPER "${CMAKE_BUILD_TYPE}" SPHFDEM_BUILD_TYPE_UPPER)
set(SPHFDEM_BUILD_INFO_CPP ${CMAKE_BINARY_DIR}/generated/build_info.cpp)
add_custom_target(sphfdem_build_info
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
    -DOUTPUT=${SPHFDEM_BUILD_INFO_CPP}
    "-DCOMPILER=${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
    -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
    "-DFLAGS=${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${SPHFDEM_BUILD_TYPE_UPPER}} ${SPHFDEM_SANITIZER_FLAGS}"
    -DVERSION=${PROJECT_VERSION}
    -P ${CMAKE_SOURCE_DIR}/cmake/BuildInfo.cmake
  BYPRODUCTS ${SPHFDEM_BUILD_INFO_CPP}
  VERBATIM
  COMMENT "Recording build information")

add_subdirectory(solver)
add_subdirectory(verification)

enable_testing()
add_subdirectory(tests)
