# A downstream project: finds the installed flexarm package and runs the benchmark.
cmake_minimum_required(VERSION 3.16)
project(flexarm_consumer LANGUAGES CXX)
find_package(flexarm 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE flexarm::flexarm)
