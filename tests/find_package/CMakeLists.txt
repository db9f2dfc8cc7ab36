# A project outside partrans that uses the installed package through find_package(partrans):
# every library it has (FP_COMPONENTS, given by run.cmake from partrans's build).
cmake_minimum_required(VERSION 3.25)
# C as well: VTK's CMake package, which partrans::io needs, wants it.
project(fp C CXX)
set(FP_COMPONENTS core CACHE STRING "partrans components to link: core, projection, io")
find_package(partrans REQUIRED COMPONENTS ${FP_COMPONENTS})
add_executable(fp main.cpp)
target_link_libraries(fp PRIVATE partrans::core)
if(projection IN_LIST FP_COMPONENTS)
  target_link_libraries(fp PRIVATE partrans::projection)
  target_compile_definitions(fp PRIVATE FP_PROJECTION=1)
endif()
if(io IN_LIST FP_COMPONENTS)
  target_link_libraries(fp PRIVATE partrans::io)
  target_compile_definitions(fp PRIVATE FP_IO=1)
endif()
