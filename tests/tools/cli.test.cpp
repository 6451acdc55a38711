// The sharpmesh command line tool, run as a child process: its subcommands' outputs and
// the exit-code contract (docs/tool.md: 0 success, 2 bad input or
// usage, never a crash, never a half-written or clobbered output file).
#include "sharpmesh/io/read_input.hpp"
#include "sharpmesh/modules/plc.hpp"

#include "tests/tools/tool_runner.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace sharpmesh::tool_test;
using namespace sharpmesh;

namespace {

struct Counts {
  std::size_t vertices = 0, segments = 0, faces = 0;
  friend bool operator==(const Counts&, const Counts&) = default;
};

// The input features of a file as the tool's reader and Plc::build see them (box excluded).
Counts plc_counts(const std::string& path) {
  const Plc plc = Plc::build(read_input(path, ReadOptions{}));
  Counts c;
  c.vertices = plc.num_input_points();
  for (const auto& s : plc.segments()) c.segments += s.box ? 0 : 1;
  for (const auto& f : plc.faces()) c.faces += f.box ? 0 : 1;
  return c;
}

// A polygon as a cycle up to rotation and direction (write_poly orients loops about the
// face normal, so the cyclic order may be reversed with respect to the input).
std::vector<std::uint32_t> canonical(std::vector<std::uint32_t> p) {
  std::vector<std::uint32_t> best;
  for (int dir = 0; dir < 2; ++dir) {
    for (std::size_t r = 0; r < p.size(); ++r) {
      std::vector<std::uint32_t> q(p.begin() + static_cast<std::ptrdiff_t>(r), p.end());
      q.insert(q.end(), p.begin(), p.begin() + static_cast<std::ptrdiff_t>(r));
      if (best.empty() || q < best) best = q;
    }
    std::reverse(p.begin(), p.end());
  }
  return best;
}

std::ostream& operator<<(std::ostream& os, const Counts& c) {
  return os << c.vertices << "/" << c.segments << "/" << c.faces;
}

const char* kBadPoly =
    "# a .poly whose third line is broken\n"
    "4 3 0 0\n"
    "1 0 0 zero\n"
    "2 1 0 0\n"
    "3 0 1 0\n"
    "4 0 0 1\n";

// Two unit squares crossing each other through their interiors (an invalid PLC).
const char* kCrossingPoly =
    "8 3 0 0\n"
    "1 0 0 0\n"
    "2 1 0 0\n"
    "3 1 1 0\n"
    "4 0 1 0\n"
    "5 0.5 -0.5 -0.5\n"
    "6 0.5 1.5 -0.5\n"
    "7 0.5 1.5 0.5\n"
    "8 0.5 -0.5 0.5\n"
    "2 0\n"
    "1\n"
    "4 1 2 3 4\n"
    "1\n"
    "4 5 6 7 8\n"
    "0\n"
    "0\n";

}  // namespace

TEST_CASE("gen writes each example; it reads back with the paper's counts") {
  struct Case {
    std::string args;
    Counts counts;
  };
  const std::vector<Case> cases = {
      {"pyramid", {5, 8, 5}},
      {"wheel", {46, 65, 21}},
      {"wheel --spokes 12", {30, 41, 13}},
      {"wheel --spokes 20 --no-base", {42, 61, 20}},
      {"multiwheel", {1556, 2134, 678}},
      {"multiwheel --seed 7 --bases", {1956, 2534, 778}},
  };
  int i = 0;
  for (const Case& c : cases) {
    CAPTURE(c.args);
    const fs::path file = scratch() / ("gen" + std::to_string(i++) + ".poly");
    const Result r = run("gen " + c.args + " -o " + quote(file));
    CHECK(r.code == 0);
    CHECK(r.err == "");
    CHECK(r.out.find("wrote " + file.string()) != std::string::npos);
    REQUIRE(fs::exists(file));
    CHECK(plc_counts(file) == c.counts);
  }
}

TEST_CASE("gen pyramid and wheel reproduce the corpus files' geometry"
          * doctest::test_suite("needs:corpus")) {
  for (const std::string& name : {std::string("pyramid"), std::string("wheel")}) {
    CAPTURE(name);
    const fs::path file = scratch() / (name + "-corpus.poly");
    REQUIRE(run("gen " + name + " -o " + quote(file)).code == 0);
    const PlcInput ours = read_input(file, ReadOptions{});
    const PlcInput theirs =
        read_input(test::corpus_path("generated/" + std::string(name == "wheel" ? "wheel20" : name) +
                                     ".poly"),
                   ReadOptions{});
    REQUIRE(ours.points.size() == theirs.points.size());
    for (std::size_t v = 0; v < ours.points.size(); ++v) {
      CHECK((ours.points[v] - theirs.points[v]).norm() < 1e-14);
    }
    REQUIRE(ours.facets.size() == theirs.facets.size());
    for (std::size_t f = 0; f < ours.facets.size(); ++f) {
      REQUIRE(ours.facets[f].polygons.size() == theirs.facets[f].polygons.size());
      for (std::size_t p = 0; p < ours.facets[f].polygons.size(); ++p) {
        CHECK(canonical(ours.facets[f].polygons[p]) == canonical(theirs.facets[f].polygons[p]));
      }
    }
  }
}

TEST_CASE("gen is deterministic: the same seed writes the same bytes") {
  const fs::path a = scratch() / "mw-a.poly", b = scratch() / "mw-b.poly",
                 c = scratch() / "mw-c.poly";
  REQUIRE(run("gen multiwheel --seed 11 -o " + quote(a)).code == 0);
  REQUIRE(run("gen multiwheel --seed 11 -o " + quote(b)).code == 0);
  REQUIRE(run("gen multiwheel --seed 12 -o " + quote(c)).code == 0);
  CHECK(slurp(a) == slurp(b));
  CHECK(slurp(a) != slurp(c));
}

namespace {

// `sharpmesh convert INPUT` writes the PLC it validated: it reads back to the same features.
void check_convert(const std::string& name) {
  CAPTURE(name);
  const std::string in = input_file(name);
  const fs::path out = scratch() / (fs::path(in).stem().string() + ".converted.poly");
  const Result r = run("convert " + quote(in) + " -o " + quote(out));
  CHECK(r.code == 0);
  CHECK(r.err == "");
  REQUIRE(fs::exists(out));
  CHECK(plc_counts(out) == plc_counts(in));
}

}  // namespace

TEST_CASE("convert reads a generated .poly and writes a valid .poly") {
  check_convert("cube_slit2deg");
}

TEST_CASE("convert reads corpus surface meshes and writes a valid .poly"
          * doctest::test_suite("needs:corpus")) {
  for (const char* rel : {"real/schonhardt.off", "real/step.off", "real/hinge.stl", "real/lever.stl"})
    check_convert(rel);
}

TEST_CASE("convert --no-merge-coplanar keeps every triangle a face"
          * doctest::test_suite("needs:corpus")) {
  const std::string hinge = input_file("real/hinge.stl");  // 1212 triangles
  const fs::path merged = scratch() / "hinge.merged.poly", kept = scratch() / "hinge.kept.poly";
  REQUIRE(run("convert " + quote(hinge) + " -o " + quote(merged)).code == 0);
  REQUIRE(run("convert --no-merge-coplanar " + quote(hinge) + " -o " + quote(kept)).code == 0);
  CHECK(plc_counts(kept).faces == 1212);
  CHECK(plc_counts(merged).faces < 1212);
  CHECK(plc_counts(merged).vertices == plc_counts(kept).vertices);
}

TEST_CASE("bad input exits 2 with a message naming the file, line or features") {
  SUBCASE("a missing file") {
    const std::string missing = (scratch() / "no-such-file.poly").string();
    const Result r = run("convert " + quote(missing) + " -o " + quote(scratch() / "x.poly"));
    CHECK(r.code == 2);
    CHECK(r.err.rfind("sharpmesh: error: ", 0) == 0);
    CHECK(r.err.find("no-such-file.poly") != std::string::npos);
    CHECK_FALSE(fs::exists(scratch() / "x.poly"));
  }
  SUBCASE("a malformed .poly: the message has the file and the line") {
    const fs::path bad = scratch() / "malformed.poly";
    write_file(bad, kBadPoly);
    const Result r = run("convert " + quote(bad) + " -o " + quote(scratch() / "y.poly"));
    CHECK(r.code == 2);
    CHECK(r.err.rfind("sharpmesh: error: ", 0) == 0);
    CHECK(r.err.find("malformed.poly:3") != std::string::npos);
    CHECK_FALSE(fs::exists(scratch() / "y.poly"));
  }
  SUBCASE("an invalid PLC (two crossing faces): the message names both faces") {
    const fs::path bad = scratch() / "crossing.poly";
    write_file(bad, kCrossingPoly);
    const Result r = run("convert " + quote(bad) + " -o " + quote(scratch() / "z.poly"));
    CHECK(r.code == 2);
    CHECK(r.err.rfind("sharpmesh: error: ", 0) == 0);
    CHECK(r.err.find("crossing.poly") != std::string::npos);
    INFO("stderr: ", r.err);
    // The crossing is found where an edge of one square pierces the other: the message
    // names a feature of each square with its source line.
    CHECK(r.err.find("intersect") != std::string::npos);
    CHECK(r.err.find("face") != std::string::npos);
    CHECK(r.err.find("line") != std::string::npos);
    CHECK_FALSE(fs::exists(scratch() / "z.poly"));
  }
}

TEST_CASE("an output that cannot be written exits 2 naming it") {
  const fs::path nowhere = scratch() / "no-such-dir" / "out.poly";
  const Result r = run("gen pyramid -o " + quote(nowhere));
  CHECK(r.code == 2);
  CHECK(r.err.rfind("sharpmesh: error: ", 0) == 0);
  CHECK(r.err.find(nowhere.string()) != std::string::npos);
  const Result dir = run("gen pyramid -o " + quote(scratch()));
  CHECK(dir.code == 2);
  CHECK(dir.err.find(scratch().string()) != std::string::npos);
}

TEST_CASE("a failed convert never replaces an existing good output") {
  const fs::path good = scratch() / "good.poly";
  REQUIRE(run("gen pyramid -o " + quote(good)).code == 0);
  const std::string before = slurp(good);
  REQUIRE_FALSE(before.empty());
  const fs::path malformed = scratch() / "keep-malformed.poly";
  const fs::path crossing = scratch() / "keep-crossing.poly";
  write_file(malformed, kBadPoly);
  write_file(crossing, kCrossingPoly);
  for (const fs::path& in : {malformed, crossing, scratch() / "keep-missing.poly"}) {
    CAPTURE(in);
    CHECK(run("convert " + quote(in) + " -o " + quote(good)).code == 2);
    CHECK(slurp(good) == before);
  }
  // No temporary file is left beside the output.
  int files = 0;
  for (const auto& e : fs::directory_iterator(scratch())) {
    if (e.path().filename().string().find("good.poly") != std::string::npos) ++files;
  }
  CHECK(files == 1);
}

TEST_CASE("bad usage exits 2 with a message on stderr, not CLI11's own codes") {
  const std::string out = quote(scratch() / "usage.poly");
  for (const std::string& args :
       {std::string(""), std::string("frobnicate"), std::string("--no-such-option"),
        "gen cylinder -o " + out, std::string("gen pyramid"), "gen pyramid --spokes 3 -o " + out,
        "gen wheel --spokes 0 -o " + out, "gen wheel --spokes 1001 -o " + out,
        "gen wheel --spokes many -o " + out, "gen wheel --seed 3 -o " + out,
        "gen pyramid --bases -o " + out, std::string("convert"), std::string("convert in.poly"),
        "-q -v gen pyramid -o " + out}) {
    CAPTURE(args);
    const Result r = run(args);
    CHECK(r.code == 2);
    CHECK(r.err.rfind("sharpmesh: error: ", 0) == 0);
  }
  CHECK_FALSE(fs::exists(scratch() / "usage.poly"));
}

TEST_CASE("--version, --help, --quiet") {
  const Result version = run("--version");
  CHECK(version.code == 0);
  CHECK(version.out.rfind("sharpmesh ", 0) == 0);
  const Result help = run("--help");
  CHECK(help.code == 0);
  CHECK(help.out.find("gen") != std::string::npos);
  CHECK(help.out.find("convert") != std::string::npos);
  CHECK(run("gen --help").code == 0);

  const fs::path file = scratch() / "quiet.poly";
  const Result quiet = run("-q gen pyramid -o " + quote(file));
  CHECK(quiet.code == 0);
  CHECK(quiet.out == "");
  CHECK(fs::exists(file));
  // Global options may also follow the subcommand.
  const Result quiet_after = run("gen pyramid -o " + quote(file) + " --quiet");
  CHECK(quiet_after.code == 0);
  CHECK(quiet_after.out == "");
  const Result loud = run("gen pyramid -o " + quote(file));
  CHECK(loud.out.find("5 vertices, 8 segments, 5 faces") != std::string::npos);
}
