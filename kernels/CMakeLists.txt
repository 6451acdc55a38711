sharpmesh_library(kernels)
if(TARGET sharpmesh_kernels)
  # The predicates' error bounds assume no fused multiply-add contraction; PUBLIC because
  # the filtered fast paths are inline in the headers and compile in every consumer.
  target_compile_options(sharpmesh_kernels PUBLIC -ffp-contract=off)
  target_link_libraries(sharpmesh_kernels PUBLIC Eigen3::Eigen TBB::tbb)
endif()
