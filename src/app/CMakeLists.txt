# Thin executables over the libraries.
add_executable(para_demo para_demo.cpp)
target_link_libraries(para_demo PRIVATE para::core para::problems)
