# Installs partrans into a scratch prefix, then builds and runs tests/find_package against it
# and, when EXAMPLE_DIR is given, builds and runs that example the same way.
# Called by ctest with -DBINARY_DIR=<partrans build> -DSOURCE_DIR=<this folder>
# -DCOMPONENTS=<the components built, separated by commas> [-DEXAMPLE_DIR=<examples/07_cpp_api>]
# [-DSANITIZE=ON: partrans was built with the sanitizers, whose runtime its static libraries
# need, so the consumers are compiled and linked with them too].
set(root ${BINARY_DIR}/find_package_test)
set(prefix ${root}/prefix)
file(REMOVE_RECURSE ${root})
file(MAKE_DIRECTORY ${root})
string(REPLACE "," ";" components "${COMPONENTS}")
set(consumer_flags)
if(SANITIZE)
  set(consumer_flags "-DCMAKE_CXX_FLAGS=-fsanitize=address,undefined"
                     "-DCMAKE_EXE_LINKER_FLAGS=-fsanitize=address,undefined")
endif()

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "${what} failed: ${rc}")
  endif()
endfunction()

run("install" ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${prefix})

# The exported targets carry partrans's own compile flags nowhere.
file(GLOB exports ${prefix}/lib*/cmake/partrans/partransTargets*.cmake)
foreach(f IN LISTS exports)
  file(READ ${f} text)
  foreach(flag -march -ffp-contract -fno-math-errno -fno-trapping-math -Wno-psabi partrans_build_flags)
    string(FIND "${text}" "${flag}" at)
    if(NOT at EQUAL -1)
      message(FATAL_ERROR "${f} exports ${flag}")
    endif()
  endforeach()
endforeach()

# Not through run(): the list of components must stay one argument.
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${root}/build -DCMAKE_PREFIX_PATH=${prefix}
                -DCMAKE_BUILD_TYPE=Release "-DFP_COMPONENTS=${components}" ${consumer_flags} RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "configure against the installed package failed: ${rc}")
endif()
run("build against the installed package" ${CMAKE_COMMAND} --build ${root}/build)
run("the program built against the package" ${root}/build/fp ${root})

if(EXAMPLE_DIR)
  run("configure ${EXAMPLE_DIR} against the installed package" ${CMAKE_COMMAND} -S ${EXAMPLE_DIR}
      -B ${root}/example -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_BUILD_TYPE=Release ${consumer_flags})
  run("build ${EXAMPLE_DIR}" ${CMAKE_COMMAND} --build ${root}/example)
  run("the example ${EXAMPLE_DIR}" ${root}/example/cpp_api ${root}/example-out)
  if(NOT EXISTS ${root}/example-out/concentration.vti)
    message(FATAL_ERROR "the example wrote no ${root}/example-out/concentration.vti")
  endif()
endif()
