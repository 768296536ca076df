# para::core — everything the integrators and problems share: the FE model behind the one
# Model interface, sparse patterns, schedules.
add_library(para_core
  para/sparse/sparsity.cpp
  para/time_function.cpp
  para/fe/dof_map.cpp
  para/fe/material.cpp
  para/fe/membrane.cpp
  para/structural_model.cpp
)
add_library(para::core ALIAS para_core)
target_include_directories(para_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(para_core PUBLIC Eigen3::Eigen)
target_compile_definitions(para_core PUBLIC PARA_GIT_REVISION="${PARA_GIT_REVISION}"
                                            PARA_VERSION="${PROJECT_VERSION}")
