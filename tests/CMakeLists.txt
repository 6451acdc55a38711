find_package(doctest REQUIRED)

# Test-only exact reference arithmetic (GMP's C++ rationals).
find_path(GMPXX_INCLUDE_DIR gmpxx.h REQUIRED)
find_library(GMPXX_LIBRARY gmpxx REQUIRED)
find_library(GMP_LIBRARY gmp REQUIRED)
add_library(sharpmesh_test_gmp INTERFACE)
target_include_directories(sharpmesh_test_gmp INTERFACE ${GMPXX_INCLUDE_DIR})
target_link_libraries(sharpmesh_test_gmp INTERFACE ${GMPXX_LIBRARY} ${GMP_LIBRARY})

# Where the third-party test corpus lives (a directory holding real/): optional. The
# default is ../shared/corpus beside the checkout where it exists. The test cases that need
# it (doctest suite "needs:corpus") are reported as skipped where it is absent.
if(EXISTS "${PROJECT_SOURCE_DIR}/../shared/corpus/real")
  get_filename_component(_corpus_default "${PROJECT_SOURCE_DIR}/../shared/corpus" ABSOLUTE)
else()
  set(_corpus_default "")
endif()
set(SHARPMESH_CORPUS_DIR "${_corpus_default}" CACHE PATH
    "Third-party test corpus (a directory holding real/); empty: those tests are skipped")

# The test main (skips the needs:<resource> runs whose resource is missing) and the test
# inputs (tests/test_inputs.hpp: generated inputs, corpus paths, optional resources).
add_library(sharpmesh_test_main STATIC test_main.cpp test_inputs.cpp)
target_link_libraries(sharpmesh_test_main PUBLIC doctest::doctest sharpmesh::sharpmesh sharpmesh_gen)
target_include_directories(sharpmesh_test_main PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(sharpmesh_test_main PRIVATE SHARPMESH_CORPUS_DIR="${SHARPMESH_CORPUS_DIR}")
sharpmesh_warnings(sharpmesh_test_main)

# One executable per test file, mirroring the source tree:
# tests/kernels/predicates.test.cpp -> test_kernels_predicates, ctest name kernels/predicates.
# Test cases in a doctest suite "needs:<resource>" (corpus, gmsh, meshio, vtk, tetgen) run
# as their own ctest test, <name>/needs:<resource>, which the test main ends with exit
# code 77 (reported as skipped) where the resource is missing; the plain <name> test runs
# every other case.
file(GLOB_RECURSE _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.test.cpp)
foreach(_t ${_tests})
  file(RELATIVE_PATH _rel ${CMAKE_CURRENT_SOURCE_DIR} ${_t})
  string(REPLACE ".test.cpp" "" _name ${_rel})
  string(REPLACE "/" "_" _exe "test_${_name}")
  if(_name MATCHES "^examples/" AND (NOT SHARPMESH_BUILD_EXAMPLES OR NOT TARGET sharpmesh_tool))
    continue()
  endif()
  add_executable(${_exe} ${_t})
  target_link_libraries(${_exe} PRIVATE sharpmesh_test_main sharpmesh::sharpmesh sharpmesh_test_gmp)
  target_compile_definitions(${_exe} PRIVATE
    SHARPMESH_CORPUS_DIR="${SHARPMESH_CORPUS_DIR}"
    SHARPMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SHARPMESH_BINARY_DIR="${PROJECT_BINARY_DIR}")
  sharpmesh_warnings(${_exe})
  # Only the tool's own tests run the built executable (so a broken tool never blocks
  # building the unit tests of the libraries).
  if(TARGET sharpmesh_tool AND _name MATCHES "^tools/")
    add_dependencies(${_exe} sharpmesh_tool)
    target_compile_definitions(${_exe} PRIVATE SHARPMESH_TOOL="$<TARGET_FILE:sharpmesh_tool>")
  endif()
  # The benchmark driver's own tests (tests/tools/bench_*.test.cpp) run it too.
  if(TARGET sharpmesh_bench AND _name MATCHES "^tools/bench_")
    add_dependencies(${_exe} sharpmesh_bench)
    target_compile_definitions(${_exe} PRIVATE SHARPMESH_BENCH="$<TARGET_FILE:sharpmesh_bench>")
  endif()
  # The examples' test runs every example program (examples/) and the tool's check.
  if(_name MATCHES "^examples/")
    foreach(_ex ${SHARPMESH_EXAMPLES})
      add_dependencies(${_exe} example_${_ex})
    endforeach()
    add_dependencies(${_exe} sharpmesh_tool)
    target_compile_definitions(${_exe} PRIVATE
      SHARPMESH_EXAMPLE_DIR="${PROJECT_BINARY_DIR}/examples"
      SHARPMESH_TOOL="$<TARGET_FILE:sharpmesh_tool>")
  endif()
  file(READ ${_t} _text)
  string(REGEX MATCHALL "\"needs:[a-z0-9_]+\"" _suites "${_text}")
  set(_needs "")
  foreach(_s ${_suites})
    string(REGEX REPLACE ".*needs:([a-z0-9_]+).*" "\\1" _r "${_s}")
    list(APPEND _needs ${_r})
  endforeach()
  list(REMOVE_DUPLICATES _needs)
  add_test(NAME ${_name} COMMAND ${_exe} --test-suite-exclude=needs:*)
  set_tests_properties(${_name} PROPERTIES TIMEOUT 600)
  foreach(_r ${_needs})
    add_test(NAME ${_name}/needs:${_r} COMMAND ${_exe} --test-suite=needs:${_r})
    set_tests_properties(${_name}/needs:${_r} PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77)
  endforeach()
endforeach()

# The installed package is the public API: the examples build against it and run.
if(SHARPMESH_BUILD_EXAMPLES AND TARGET sharpmesh_tool)
  string(REPLACE ";" "," _examples "${SHARPMESH_EXAMPLES}")
  add_test(NAME install/consumer
    COMMAND ${CMAKE_COMMAND}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
      -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER}
      "-DEXAMPLES=${_examples}"
      -P ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer_test.cmake)
  set_tests_properties(install/consumer PROPERTIES TIMEOUT 900)
endif()

add_subdirectory(python)  # the Python package's pytest suite (tests/python/), as python/pytest

# libFuzzer targets for every reader (clang only): cmake -DSHARPMESH_BUILD_FUZZERS=ON -DCMAKE_CXX_COMPILER=clang++
if(SHARPMESH_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
