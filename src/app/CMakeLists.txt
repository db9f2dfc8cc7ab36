# The application layer: case files, expressions, running a case. Used by the command line
# and by the tests that run whole cases.
add_library(partrans_app STATIC case_file.cpp expression.cpp run_case.cpp verify.cpp inspect.cpp)
target_include_directories(partrans_app PUBLIC ${PROJECT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(partrans_app
  PUBLIC partrans_core partrans_io $<TARGET_NAME_IF_EXISTS:partrans_projection>
  PRIVATE tomlplusplus::tomlplusplus muparser::muparser nlohmann_json::nlohmann_json partrans_build_flags
          partrans_warnings partrans_sanitizers)
# 1 when partrans_projection is built (PARTRANS_WITH_FFTW), else 0: code that projects a field
# compiles it in only then. Public, so that the tests of this library can tell too.
if(TARGET partrans_projection)
  target_compile_definitions(partrans_app PUBLIC PARTRANS_HAVE_PROJECTION=1)
else()
  target_compile_definitions(partrans_app PUBLIC PARTRANS_HAVE_PROJECTION=0)
endif()

# `partrans verify` runs scripts/plot_accuracy.py with Python. The interpreter: PARTRANS_PYTHON
# (cache; Debian's /usr/bin/python3 by default, which has matplotlib, NumPy and VTK from apt),
# which the environment variable PARTRANS_PYTHON overrides at run time. The scripts: installed
# to share/partrans/scripts, found from the executable's folder; a program of the build tree
# finds those of the source tree.
find_program(PARTRANS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH
             DOC "Python interpreter that `partrans verify` runs the plotting script with")
find_program(PARTRANS_PYTHON NAMES python3 DOC "Python interpreter that `partrans verify` runs the plotting script with")
if(PARTRANS_PYTHON)
  set(partrans_python "${PARTRANS_PYTHON}")
else()
  set(partrans_python "")
endif()
set(PARTRANS_INSTALL_SCRIPTSDIR ${CMAKE_INSTALL_DATADIR}/partrans/scripts)
file(RELATIVE_PATH partrans_scripts_from_bin ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_DATADIR}/partrans/scripts)
target_compile_definitions(partrans_app PRIVATE PARTRANS_PYTHON="${partrans_python}"
  PARTRANS_SCRIPTS_FROM_BIN="${partrans_scripts_from_bin}" PARTRANS_BUILD_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/scripts")
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/plot_accuracy.py ${PROJECT_SOURCE_DIR}/scripts/plot_field_2d.py
        DESTINATION ${PARTRANS_INSTALL_SCRIPTSDIR})
# The module both scripts import from their own folder.
install(FILES ${PROJECT_SOURCE_DIR}/scripts/partrans_fields.py DESTINATION ${PARTRANS_INSTALL_SCRIPTSDIR})
