sharpmesh_library(io)
if(TARGET sharpmesh_io)
  target_link_libraries(sharpmesh_io PUBLIC sharpmesh::modules)
endif()
