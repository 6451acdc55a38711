#include "sharpmesh/io/atomic_file.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

namespace fs = std::filesystem;
using sharpmesh::write_file_atomically;

namespace {

fs::path fresh_dir(const std::string& name) {
  const fs::path dir = fs::path(SHARPMESH_BINARY_DIR) / "test-output" / "atomic_file" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::size_t count_entries(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

}  // namespace

TEST_CASE("write_file_atomically writes the whole body and leaves no temporary file") {
  const fs::path dir = fresh_dir("write");
  const fs::path target = dir / "out.txt";
  std::string big(300000, 'x');  // larger than the stream buffer
  write_file_atomically(target.string(), [&](std::ostream& out) { out << "head\n" << big; });
  CHECK(slurp(target) == "head\n" + big);
  CHECK(count_entries(dir) == 1);

  // Overwriting an existing file replaces it completely.
  write_file_atomically(target.string(), [](std::ostream& out) { out << "short"; });
  CHECK(slurp(target) == "short");
  CHECK(count_entries(dir) == 1);
}

TEST_CASE("a throwing body leaves the previous file untouched") {
  const fs::path dir = fresh_dir("throw");
  const fs::path target = dir / "good.txt";
  write_file_atomically(target.string(), [](std::ostream& out) { out << "good content"; });
  CHECK_THROWS_AS(write_file_atomically(target.string(),
                                        [](std::ostream& out) {
                                          out << std::string(200000, 'y');
                                          throw std::runtime_error("failed halfway");
                                        }),
                  std::runtime_error);
  CHECK(slurp(target) == "good content");
  CHECK(count_entries(dir) == 1);
}

TEST_CASE("an unwritable location is a system_error naming the path") {
  const fs::path dir = fresh_dir("missing");
  const fs::path target = dir / "no-such-dir" / "out.txt";
  try {
    write_file_atomically(target.string(), [](std::ostream& out) { out << "x"; });
    FAIL("expected an exception");
  } catch (const std::system_error& e) {
    CHECK(std::string(e.what()).find(target.string()) != std::string::npos);
    CHECK(e.code().value() == ENOENT);
  }
  CHECK(!fs::exists(target));

  // Renaming onto an existing directory fails and removes the temporary file.
  const fs::path subdir = dir / "a-directory";
  fs::create_directories(subdir / "child");
  CHECK_THROWS_AS(
      write_file_atomically(subdir.string(), [](std::ostream& out) { out << "x"; }),
      std::system_error);
  CHECK(count_entries(dir) == 1);
  CHECK(fs::is_directory(subdir / "child"));
}
