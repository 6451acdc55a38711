// A deterministic, fast stand-in for the libFuzzer targets of tests/fuzz/: truncations
// and random byte mutations of the generated inputs in every format (and of the
// third-party corpus files where present), fed to every reader; only success or an
// InputError may come out (a crash, a hang or any other exception fails the test).
#include "sharpmesh/io/read_input.hpp"
#include "sharpmesh/io/write_poly.hpp"
#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/log.hpp"
#include "sharpmesh/modules/plc.hpp"
#include "tests/test_inputs.hpp"
#include "tools/gen/generators.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <array>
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

// A fuzzing seed: a file's content and the name whose extension selects the reader.
struct Seed {
  std::string name, data;
};

// Fan triangles of the facets that are one convex polygon (all the generators' facets
// without holes or interior segments are), 0-based.
std::vector<std::array<std::uint32_t, 3>> fan_triangles(const PlcInput& in) {
  std::vector<std::array<std::uint32_t, 3>> out;
  for (const auto& f : in.facets) {
    if (f.polygons.size() != 1 || f.polygons[0].size() < 3) continue;
    const auto& p = f.polygons[0];
    for (std::size_t i = 1; i + 1 < p.size(); ++i) out.push_back({p[0], p[i], p[i + 1]});
  }
  return out;
}

// Input `in` in every text format the readers take: .poly (as the tool writes it), and
// its triangulated surface as .smesh, .off, .obj, ASCII .stl, Medit .mesh and a .node.
std::vector<Seed> seeds_of(const std::string& stem, const PlcInput& in) {
  std::vector<Seed> out;
  const fs::path poly = fs::temp_directory_path() / ("sharpmesh-fuzz-" + stem + ".poly");
  write_poly(Plc::build(in), poly.string());
  out.push_back({stem + ".poly", slurp(poly)});
  fs::remove(poly);
  const auto tris = fan_triangles(in);
  if (tris.empty()) return out;
  std::ostringstream off, obj, stl, medit, smesh, node;
  off.precision(17), obj.precision(17), stl.precision(17), medit.precision(17);
  smesh.precision(17), node.precision(17);
  off << "OFF\n" << in.points.size() << " " << tris.size() << " 0\n";
  smesh << in.points.size() << " 3 0 0\n";
  node << in.points.size() << " 3 0 0\n";
  medit << "MeshVersionFormatted 2\nDimension 3\nVertices\n" << in.points.size() << "\n";
  for (std::size_t i = 0; i < in.points.size(); ++i) {
    const auto& x = in.points[i];
    off << x.x() << " " << x.y() << " " << x.z() << "\n";
    obj << "v " << x.x() << " " << x.y() << " " << x.z() << "\n";
    smesh << i << " " << x.x() << " " << x.y() << " " << x.z() << "\n";
    node << i << " " << x.x() << " " << x.y() << " " << x.z() << "\n";
    medit << x.x() << " " << x.y() << " " << x.z() << " 0\n";
  }
  smesh << tris.size() << " 0\n";
  medit << "Triangles\n" << tris.size() << "\n";
  stl << "solid " << stem << "\n";
  for (const auto& t : tris) {
    off << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
    obj << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
    smesh << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
    medit << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << " 1\n";
    stl << "facet normal 0 0 0\nouter loop\n";
    for (const auto v : t) {
      const auto& x = in.points[v];
      stl << "vertex " << x.x() << " " << x.y() << " " << x.z() << "\n";
    }
    stl << "endloop\nendfacet\n";
  }
  smesh << "0\n0\n";
  medit << "End\n";
  stl << "endsolid " << stem << "\n";
  for (auto [ext, text] : {std::pair{".off", &off}, {".obj", &obj}, {".stl", &stl},
                           {".mesh", &medit}, {".smesh", &smesh}, {".node", &node}})
    out.push_back({stem + ext, text->str()});
  return out;
}

// Truncations and random mutations of every seed, fed to the reader of its format.
void fuzz(const std::vector<Seed>& seeds) {
  logger()->set_level(spdlog::level::off);  // mutated surfaces warn a lot
  std::mt19937 rng(20080401);
  std::size_t parsed = 0, failed = 0;
  for (const Seed& seed : seeds) {
    CAPTURE(seed.name);
    const std::string& data = seed.data;
    const std::string name = "fuzz" + fs::path(seed.name).extension().string();
    CHECK(parse_ok(data, seed.name));  // the file itself is fine
    // Truncations at 24 places; a TetGen or OFF file cut short always fails, except where
    // only optional trailing parts (hole and region lists) are lost.
    for (int k = 0; k < 24; ++k) {
      const std::size_t len = data.size() * static_cast<std::size_t>(k) / 24;
      (parse_ok(data.substr(0, len), name) ? parsed : failed)++;
    }
    for (int k = 0; k < 120; ++k) (parse_ok(mutate(data, rng), name) ? parsed : failed)++;
  }
  MESSAGE(seeds.size() << " files: " << parsed << " variants read, " << failed
                       << " refused with InputError");
  CHECK(failed > parsed);
  logger()->set_level(spdlog::level::info);
}

}  // namespace

TEST_CASE("truncated and mutated generated inputs give success or InputError, nothing else") {
  std::vector<Seed> seeds;
  for (const std::string& name : gen::example_names()) {
    if (name.starts_with("multiwheel")) continue;  // > 64 KiB: slow to mutate, nothing new
    for (Seed& s : seeds_of(name, gen::example(name))) seeds.push_back(std::move(s));
  }
  REQUIRE(seeds.size() >= 40);
  fuzz(seeds);
}

TEST_CASE("truncated and mutated corpus files give success or InputError, nothing else"
          * doctest::test_suite("needs:corpus")) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(fs::path(test::corpus_path("real")))) {
    const auto ext = e.path().extension();
    if (ext == ".md" || fs::file_size(e.path()) > 64 * 1024) continue;
    files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 8);
  std::vector<Seed> seeds;
  for (const auto& path : files) seeds.push_back({path.string(), slurp(path)});
  fuzz(seeds);
}
