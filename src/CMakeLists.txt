# para::core — everything the integrators and problems share: the FE model behind the one
# Model interface, sparse patterns, schedules.
add_library(para_core
  para/sparse/sparsity.cpp
  para/time_function.cpp
  para/fe/dof_map.cpp
  para/fe/material.cpp
  para/fe/membrane.cpp
  para/structural_model.cpp
  para/structural_outputs.cpp
  para/linear_model.cpp
  para/integrator.cpp
  para/energy_ledger.cpp
  para/qoi.cpp
  para/run.cpp
  para/cli/params.cpp
  para/cli/command_line.cpp
  para/cli/run_config.cpp
  para/solve/klu_solver.cpp
  para/solve/symmetric_solver.cpp
  para/solve/iterative_solver.cpp
  para/solve/newton.cpp
  para/solve/make_linear_solver.cpp
  para/io/json.cpp
  para/io/json_reader.cpp
  para/io/gmsh.cpp
  para/io/scene_file.cpp
  para/io/hdf5_writer.cpp
  para/io/hdf5_reader.cpp
  para/io/xdmf.cpp
)
add_library(para::core ALIAS para_core)
target_include_directories(para_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(para_core PUBLIC Eigen3::Eigen)
# KLU and CHOLMOD stay behind the solver classes (pImpl): no SuiteSparse header is public.
target_link_libraries(para_core PRIVATE SuiteSparse::klu_cholmod)
# The version and revision live in one header generated at build time (not configure time, so a
# new commit or an edit is stamped without reconfiguring); only version.cpp and the run-file test
# include it.
set(PARA_VERSION_STAMP ${CMAKE_CURRENT_BINARY_DIR}/generated/para/version_stamp.hpp)
add_custom_target(para_version_stamp ALL
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_CURRENT_SOURCE_DIR}/para/version_stamp.hpp.in -DDST=${PARA_VERSION_STAMP}
          -DREPO=${PROJECT_SOURCE_DIR} -DVERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/version_stamp.cmake
  BYPRODUCTS ${PARA_VERSION_STAMP}
  COMMENT "version stamp"
  VERBATIM)
add_dependencies(para_core para_version_stamp)
target_sources(para_core PRIVATE para/version.cpp)
set_source_files_properties(para/version.cpp PROPERTIES INCLUDE_DIRECTORIES ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(PARA_GENERATED_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/generated PARENT_SCOPE)
# The HDF5 run file (writer, reader): HDF5 stays behind para/io/hdf5_*.cpp (no public header includes it).
target_link_libraries(para_core PRIVATE PkgConfig::HDF5)
