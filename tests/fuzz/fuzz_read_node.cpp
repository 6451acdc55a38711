// libFuzzer target: the TetGen .node reader.
#include "tests/fuzz/fuzz_common.hpp"

#include "sharpmesh/io/read_tetgen.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return sharpmesh::fuzz::run(data, size, [](std::string_view text) {
    sharpmesh::parse_tetgen(text, "fuzz.node", sharpmesh::TetgenFormat::node);
  });
}
