# para::problems — scenes and registered problems; links para::fe (not the file formats).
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
# Installed as include/para/problems/ (#include "para/problems/cross.hpp").
target_include_directories(para_problems PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                                $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/para/problems>)
target_link_libraries(para_problems PUBLIC para::fe PRIVATE PkgConfig::GSL)
