sharpmesh_library(kernels)
# The predicates' error bounds assume no fused multiply-add contraction.
target_compile_options(sharpmesh_kernels PRIVATE -ffp-contract=off)
target_link_libraries(sharpmesh_kernels PUBLIC Eigen3::Eigen TBB::tbb)
