# A robot's build: the controller runtime alone, found as its own package
# (only Eigen is looked for), from a C program.
cmake_minimum_required(VERSION 3.20)
project(runtime_consumer LANGUAGES C CXX)
find_package(cleggtune_runtime REQUIRED)
add_executable(runtime_consumer main.c)
set_target_properties(runtime_consumer PROPERTIES C_STANDARD 99)
target_link_libraries(runtime_consumer PRIVATE cleggtune::cleggtune_runtime m)
add_executable(runtime_consumer_static main.c)
set_target_properties(runtime_consumer_static PROPERTIES C_STANDARD 99 LINKER_LANGUAGE CXX)
target_link_libraries(runtime_consumer_static PRIVATE cleggtune::cleggtune_runtime_static m)
