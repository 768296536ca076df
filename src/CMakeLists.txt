# The libraries of src/para, one per folder; their links are the architecture (docs/architecture.md):
#   para::base  (src/para, solve/, sparse/)  the Model interface, sparse patterns, linear and
#               nonlinear solvers, the Integrator interface, the run loop, the energy ledger, the
#               parameter schema, quantities of interest
#   para::fe    (src/para/fe)   elements, materials, schedules, Scene, StructuralModel  → base
#   para::io    (src/para/io)   JSON and scene files, Gmsh, HDF5 run files, XDMF        → fe
#   para::cli   (src/para/cli)  the command line and run configuration files            → io
# The integrators link para::base only (integrators/CMakeLists.txt): the build, not a convention,
# keeps them from the FE code and the file formats.
add_library(para_base
  para/sparse/sparsity.cpp
  para/model.cpp
  para/linear_model.cpp
  para/integrator.cpp
  para/energy_ledger.cpp
  para/qoi.cpp
  para/run.cpp
  para/step_control.cpp
  para/params.cpp
  para/observers.cpp
  para/solve/klu_solver.cpp
  para/solve/symmetric_solver.cpp
  para/solve/umfpack_solver.cpp
  para/solve/mumps_solver.cpp
  para/solve/auto_solver.cpp
  para/solve/iterative_solver.cpp
  para/solve/preconditioned_gmres.cpp
  para/solve/newton.cpp
  para/solve/make_linear_solver.cpp
  para/version.cpp
)
add_library(para::base ALIAS para_base)
target_include_directories(para_base PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                            $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(para_base PUBLIC cxx_std_20)
target_link_libraries(para_base PUBLIC Eigen3::Eigen)
# KLU, CHOLMOD and MUMPS stay behind the solver classes (pImpl): no SuiteSparse or MUMPS header is
# public.
target_link_libraries(para_base PRIVATE SuiteSparse::klu_cholmod MUMPS::dmumps_seq)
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
add_dependencies(para_base para_version_stamp)
set_source_files_properties(para/version.cpp PROPERTIES INCLUDE_DIRECTORIES ${CMAKE_CURRENT_BINARY_DIR}/generated)
set(PARA_GENERATED_INCLUDE ${CMAKE_CURRENT_BINARY_DIR}/generated PARENT_SCOPE)

add_library(para_fe
  para/fe/time_function.cpp
  para/fe/dof_map.cpp
  para/fe/node_pair_mass.cpp
  para/fe/material.cpp
  para/fe/membrane.cpp
  para/fe/structural_model.cpp
  para/fe/structural_outputs.cpp
  para/fe/scene_measures.cpp
)
add_library(para::fe ALIAS para_fe)
target_link_libraries(para_fe PUBLIC para_base)

add_library(para_io
  para/io/json.cpp
  para/io/json_reader.cpp
  para/io/gmsh.cpp
  para/io/scene_file.cpp
  para/io/scene_mesh.cpp
  para/io/hdf5_writer.cpp
  para/io/hdf5_reader.cpp
  para/io/xdmf.cpp
)
add_library(para::io ALIAS para_io)
target_link_libraries(para_io PUBLIC para_fe)
# The HDF5 run file (writer, reader): HDF5 stays behind para/io/hdf5_*.cpp (no public header includes it).
target_link_libraries(para_io PRIVATE PkgConfig::HDF5)

add_library(para_cli
  para/cli/command_line.cpp
  para/cli/run_config.cpp
)
add_library(para::cli ALIAS para_cli)
target_link_libraries(para_cli PUBLIC para_io)
