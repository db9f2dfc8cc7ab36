# A project outside partrans that uses the installed core through find_package(partrans).
cmake_minimum_required(VERSION 3.25)
project(fp CXX)
find_package(partrans REQUIRED)
add_executable(fp main.cpp)
target_link_libraries(fp PRIVATE partrans::partrans_core)
