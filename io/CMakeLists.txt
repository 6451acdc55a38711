sharpmesh_library(io)
target_link_libraries(sharpmesh_io PUBLIC sharpmesh::modules)
