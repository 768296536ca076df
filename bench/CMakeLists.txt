# One Google Benchmark binary, every bm_*.cpp in this folder.
file(GLOB PARA_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bm_*.cpp)
add_executable(para_bench ${PARA_BENCH_SOURCES})
target_link_libraries(para_bench PRIVATE para::cli benchmark::benchmark benchmark::benchmark_main)
foreach(lib para::integrators para::problems)
  if(TARGET ${lib})
    target_link_libraries(para_bench PRIVATE ${lib})
  endif()
endforeach()
