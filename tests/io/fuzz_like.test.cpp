// A deterministic, fast stand-in for the libFuzzer targets of tests/fuzz/: truncations
// and random byte mutations of corpus files, fed to every reader; only success or an
// InputError may come out (a crash, a hang or any other exception fails the test).
#include "sharpmesh/io/read_input.hpp"
#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/log.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace sharpmesh;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Parses `data` as a file of `name`'s format: true on success, false on InputError.
bool parse_ok(const std::string& data, const std::string& name) {
  try {
    parse_input(data, name, ReadOptions{});
    return true;
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).size() > 0);
    return false;
  }
}

std::string mutate(std::string s, std::mt19937& rng) {
  static const std::string kBytes = "0123456789-+.eE \n#/naif\xff";
  const int edits = 1 + static_cast<int>(rng() % 4);
  for (int e = 0; e < edits && !s.empty(); ++e) {
    const std::size_t at = rng() % s.size();
    switch (rng() % 5) {
      case 0: s[at] = static_cast<char>(rng() & 0xff); break;
      case 1: s[at] = kBytes[rng() % kBytes.size()]; break;
      case 2: s.erase(at, 1 + rng() % 8); break;
      case 3: s.insert(at, 1, kBytes[rng() % kBytes.size()]); break;
      default: s.insert(at, s.substr(rng() % s.size(), 1 + rng() % 16)); break;
    }
  }
  return s;
}

}  // namespace

TEST_CASE("truncated and mutated corpus files give success or InputError, nothing else") {
  logger()->set_level(spdlog::level::off);  // mutated surfaces warn a lot
  std::vector<fs::path> files;
  for (const char* dir : {"generated", "real"}) {
    for (const auto& e : fs::directory_iterator(fs::path(SHARPMESH_CORPUS_DIR) / dir)) {
      const auto ext = e.path().extension();
      if (ext == ".md" || fs::file_size(e.path()) > 64 * 1024) continue;
      files.push_back(e.path());
    }
  }
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 20);
  std::mt19937 rng(20080401);
  std::size_t parsed = 0, failed = 0;
  for (const auto& path : files) {
    CAPTURE(path.string());
    const std::string data = slurp(path);
    const std::string name = "fuzz" + path.extension().string();
    CHECK(parse_ok(data, path.string()));  // the file itself is fine
    // Truncations at 24 places; a TetGen or OFF file cut short always fails, except where
    // only optional trailing parts (hole and region lists) are lost.
    for (int k = 0; k < 24; ++k) {
      const std::size_t len = data.size() * static_cast<std::size_t>(k) / 24;
      (parse_ok(data.substr(0, len), name) ? parsed : failed)++;
    }
    for (int k = 0; k < 120; ++k) (parse_ok(mutate(data, rng), name) ? parsed : failed)++;
  }
  MESSAGE(files.size() << " files: " << parsed << " variants read, " << failed
                       << " refused with InputError");
  CHECK(failed > parsed);
  logger()->set_level(spdlog::level::info);
}
