cmake_minimum_required(VERSION 3.22)
project(parabench VERSION 0.1.0 LANGUAGES C CXX)

# parabench: structural dynamics of parachutes (cable-reinforced membranes) and a
# testbed of time integrators. All dependencies are Debian packages and required.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PARA_WERROR "Treat compiler warnings as errors" OFF)
add_compile_options(-Wall -Wextra)
if(PARA_WERROR)
  add_compile_options(-Werror)
endif()
# The libFuzzer targets of tests/fuzz (scripts/fuzz.sh): clang only, every library instrumented
# for coverage with AddressSanitizer and UndefinedBehaviorSanitizer (any finding aborts).
option(PARA_FUZZ "Build the fuzz targets of tests/fuzz (clang, libFuzzer; see scripts/fuzz.sh)" OFF)
if(PARA_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -gline-tables-only)
  add_link_options(-fsanitize=address,undefined)
endif()

# --- dependencies (all required) -------------------------------------------------------
find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(MPI COMPONENTS C QUIET)   # Debian's SUNDIALS config names MPI::MPI_C in its PETSc target
find_package(SUNDIALS 6.4 REQUIRED COMPONENTS ida kinsol sunlinsolklu sunmatrixsparse nvecserial)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5-serial)

# SuiteSparse 5.x on Debian ships no CMake package: headers under include/suitesparse.
find_path(SUITESPARSE_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
foreach(lib klu cholmod amd colamd btf suitesparseconfig)
  find_library(SUITESPARSE_${lib}_LIBRARY ${lib} REQUIRED)
  list(APPEND SUITESPARSE_LIBRARIES ${SUITESPARSE_${lib}_LIBRARY})
endforeach()
add_library(para_suitesparse INTERFACE)
target_include_directories(para_suitesparse SYSTEM INTERFACE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(para_suitesparse INTERFACE ${SUITESPARSE_LIBRARIES})
add_library(SuiteSparse::klu_cholmod ALIAS para_suitesparse)

# Source revision, recorded by every run: stamped at build time (src/CMakeLists.txt, cmake/version_stamp.cmake).

enable_testing()

# --- libraries, in dependency order ----------------------------------------------------
add_subdirectory(src)            # para::core
add_subdirectory(integrators)    # para::integrators (links para::core only)
add_subdirectory(problems)       # para::problems    (links para::core only)
add_subdirectory(src/app)        # thin executables
add_subdirectory(tests)          # para_tests
add_subdirectory(bench)          # para_bench
if(PARA_FUZZ)
  add_subdirectory(tests/fuzz)   # fuzz_json, fuzz_gmsh, fuzz_scene
endif()

# The sources follow .clang-format (a test, so CI checks it).
find_program(PARA_CLANG_FORMAT NAMES clang-format clang-format-14)
add_test(NAME format.clang_format
         COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${PARA_CLANG_FORMAT} -DROOT=${CMAKE_SOURCE_DIR}
                 -P ${CMAKE_SOURCE_DIR}/scripts/check_format.cmake)
# studies/ holds scripts run with Debian's /usr/bin/python3 on run files; nothing to build.
