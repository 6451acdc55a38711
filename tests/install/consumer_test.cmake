# The installed package is the public API: installs the already-built tree into a fresh
# prefix, checks that no internal header (a detail/ path) was installed, then builds the
# example programs (examples/) as a separate project with find_package(sharpmesh) and runs
# each on an input written by the installed tool, which then checks its output.
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})
set(prefix ${WORK_DIR}/prefix)

function(run_or_fail what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "${what}: ok")
  set(last_output "${out}" PARENT_SCOPE)
endfunction()

run_or_fail("cmake --install" ${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${prefix})

# Only public headers, under one root: include/sharpmesh/<folder>/*.hpp.
file(GLOB_RECURSE headers RELATIVE ${prefix}/include ${prefix}/include/*)
list(LENGTH headers n)
if(n EQUAL 0)
  message(FATAL_ERROR "no header was installed")
endif()
foreach(h ${headers})
  if(h MATCHES "(^|/)detail/" OR NOT h MATCHES "^sharpmesh/(kernels|modules|stages|io)/[a-z0-9_]+\\.hpp$")
    message(FATAL_ERROR "installed header ${h} is internal or outside include/sharpmesh/<folder>/")
  endif()
  file(READ ${prefix}/include/${h} text)
  if(text MATCHES "#include \"sharpmesh/[a-z]+/detail/")
    message(FATAL_ERROR "installed header ${h} includes an internal header")
  endif()
endforeach()
message(STATUS "${n} public headers installed, none internal")

run_or_fail("configuring the examples against the package"
  ${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples -B ${WORK_DIR}/build -G ${GENERATOR}
  -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${prefix})
run_or_fail("building the examples" ${CMAKE_COMMAND} --build ${WORK_DIR}/build)

set(tool ${prefix}/bin/sharpmesh)
run_or_fail("sharpmesh gen pyramid" ${tool} gen pyramid -o ${WORK_DIR}/pyramid.poly)
string(REPLACE "," ";" examples "${EXAMPLES}")
foreach(ex ${examples})
  run_or_fail("example_${ex}" ${WORK_DIR}/build/example_${ex} ${WORK_DIR}/pyramid.poly
              ${WORK_DIR}/${ex})
  message(STATUS "example_${ex} said:\n${last_output}")
  run_or_fail("sharpmesh check of example_${ex}'s mesh" ${tool} -q check ${WORK_DIR}/pyramid.poly
              ${WORK_DIR}/${ex})
endforeach()
