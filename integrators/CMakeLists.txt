# para::integrators — time integrators behind the Integrator interface, and the SUNDIALS and GSL
# adapters. They see only para::core's Model: nothing here includes a scene, a structural model
# or a problem. SUNDIALS and GSL stay PRIVATE.
add_library(para_integrators
  newmark_system.cpp
  newmark.cpp
  generalized_alpha.cpp
  central_difference.cpp
  static_equilibrium.cpp
  spectral.cpp
  gsl_reference.cpp
  sundials/ida_integrator.cpp
  sundials/kinsol_solver.cpp
  register.cpp
)
add_library(para::integrators ALIAS para_integrators)
target_include_directories(para_integrators PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(para_integrators PUBLIC para::core)
target_link_libraries(para_integrators PRIVATE SUNDIALS::ida SUNDIALS::kinsol SUNDIALS::sunlinsolklu
                                               SUNDIALS::sunmatrixsparse SUNDIALS::nvecserial SUNDIALS::KLU
                                               PkgConfig::GSL)
