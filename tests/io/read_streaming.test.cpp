// read_input streams its file (issue 15): reading a 128 MB .poly, most of it comments,
// raises the process's peak memory by a few MB, not by the file's size (the readers used
// to hold the whole file in memory while parsing it). In a test executable of its own,
// so that nothing else has raised the peak before.
#include "sharpmesh/io/read_input.hpp"

#include <doctest/doctest.h>

#include <sys/resource.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace {

long peak_rss_kib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss;
}

}  // namespace

TEST_CASE("a 128 MB input is read in a few MB of memory") {
  const fs::path dir = fs::temp_directory_path() / ("sharpmesh-read-streaming-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "padded.poly";
  {
    std::ofstream out(file, std::ios::binary);
    const std::string comment = "# " + std::string(125, 'x') + "\n";  // 128 bytes
    for (int i = 0; i < (1 << 20); ++i) out << comment;
    out << "5 3 0 0\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n5 0.5 0.5 1\n"
           "5 0\n1\n4 1 2 3 4\n1\n3 1 5 2\n1\n3 2 3 5\n1\n3 3 4 5\n1\n3 4 5 1\n0\n0\n";
  }
  REQUIRE(fs::file_size(file) > (std::uintmax_t{128} << 20));
  const long before = peak_rss_kib();
  const sharpmesh::PlcInput in = sharpmesh::read_input(file.string());
  const long after = peak_rss_kib();
  CHECK(in.points.size() == 5);
  CHECK(in.facets.size() == 5);
  MESSAGE("peak RSS before " << before / 1024 << " MiB, after " << after / 1024 << " MiB");
  CHECK(after - before < 16 * 1024);
  fs::remove_all(dir);
}
