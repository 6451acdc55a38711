# Generators of the paper's example inputs and of every synthetic input the tests mesh
# (used by the tool, the benchmarks and the tests, so it is built with either).
file(GLOB _gen_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(sharpmesh_gen STATIC ${_gen_src})
target_include_directories(sharpmesh_gen PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(sharpmesh_gen PUBLIC sharpmesh::sharpmesh)
sharpmesh_warnings(sharpmesh_gen)
