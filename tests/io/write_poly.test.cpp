#include "sharpmesh/io/write_poly.hpp"

#include "sharpmesh/io/read_input.hpp"
#include "sharpmesh/io/read_tetgen.hpp"
#include "sharpmesh/kernels/predicates.hpp"
#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/plc.hpp"

#include "tests/test_inputs.hpp"
#include "tools/gen/generators.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <system_error>
#include <vector>

namespace fs = std::filesystem;
using namespace sharpmesh;

namespace {

// A third-party input of the corpus (only in needs:corpus test cases).
std::string real(const std::string& file) { return sharpmesh::test::corpus_path("real/" + file); }

fs::path output_dir() {
  const fs::path dir = fs::path(SHARPMESH_BINARY_DIR) / "test-output" / "write_poly";
  fs::create_directories(dir);
  return dir;
}

// A loop as a cyclic sequence up to rotation and reversal: the lexicographically
// smallest of its rotations in both directions.
std::vector<Index> canonical_loop(std::vector<Index> loop) {
  std::vector<Index> best;
  for (int dir = 0; dir < 2; ++dir) {
    for (std::size_t r = 0; r < loop.size(); ++r) {
      std::vector<Index> c(loop.begin() + static_cast<std::ptrdiff_t>(r), loop.end());
      c.insert(c.end(), loop.begin(), loop.begin() + static_cast<std::ptrdiff_t>(r));
      if (best.empty() || c < best) best = c;
    }
    std::reverse(loop.begin(), loop.end());
  }
  return best;
}

struct FaceKey {
  std::set<std::vector<Index>> loops;
  std::set<std::pair<Index, Index>> interior;
  std::set<Index> isolated;
  int marker = 0;
  bool operator==(const FaceKey&) const = default;
};

FaceKey face_key(const Plc& plc, const PlcFace& f) {
  FaceKey k;
  for (const auto& loop : f.loops) k.loops.insert(canonical_loop(loop));
  for (Index s : f.interior_segments) k.interior.insert({plc.segment(s).a, plc.segment(s).b});
  k.isolated.insert(f.isolated_points.begin(), f.isolated_points.end());
  k.marker = f.marker;
  return k;
}

std::set<std::pair<Index, Index>> input_segments(const Plc& plc) {
  std::set<std::pair<Index, Index>> s;
  for (const auto& seg : plc.segments()) {
    if (!seg.box) s.insert({seg.a, seg.b});
  }
  return s;
}

// read -> build -> write_poly -> read -> build: the same points, segments and faces.
void check_round_trip(const Plc& first, const std::string& stem) {
  CAPTURE(stem);
  const fs::path out = output_dir() / (stem + ".roundtrip.poly");
  write_poly(first, out.string());
  const PlcInput reread = read_poly(out.string());
  const Plc second = Plc::build(reread);

  REQUIRE(second.num_input_points() == first.num_input_points());
  for (Index v = 0; v < first.num_input_points(); ++v) {
    REQUIRE(second.point(v) == first.point(v));  // bit for bit
  }
  CHECK(input_segments(second) == input_segments(first));
  std::vector<FaceKey> a, b;
  for (const auto& f : first.faces()) {
    if (!f.box) a.push_back(face_key(first, f));
  }
  for (const auto& f : second.faces()) {
    if (!f.box) b.push_back(face_key(second, f));
  }
  REQUIRE(a.size() == b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    CAPTURE(i);
    CHECK(a[i] == b[i]);
  }
  REQUIRE(second.regions().size() == first.regions().size());
  for (std::size_t r = 0; r < first.regions().size(); ++r) {
    CHECK(second.regions()[r].point == first.regions()[r].point);
    CHECK(second.regions()[r].attribute == first.regions()[r].attribute);
    CHECK(second.regions()[r].max_volume == first.regions()[r].max_volume);
  }
  CHECK(std::equal(first.volume_holes().begin(), first.volume_holes().end(),
                   second.volume_holes().begin(), second.volume_holes().end()));

}

void check_round_trip(const std::string& path, const ReadOptions& options = {}) {
  CAPTURE(path);
  check_round_trip(Plc::build(read_input(path, options)), fs::path(path).stem().string());
}

}  // namespace

TEST_CASE("round trip through write_poly of every generated input") {
  for (const std::string& name : gen::example_names())
    check_round_trip(Plc::build(gen::example(name)), name);
}

TEST_CASE("round trip through write_poly of the real TetGen inputs"
          * doctest::test_suite("needs:corpus")) {
  for (const char* f : {"example.poly", "pittest1.poly", "spike-1-10.smesh", "wedge-1.smesh",
                        "slit-1.smesh"})
    check_round_trip(real(f));
}

TEST_CASE("round trip of merged surfaces (facets with hole loops)"
          * doctest::test_suite("needs:corpus")) {
  std::set<std::string> built;
  for (const char* f : {"schonhardt.off", "step.off", "fandisk.off", "couplingdown.off", "hinge.stl",
                        "lever.stl", "520644.stl", "472042.stl", "Offset2.obj", "c22.mesh"}) {
    const std::string path = real(f);
    try {
      Plc::build(read_input(path));
    } catch (const InputError& e) {
      MESSAGE("not a valid PLC, skipped: " << e.what());
      continue;
    }
    check_round_trip(path);
    built.insert(f);
  }
  // These three have merged facets with hole loops (28, 7 and 15 of them).
  CHECK(built.count("couplingdown.off") == 1);
  CHECK(built.count("hinge.stl") == 1);
  CHECK(built.count("lever.stl") == 1);
}

TEST_CASE("write_poly writes 1-based nodes with 17 digits, no box, and hole points inside holes") {
  const Plc plc = Plc::build(gen::lshape_hole());
  std::ostringstream text;
  write_poly(plc, text);
  const std::string s = text.str();
  CHECK(s.find("\n10 3 0 0\n1 0 0 0\n") != std::string::npos);  // 10 input points, no box
  CHECK(s.find("\n1 1\n") != std::string::npos);                // one facet, markers
  CHECK(s.find("\n2 1 1\n") != std::string::npos);              // 2 loops, 1 hole, marker 1
  const PlcInput back = parse_tetgen(s, "lshape.poly", TetgenFormat::poly);
  REQUIRE(back.facets.size() == 1);
  REQUIRE(back.facets[0].holes.size() == 1);
  const Vec3 h = back.facets[0].holes[0];
  CHECK(h.x() > 0.25);
  CHECK(h.x() < 0.75);
  CHECK(h.y() > 0.25);
  CHECK(h.y() < 0.75);
  CHECK(h.z() == 0);

  // 0.1 needs 17 digits to round-trip.
  PlcInput in = gen::cube();
  for (auto& p : in.points) p = Vec3(0.1 * p.x(), p.y() / 3, p.z());  // still axis-aligned
  std::ostringstream cube;
  write_poly(Plc::build(in), cube);
  CHECK(cube.str().find("\n8 0.10000000000000001 0.33333333333333331 1\n") != std::string::npos);
}

TEST_CASE("write_poly writes interior segments, isolated points and standalone segments") {
  // comb: the base facet carries 8 segments; tjunction and cube_slit2deg: a face
  // hanging from another (an interior segment of it).
  for (const char* f : {"comb", "tjunction", "cube_slit2deg", "fan"})
    check_round_trip(Plc::build(gen::example(f)), f);
  // A square facet with an isolated point inside, a standalone segment, and a point in
  // the volume.
  PlcInput in;
  in.source = "mixed";
  in.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0), Vec3(0.5, 0.5, 0),
               Vec3(0, 0, 1), Vec3(1, 1, 1), Vec3(0.5, 0.5, 0.5)};
  PlcInput::Facet square;
  square.polygons = {{0, 1, 2, 3}, {4}};
  in.facets.push_back(square);
  in.segments.push_back({5, 6, 0, 0});
  const Plc plc = Plc::build(in);
  const fs::path out = output_dir() / "mixed.poly";
  write_poly(plc, out.string());
  const PlcInput back = read_poly(out.string());
  CHECK(back.points.size() == 8);
  REQUIRE(back.facets.size() == 2);
  CHECK(back.facets[0].polygons.size() == 2);
  CHECK(back.facets[0].polygons[1] == std::vector<std::uint32_t>{4});
  CHECK(back.facets[1].polygons == std::vector<std::vector<std::uint32_t>>{{5, 6}});
  const Plc again = Plc::build(back);
  CHECK(input_segments(again) == input_segments(plc));
  CHECK(again.num_input_points() == 8);
}

TEST_CASE("a write_poly that cannot write leaves nothing behind") {
  const Plc plc = Plc::build(gen::cube());
  const fs::path dir = output_dir() / "no-such-dir";
  fs::remove_all(dir);
  CHECK_THROWS_AS(write_poly(plc, (dir / "x.poly").string()), std::system_error);
  CHECK(!fs::exists(dir));
  // Overwriting a good file replaces it whole.
  const fs::path good = output_dir() / "good.poly";
  std::ofstream(good) << "old";
  write_poly(plc, good.string());
  CHECK(read_poly(good.string()).facets.size() == 6);
}
