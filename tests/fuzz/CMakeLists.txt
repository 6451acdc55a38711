# libFuzzer targets for the input readers: fuzz_read_<format>, one per format.
# Built only with SHARPMESH_BUILD_FUZZERS=ON and clang, e.g.
#   cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ \
#         -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSHARPMESH_BUILD_FUZZERS=ON
#   cmake --build build-fuzz --target sharpmesh_fuzzers
#   build-fuzz/tests/fuzz/fuzz_read_stl -max_total_time=120 CORPUS_DIR
# The libraries under test get coverage instrumentation (-fsanitize=fuzzer-no-link) and,
# unless SHARPMESH_SANITIZE already adds them everywhere, AddressSanitizer + UBSan.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SHARPMESH_BUILD_FUZZERS needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
endif()

set(_sanitizers -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
foreach(_lib sharpmesh_io sharpmesh_modules sharpmesh_kernels)
  target_compile_options(${_lib} PRIVATE -fsanitize=fuzzer-no-link)
  if(NOT SHARPMESH_SANITIZE)
    target_compile_options(${_lib} PRIVATE ${_sanitizers})
    # Whatever links an instrumented library needs the sanitizer runtimes.
    target_link_options(${_lib} INTERFACE -fsanitize=address,undefined)
  endif()
endforeach()

add_custom_target(sharpmesh_fuzzers)
file(GLOB _fuzzers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_read_*.cpp)
foreach(_src ${_fuzzers})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE sharpmesh::io)
  target_include_directories(${_name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_options(${_name} PRIVATE -fsanitize=fuzzer ${_sanitizers})
  target_link_options(${_name} PRIVATE -fsanitize=fuzzer,address,undefined)
  sharpmesh_warnings(${_name})
  add_dependencies(sharpmesh_fuzzers ${_name})
endforeach()
