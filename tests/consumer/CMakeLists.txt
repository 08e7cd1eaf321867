# A project outside liedyn that uses the installed package.
cmake_minimum_required(VERSION 3.25)
project(liedyn_consumer LANGUAGES CXX)
find_package(liedyn 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE liedyn::liedyn)
