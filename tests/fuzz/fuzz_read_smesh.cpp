// libFuzzer target: the TetGen .smesh reader, the companion .node taken from the input itself.
#include "tests/fuzz/fuzz_common.hpp"

#include "sharpmesh/io/read_tetgen.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return sharpmesh::fuzz::run(data, size, [](std::string_view text) {
    sharpmesh::parse_tetgen(text, "fuzz.smesh", sharpmesh::TetgenFormat::smesh,
                            [text](const std::string&) { return std::string(text); });
  });
}
