# para::integrators — time integrators behind the Integrator interface, and the SUNDIALS and GSL
# adapters. They link para::base only (the Model interface): nothing here can include a scene, a
# structural model, a problem or a file format (tests/check_layers.sh checks the link). SUNDIALS and
# GSL stay PRIVATE. Installed as include/para/integrators/ (#include "para/integrators/newmark.hpp").
add_library(para_integrators
  newmark_system.cpp
  newmark.cpp
  generalized_alpha.cpp
  energy_momentum.cpp
  central_difference.cpp
  static_equilibrium.cpp
  spectral.cpp
  gsl_reference.cpp
  sundials/ida_integrator.cpp
  sundials/kinsol_solver.cpp
  register.cpp
)
add_library(para::integrators ALIAS para_integrators)
target_include_directories(para_integrators PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                                   $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/para/integrators>)
target_link_libraries(para_integrators PUBLIC para::base)
target_link_libraries(para_integrators PRIVATE SUNDIALS::ida SUNDIALS::kinsol SUNDIALS::sunlinsolklu
                                               SUNDIALS::sunmatrixsparse SUNDIALS::nvecserial SUNDIALS::KLU
                                               PkgConfig::GSL)
