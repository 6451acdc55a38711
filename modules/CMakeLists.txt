sharpmesh_library(modules)
if(TARGET sharpmesh_modules)
  target_link_libraries(sharpmesh_modules PUBLIC sharpmesh::kernels spdlog::spdlog TBB::tbb)
endif()
