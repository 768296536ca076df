# One GoogleTest binary, every test_*.cpp in this folder, discovered by CTest.
include(GoogleTest)
file(GLOB PARA_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(para_tests ${PARA_TEST_SOURCES})
target_include_directories(para_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(para_tests PRIVATE para::cli GTest::gtest GTest::gtest_main PkgConfig::GSL
                                         PkgConfig::HDF5)  # test_restart.cpp edits run files
foreach(lib para::integrators para::problems)
  if(TARGET ${lib})
    target_link_libraries(para_tests PRIVATE ${lib})
  endif()
endforeach()
if(TARGET para_app)
  target_link_libraries(para_tests PRIVATE para_app)
endif()
# The run file records the version and revision: checked against the build's stamp header (this
# one file only, so that a new commit does not recompile every test).
set_source_files_properties(test_hdf5_writer.cpp PROPERTIES INCLUDE_DIRECTORIES ${PARA_GENERATED_INCLUDE})
gtest_discover_tests(para_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
# The interrupted-run test starts the real executable.
if(TARGET parabench)
  add_dependencies(para_tests parabench)
  target_compile_definitions(para_tests PRIVATE PARABENCH_EXE="$<TARGET_FILE:parabench>")
endif()

# The study engine's own logic (studies/engine: order fitting, errors, tables, failed runs).
add_test(NAME studies.engine COMMAND /usr/bin/python3 -m unittest tests/test_engine.py
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/studies)
if(TARGET parabench)  # the Newton-iteration limit is also tested on the real binary
  set_tests_properties(studies.engine PROPERTIES ENVIRONMENT PARABENCH=$<TARGET_FILE:parabench>)
endif()
# The XDMF sidecar read by a real reader: meshio (Debian python3-meshio) through /usr/bin/python3.
if(TARGET parabench AND EXISTS /usr/bin/python3)
  add_test(NAME xdmf.meshio
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/xdmf_meshio_check.py $<TARGET_FILE:parabench>
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/square_scene.json ${CMAKE_CURRENT_BINARY_DIR}/xdmf_meshio)
  set_tests_properties(xdmf.meshio PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
# ... and by ParaView's XDMFReader, Xdmf3ReaderS and Xdmf3ReaderT (skipped where pvbatch is absent).
if(TARGET parabench)
  add_test(NAME xdmf.paraview
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/xdmf_paraview_check.sh $<TARGET_FILE:parabench>
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/square_scene.json ${CMAKE_CURRENT_BINARY_DIR}/xdmf_paraview)
  set_tests_properties(xdmf.paraview PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)
endif()
# parabench_spectral's JSON against closed forms written in the script, and its bad-input exits.
if(TARGET parabench_spectral AND EXISTS /usr/bin/python3)
  add_test(NAME spectral.cli
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/spectral_cli_check.py
                   $<TARGET_FILE:parabench_spectral>)
  set_tests_properties(spectral.cli PROPERTIES TIMEOUT 60)
endif()
# The layers by their symbols: para::integrators needs nothing of para::fe, io or cli (and
# parabench_spectral links para::integrators alone: a link error would say the same).
add_test(NAME layers.symbols
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.sh ${CMAKE_NM} ${PROJECT_BINARY_DIR})
# A downstream project against the installed tree (cmake --install, find_package(parabench)).
add_test(NAME consumer.installed
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer_test.sh ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/consumer)
set_tests_properties(consumer.installed PROPERTIES TIMEOUT 300)
