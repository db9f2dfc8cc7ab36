# A program of its own that uses partrans through find_package: the core for the transport
# and the reconstruction, partrans::io for the .vti it writes. Build it against an installed
# partrans (README.md):
#   cmake -S examples/07_cpp_api -B build-example -DCMAKE_PREFIX_PATH=/tmp/partrans
cmake_minimum_required(VERSION 3.25)
# C as well: VTK's CMake package, which partrans::io needs, wants it.
project(partrans_cpp_api C CXX)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_package(partrans 0.1 REQUIRED COMPONENTS core io)
add_executable(cpp_api main.cpp)
target_link_libraries(cpp_api PRIVATE partrans::core partrans::io)
