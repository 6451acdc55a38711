# Examples: short programs that compose sharpmesh's stages, documentation that compiles.
# Built with the project (SHARPMESH_BUILD_EXAMPLES), and by tests/install as a separate
# project against the installed package: `cmake -S examples -B build-examples
# -DCMAKE_PREFIX_PATH=<prefix>` uses find_package(sharpmesh), so the public headers are
# known to be enough.
cmake_minimum_required(VERSION 3.25)
if(NOT TARGET sharpmesh::sharpmesh)
  project(sharpmesh_examples LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 20)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  find_package(sharpmesh REQUIRED)
endif()

# Each example: `example_<name> INPUT OUTPUT_PREFIX` meshes INPUT (any format sharpmesh
# reads) and writes OUTPUT_PREFIX.node/.ele/.face, which `sharpmesh check INPUT
# OUTPUT_PREFIX` validates.
set(SHARPMESH_EXAMPLES no_collar halves custom_stage custom_step3)
if(NOT PROJECT_NAME STREQUAL "sharpmesh_examples")
  set(SHARPMESH_EXAMPLES ${SHARPMESH_EXAMPLES} PARENT_SCOPE)  # for tests/examples
endif()
foreach(_ex ${SHARPMESH_EXAMPLES})
  add_executable(example_${_ex} ${_ex}.cpp)
  target_link_libraries(example_${_ex} PRIVATE sharpmesh::sharpmesh)
  if(COMMAND sharpmesh_warnings)
    sharpmesh_warnings(example_${_ex})
  endif()
endforeach()
