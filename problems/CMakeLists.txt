# para::problems — scenes and registered problems; links para::core only.
add_library(para_problems
  demo_scene.cpp
  verification.cpp
  membrane_law.cpp
  cross.cpp
  parafoil.cpp
  ringslot.cpp
  parachute_qoi.cpp
  problem_registry.cpp
)
add_library(para::problems ALIAS para_problems)
target_include_directories(para_problems PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(para_problems PUBLIC para::core PRIVATE PkgConfig::GSL)
