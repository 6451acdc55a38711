// libFuzzer target: the TetGen .poly reader (an empty node list finds no .node file).
#include "tests/fuzz/fuzz_common.hpp"

#include "sharpmesh/io/read_tetgen.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return sharpmesh::fuzz::run(data, size, [](std::string_view text) {
    sharpmesh::parse_tetgen(text, "fuzz.poly", sharpmesh::TetgenFormat::poly,
                            [](const std::string& path) -> std::string {
                              throw sharpmesh::InputError(path, 0, "no companion file");
                            });
  });
}
