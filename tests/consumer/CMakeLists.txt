# A downstream project built against an installed parabench (tests/consumer_test.sh installs it and
# builds this): find_package(parabench), then the FE library and the integrators, nothing else.
cmake_minimum_required(VERSION 3.22)
project(parabench_consumer LANGUAGES CXX)
find_package(parabench 0.1 REQUIRED)
add_executable(pendulum_consumer pendulum.cpp)
target_link_libraries(pendulum_consumer PRIVATE para::integrators para::fe)
