find_package(doctest REQUIRED)

# Test-only exact reference arithmetic (GMP's C++ rationals).
find_path(GMPXX_INCLUDE_DIR gmpxx.h REQUIRED)
find_library(GMPXX_LIBRARY gmpxx REQUIRED)
find_library(GMP_LIBRARY gmp REQUIRED)
add_library(sharpmesh_test_gmp INTERFACE)
target_include_directories(sharpmesh_test_gmp INTERFACE ${GMPXX_INCLUDE_DIR})
target_link_libraries(sharpmesh_test_gmp INTERFACE ${GMPXX_LIBRARY} ${GMP_LIBRARY})

add_library(sharpmesh_test_main STATIC test_main.cpp)
target_link_libraries(sharpmesh_test_main PUBLIC doctest::doctest)

# Where the shared test corpus lives (../shared/corpus beside the checkout).
set(SHARPMESH_CORPUS_DIR "${PROJECT_SOURCE_DIR}/../shared/corpus" CACHE PATH "Test corpus")

# One executable per test file, mirroring the source tree:
# tests/kernels/predicates.test.cpp -> test_kernels_predicates, ctest name kernels/predicates.
file(GLOB_RECURSE _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.test.cpp)
foreach(_t ${_tests})
  file(RELATIVE_PATH _rel ${CMAKE_CURRENT_SOURCE_DIR} ${_t})
  string(REPLACE ".test.cpp" "" _name ${_rel})
  string(REPLACE "/" "_" _exe "test_${_name}")
  add_executable(${_exe} ${_t})
  target_link_libraries(${_exe} PRIVATE sharpmesh_test_main sharpmesh::sharpmesh sharpmesh_test_gmp)
  target_include_directories(${_exe} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${_exe} PRIVATE
    SHARPMESH_CORPUS_DIR="${SHARPMESH_CORPUS_DIR}"
    SHARPMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SHARPMESH_BINARY_DIR="${PROJECT_BINARY_DIR}")
  sharpmesh_warnings(${_exe})
  if(TARGET sharpmesh_gen AND _name MATCHES "^tools/")
    target_link_libraries(${_exe} PRIVATE sharpmesh_gen)
  endif()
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
  add_test(NAME ${_name} COMMAND ${_exe})
  set_tests_properties(${_name} PROPERTIES TIMEOUT 600)
endforeach()

# The installed package works for a separate project (find_package + target_link_libraries).
add_test(NAME install/consumer
  COMMAND ${CMAKE_COMMAND}
    -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer-work
    -DGENERATOR=${CMAKE_GENERATOR} -DCXX=${CMAKE_CXX_COMPILER}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install/consumer_test.cmake)
set_tests_properties(install/consumer PROPERTIES TIMEOUT 900)

# libFuzzer targets for every reader (clang only): cmake -DSHARPMESH_BUILD_FUZZERS=ON -DCMAKE_CXX_COMPILER=clang++
if(SHARPMESH_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
