# Thin executables over the libraries.
add_executable(para_demo para_demo.cpp)
target_link_libraries(para_demo PRIVATE para::problems)

# The parabench driver as a library, so that tests can call para::app::run_command().
add_library(para_app driver.cpp summary.cpp)
target_include_directories(para_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(para_app PUBLIC para::cli para::integrators para::problems)
add_executable(parabench parabench.cpp)
target_link_libraries(parabench PRIVATE para_app)

# Spectral properties of one integrator on the linear SDOF, as JSON (para::spectral).
add_executable(parabench_spectral spectral.cpp)
target_link_libraries(parabench_spectral PRIVATE para::integrators)
