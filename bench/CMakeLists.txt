# One Google Benchmark binary, every bm_*.cpp in this folder.
file(GLOB PARA_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bm_*.cpp)
add_executable(para_bench ${PARA_BENCH_SOURCES})
target_link_libraries(para_bench PRIVATE para::cli benchmark::benchmark benchmark::benchmark_main)
foreach(lib para::integrators para::problems)
  if(TARGET ${lib})
    target_link_libraries(para_bench PRIVATE ${lib})
  endif()
endforeach()

# The comparison LU code of bm_problem_solvers.cpp (comparison_solvers.hpp), benchmarks only:
# SuperLU (Debian libsuperlu-dev, installed by scripts/setup.sh), required here.
find_path(SUPERLU_INCLUDE_DIR slu_ddefs.h PATH_SUFFIXES superlu REQUIRED)
find_library(SUPERLU_LIBRARY superlu REQUIRED)
target_include_directories(para_bench SYSTEM PRIVATE ${SUPERLU_INCLUDE_DIR})
target_link_libraries(para_bench PRIVATE ${SUPERLU_LIBRARY})
