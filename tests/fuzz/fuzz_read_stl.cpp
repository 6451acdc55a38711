// libFuzzer target: the .stl reader with coplanar merging (parse, weld, merge, hole points).
#include "tests/fuzz/fuzz_common.hpp"

#include "sharpmesh/io/read_surface.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return sharpmesh::fuzz::run(data, size, [](std::string_view text) {
    sharpmesh::parse_surface_input(text, "fuzz.stl", sharpmesh::SurfaceFormat::stl,
                                   sharpmesh::ReadOptions{});
  });
}
