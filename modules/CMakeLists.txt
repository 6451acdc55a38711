sharpmesh_library(modules)
target_link_libraries(sharpmesh_modules PUBLIC sharpmesh::kernels spdlog::spdlog TBB::tbb)
