# partrans_io: VTK readers and writers and atomic file output. VTK stays private: the public
# headers in include/partrans/io/ name only partrans and standard types.
add_library(partrans_io STATIC
  atomic_file.cpp
  vtk_reader.cpp
  vtk_writer.cpp
  detail/vtk_messages.cpp)
add_library(partrans::io ALIAS partrans_io)
target_include_directories(partrans_io PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(partrans_io
  PUBLIC partrans_core
  PRIVATE ${VTK_LIBRARIES} $<BUILD_INTERFACE:partrans_warnings> $<BUILD_INTERFACE:partrans_sanitizers>)
set_target_properties(partrans_io PROPERTIES POSITION_INDEPENDENT_CODE ON)
vtk_module_autoinit(TARGETS partrans_io MODULES ${VTK_LIBRARIES})
