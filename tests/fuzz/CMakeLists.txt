# libFuzzer targets for the readers of user input (JSON, Gmsh, scene files, run configurations): built only with
# -DPARA_FUZZ=ON and clang (scripts/fuzz.sh does both, in its own build folder). The whole of
# para::base, fe, io and cli are then instrumented (see the top-level CMakeLists.txt); these link -fsanitize=fuzzer.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PARA_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
foreach(reader json gmsh scene config)
  add_executable(fuzz_${reader} fuzz_${reader}.cpp)
  target_link_libraries(fuzz_${reader} PRIVATE para::cli)
  target_link_options(fuzz_${reader} PRIVATE -fsanitize=fuzzer)
endforeach()
target_compile_definitions(fuzz_scene PRIVATE PARA_FUZZ_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data")
