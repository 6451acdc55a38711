sharpmesh_library(stages)
if(TARGET sharpmesh_stages)
  target_link_libraries(sharpmesh_stages PUBLIC sharpmesh::modules sharpmesh::kernels)
endif()
