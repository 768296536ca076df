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
# A consumer of the installed libraries needs neither GoogleTest nor Google Benchmark.
option(PARA_BUILD_TESTS "Build the test suite (GoogleTest)" ON)
option(PARA_BUILD_BENCH "Build the benchmarks (Google Benchmark)" ON)
# -march=native: the element kernels for this machine's CPU (AVX2/AVX-512, FMA). Measured: the
# demo scene's Jacobian assembly −21 %, its residual unchanged (docs/performance.md). Off by
# default: a portable build gives the same bits on every x86-64 machine, which the committed
# study tables rely on (FMA contraction changes the last bits, and the chaotic parachute runs
# amplify them); packages must stay portable too.
option(PARA_NATIVE "Tune the code for this machine's CPU (-march=native)" OFF)
include(GNUInstallDirs)
add_compile_options(-Wall -Wextra)
if(PARA_NATIVE)
  # GCC 12's AVX-512 intrinsics headers trip -Wmaybe-uninitialized inside Eigen's kernels.
  add_compile_options(-march=native -Wno-maybe-uninitialized)
endif()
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
if(PARA_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(PARA_BUILD_BENCH)
  find_package(benchmark REQUIRED)
endif()
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5-serial)

# SuiteSparse 5.x on Debian ships no CMake package: headers under include/suitesparse.
find_path(SUITESPARSE_INCLUDE_DIR klu.h PATH_SUFFIXES suitesparse REQUIRED)
foreach(lib klu umfpack cholmod amd colamd btf suitesparseconfig)
  find_library(SUITESPARSE_${lib}_LIBRARY ${lib} REQUIRED)
  list(APPEND SUITESPARSE_LIBRARIES ${SUITESPARSE_${lib}_LIBRARY})
endforeach()
add_library(para_suitesparse INTERFACE)
target_include_directories(para_suitesparse SYSTEM INTERFACE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(para_suitesparse INTERFACE ${SUITESPARSE_LIBRARIES})
add_library(SuiteSparse::klu_cholmod ALIAS para_suitesparse)

# MUMPS, its sequential build (Debian libmumps-seq-dev; the C header from libmumps-headers-dev).
find_path(MUMPS_INCLUDE_DIR dmumps_c.h REQUIRED)
foreach(lib dmumps_seq mumps_common_seq pord_seq mpiseq_seq)
  find_library(MUMPS_${lib}_LIBRARY ${lib} REQUIRED)
  list(APPEND MUMPS_LIBRARIES ${MUMPS_${lib}_LIBRARY})
endforeach()
add_library(para_mumps INTERFACE)
target_include_directories(para_mumps SYSTEM INTERFACE $<BUILD_INTERFACE:${MUMPS_INCLUDE_DIR}>)
target_link_libraries(para_mumps INTERFACE ${MUMPS_LIBRARIES})
add_library(MUMPS::dmumps_seq ALIAS para_mumps)

# Source revision, recorded by every run: stamped at build time (src/CMakeLists.txt, cmake/version_stamp.cmake).

enable_testing()

# --- libraries, in dependency order ----------------------------------------------------
add_subdirectory(src)            # para::base, para::fe, para::io, para::cli
add_subdirectory(integrators)    # para::integrators (links para::base only)
add_subdirectory(problems)       # para::problems    (links para::fe)
add_subdirectory(src/app)        # thin executables
if(PARA_BUILD_TESTS)
  add_subdirectory(tests)        # para_tests
endif()
if(PARA_BUILD_BENCH)
  add_subdirectory(bench)        # para_bench
endif()
if(PARA_FUZZ)
  add_subdirectory(tests/fuzz)   # fuzz_json, fuzz_gmsh, fuzz_scene, fuzz_config
endif()

# --- install: libraries, headers, parabench, and find_package(parabench) -----------------
# The headers as include/para/... (src/para), include/para/integrators/, include/para/problems/.
foreach(layer base fe io cli integrators problems suitesparse mumps)  # para_fe is para::fe, ...
  set_target_properties(para_${layer} PROPERTIES EXPORT_NAME ${layer})
endforeach()
install(TARGETS para_base para_fe para_io para_cli para_integrators para_problems para_suitesparse para_mumps
        EXPORT parabenchTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS parabench parabench_spectral RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY src/para DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY integrators/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/para/integrators
        FILES_MATCHING PATTERN "*.hpp")
install(DIRECTORY problems/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/para/problems FILES_MATCHING PATTERN "*.hpp")
install(EXPORT parabenchTargets NAMESPACE para:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/parabench)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/parabenchConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/parabenchConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/parabench)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/parabenchConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/parabenchConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/parabenchConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/parabench)

# The sources follow .clang-format (a test, so CI checks it).
find_program(PARA_CLANG_FORMAT NAMES clang-format clang-format-14)
add_test(NAME format.clang_format
         COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${PARA_CLANG_FORMAT} -DROOT=${PROJECT_SOURCE_DIR}
                 -P ${PROJECT_SOURCE_DIR}/scripts/check_format.cmake)
# studies/ holds scripts run with Debian's /usr/bin/python3 on run files; nothing to build.
