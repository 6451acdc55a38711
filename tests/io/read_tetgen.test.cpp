#include "sharpmesh/io/read_tetgen.hpp"

#include "sharpmesh/modules/errors.hpp"

#include "tests/test_inputs.hpp"
#include "tools/gen/generators.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

namespace fs = std::filesystem;
using namespace sharpmesh;

namespace {

// A third-party input of the corpus (only in needs:corpus test cases).
std::string real(const std::string& file) { return sharpmesh::test::corpus_path("real/" + file); }

std::size_t count_polygons(const PlcInput& in) {
  std::size_t n = 0;
  for (const auto& f : in.facets) n += f.polygons.size();
  return n;
}
std::size_t count_facet_holes(const PlcInput& in) {
  std::size_t n = 0;
  for (const auto& f : in.facets) n += f.holes.size();
  return n;
}

PlcInput parse(const std::string& text, TetgenFormat format = TetgenFormat::poly,
               const CompanionReader& companion = {}) {
  return parse_tetgen(text, "test.poly", format, companion);
}

// The InputError thrown by parsing `text`, checking it names the file and `line`.
std::string error_of(const std::string& text, int line, TetgenFormat format = TetgenFormat::poly) {
  try {
    parse(text, format);
  } catch (const InputError& e) {
    CHECK(e.file() == "test.poly");
    CHECK(e.line() == line);
    return e.what();
  }
  FAIL("no InputError for:\n" << text);
  return {};
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

const char* kCube1 = R"(# unit cube, 1-based
8 3 0 0
1 0 0 0
2 1 0 0
3 1 1 0
4 0 1 0
5 0 0 1
6 1 0 1
7 1 1 1
8 0 1 1
6 1
1 0 1
4 1 2 3 4
1 0 2
4 5 6 7 8
1 0 3
4 1 2 6 5
1 0 4
4 2 3 7 6
1 0 5
4 3 4 8 7
1 0 6
4 4 1 5 8
0
0
)";

}  // namespace

TEST_CASE("every generated input, written as .poly, reads with its counts") {
  // Vertices and faces (= facets) of each generated input (tools/gen/generators.hpp).
  const std::map<std::string, std::pair<std::size_t, std::size_t>> expected = {
      {"pyramid", {5, 5}},       {"wheel20", {46, 21}},
      {"multiwheel", {1556, 678}}, {"needle", {4, 4}},
      {"fan", {21, 10}},         {"comb", {36, 9}},
      {"cube_slit2deg", {12, 7}}, {"cone", {65, 65}},
      {"tjunction", {12, 7}},    {"lshape_hole", {10, 1}},
      {"cube", {8, 6}},          {"nested_cubes", {16, 12}},
      {"wheel20_nobase", {42, 20}}, {"wheel12", {30, 13}},
      {"multiwheel_base", {1956, 778}}, {"coplanar_squares_1e-2", {8, 2}},
      {"coplanar_squares_1e-3", {8, 2}},
  };
  std::size_t seen = 0;
  for (const std::string& stem : sharpmesh::gen::example_names()) {
    CAPTURE(stem);
    const std::string path = sharpmesh::test::input_file(stem);
    const PlcInput in = read_poly(path);
    REQUIRE(expected.count(stem) == 1);
    CHECK(in.points.size() == expected.at(stem).first);
    CHECK(in.facets.size() == expected.at(stem).second);
    CHECK(in.point_lines.size() == in.points.size());
    CHECK(in.source == path);
    for (const auto& f : in.facets) {
      CHECK(f.line > 0);
      for (const auto& poly : f.polygons) {
        for (auto v : poly) CHECK(v < in.points.size());
      }
    }
    ++seen;
  }
  CHECK(seen == expected.size());
}

TEST_CASE("the real TetGen inputs read with the counts of SOURCES.md"
          * doctest::test_suite("needs:corpus")) {
  SUBCASE("example.poly") {
    const PlcInput in = read_poly(real("example.poly"));
    CHECK(in.points.size() == 28);
    CHECK(in.facets.size() == 23);
    CHECK(count_polygons(in) == 24);
    CHECK(count_facet_holes(in) == 1);
    CHECK(in.volume_holes.size() == 2);
    REQUIRE(in.regions.size() == 2);
    // "1  1  0.25  0.1  10  0.001": region 1 at (1, 0.25, 0.1), attribute 10, max volume 0.001.
    CHECK(in.regions[0].point == PlcInput::Point(1, 0.25, 0.1));
    CHECK(in.regions[0].attribute == 10);
    CHECK(in.regions[0].max_volume == 0.001);
    CHECK(in.regions[1].point == PlcInput::Point(1, 0.5, 4));
    CHECK(in.regions[1].attribute == 20);
    CHECK(in.regions[1].max_volume == 0.01);
    // Facet 3: two polygons (1-based 1 2 6 5 and 21 22 26 25), one hole at (1, 0, 2.25).
    const auto& f3 = in.facets[2];
    CHECK(f3.marker == 3);
    REQUIRE(f3.polygons.size() == 2);
    CHECK(f3.polygons[0] == std::vector<std::uint32_t>{0, 1, 5, 4});
    CHECK(f3.polygons[1] == std::vector<std::uint32_t>{20, 21, 25, 24});
    REQUIRE(f3.holes.size() == 1);
    CHECK(f3.holes[0] == PlcInput::Point(1, 0, 2.25));
    CHECK(in.facets[1].marker == 9);
    CHECK(in.point_lines[0] == 2);
  }
  SUBCASE("pittest1.poly") {
    const PlcInput in = read_poly(real("pittest1.poly"));
    CHECK(in.points.size() == 416);
    CHECK(in.facets.size() == 422);
    CHECK(count_polygons(in) == 424);
    CHECK(count_facet_holes(in) == 2);
    CHECK(in.volume_holes.size() == 1);
    CHECK(in.regions.size() == 8);
    for (const auto& r : in.regions) CHECK(r.max_volume == 0.1);
  }
  struct Smesh {
    const char* file;
    std::size_t points, facets;
  };
  for (const Smesh s : {Smesh{"spike-1-10.smesh", 11, 11}, Smesh{"wedge-1.smesh", 6, 5},
                        Smesh{"slit-1.smesh", 14, 13}}) {
    CAPTURE(s.file);
    const PlcInput in = read_smesh(real(s.file));
    CHECK(in.points.size() == s.points);
    CHECK(in.facets.size() == s.facets);
    CHECK(count_polygons(in) == s.facets);
    CHECK(in.volume_holes.empty());
    CHECK(in.regions.empty());
  }
  // slit-1.smesh is 0-based with markers: "4 0 1 2 3 1" is the first facet, marker 1.
  const PlcInput slit = read_smesh(real("slit-1.smesh"));
  CHECK(slit.facets[0].polygons[0] == std::vector<std::uint32_t>{0, 1, 2, 3});
  CHECK(slit.facets[0].marker == 1);
  CHECK(slit.facets[7].polygons[0] == std::vector<std::uint32_t>{8, 10, 12});
  CHECK(slit.facets[7].marker == 9);  // "3 8 10 12 9": 3 corners, marker 9
}

TEST_CASE("0- and 1-based files give the same 0-based PlcInput") {
  const PlcInput one = parse(kCube1);
  // The same cube, 0-based.
  const char* kCube0 = R"(8 3 0 0
0 0 0 0
1 1 0 0
2 1 1 0
3 0 1 0
4 0 0 1
5 1 0 1
6 1 1 1
7 0 1 1
6 1
1 0 1
4 0 1 2 3
1 0 2
4 4 5 6 7
1 0 3
4 0 1 5 4
1 0 4
4 1 2 6 5
1 0 5
4 2 3 7 6
1 0 6
4 3 0 4 7
)";
  const PlcInput z = parse(kCube0);
  CHECK(one.points == z.points);
  REQUIRE(one.facets.size() == z.facets.size());
  for (std::size_t f = 0; f < one.facets.size(); ++f) {
    CHECK(one.facets[f].polygons == z.facets[f].polygons);
    CHECK(one.facets[f].marker == z.facets[f].marker);
  }
  CHECK(one.facets[0].polygons[0] == std::vector<std::uint32_t>{0, 1, 2, 3});
  CHECK(one.point_lines[0] == 3);
  CHECK(one.facets[0].line == 12);
  CHECK(z.facets[0].line == 11);
}

TEST_CASE("comments, blank lines, wrapped corner lists, attributes, markers, segments") {
  const std::string text = R"(
# header comment

4 3 2 1   # 4 nodes, 2 attributes, markers
1 0 0 0   0.5 7  3
2 1 0 0   0.5 7  3
3 0 1 0   # attributes omitted: TetGen defaults them
4 0 0 1   1 2 4

2 1
3 0 5      # facet with a triangle, a segment and a point, marker 5
3 1 2
   3       # wrapped corner list
2 1 4
1 4
1 1        # one polygon, one hole, no marker
3 1 2 4
1 0.1 0.1 0.0
1
1 5 5 5
1
1 0.2 0.2 0.2 3
)";
  const PlcInput in = parse(text);
  CHECK(in.points.size() == 4);
  CHECK(in.point_lines == std::vector<int>{5, 6, 7, 8});
  REQUIRE(in.facets.size() == 2);
  CHECK(in.facets[0].line == 11);
  CHECK(in.facets[0].marker == 5);
  REQUIRE(in.facets[0].polygons.size() == 3);
  CHECK(in.facets[0].polygons[0] == std::vector<std::uint32_t>{0, 1, 2});
  CHECK(in.facets[0].polygons[1] == std::vector<std::uint32_t>{0, 3});  // a segment in the facet
  CHECK(in.facets[0].polygons[2] == std::vector<std::uint32_t>{3});     // a point in the facet
  CHECK(in.facets[1].marker == 0);
  CHECK(in.facets[1].holes == std::vector<PlcInput::Point>{PlcInput::Point(0.1, 0.1, 0)});
  CHECK(in.volume_holes == std::vector<PlcInput::Point>{PlcInput::Point(5, 5, 5)});
  REQUIRE(in.regions.size() == 1);
  CHECK(in.regions[0].attribute == 3);
  CHECK(in.regions[0].max_volume == -1);
  CHECK(in.segments.empty());
}

TEST_CASE("hole and region lists may be missing at the end of the file") {
  std::string text = kCube1;
  text = text.substr(0, text.rfind("0\n0\n"));
  const PlcInput in = parse(text);
  CHECK(in.facets.size() == 6);
  CHECK(in.volume_holes.empty());
  CHECK(in.regions.empty());
}

TEST_CASE("an empty node list takes the nodes from the .node file beside the .poly") {
  const std::string poly = "0 3 0 0\n1 0\n1\n3 0 1 2\n";
  std::string asked;
  const PlcInput in = parse(poly, TetgenFormat::poly, [&](const std::string& path) {
    asked = path;
    return std::string("3 3 0 0\n0 0 0 0\n1 1 0 0\n2 0 1 0\n");
  });
  CHECK(asked == "test.node");
  CHECK(in.points.size() == 3);
  CHECK(in.point_lines.empty());  // the lines are in the .node file, not in test.poly
  REQUIRE(in.facets.size() == 1);
  CHECK(in.facets[0].polygons[0] == std::vector<std::uint32_t>{0, 1, 2});  // 0-based .node

  // From disk, with the real file names.
  const fs::path dir = fs::path(SHARPMESH_BINARY_DIR) / "test-output" / "read_tetgen";
  fs::create_directories(dir);
  std::ofstream(dir / "tri.poly") << poly;
  std::ofstream(dir / "tri.node") << "3 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n";
  CHECK_THROWS_AS(read_poly((dir / "tri.poly").string()), InputError);  // 1-based: 0 out of range
  std::ofstream(dir / "tri.poly") << "0 3 0 0\n1 0\n1\n3 1 2 3\n";
  const PlcInput disk = read_poly((dir / "tri.poly").string());
  CHECK(disk.points.size() == 3);
  CHECK(disk.facets[0].polygons[0] == std::vector<std::uint32_t>{0, 1, 2});
  fs::remove(dir / "tri.node");
  try {
    read_poly((dir / "tri.poly").string());
    FAIL("expected InputError");
  } catch (const InputError& e) {
    CHECK(e.line() == 1);
    CHECK(contains(e.what(), "tri.node"));
  }
}

TEST_CASE("a .node file alone is a PLC of points") {
  const PlcInput in =
      parse("# points\n3 3 0 1\n0 0 0 0 1\n1 1 0 0 1\n2 0 1 0 2\n", TetgenFormat::node);
  CHECK(in.points.size() == 3);
  CHECK(in.facets.empty());
  CHECK(in.point_lines == std::vector<int>{3, 4, 5});
}

TEST_CASE("every malformed TetGen file is an InputError with the file and the line") {
  const std::string header = "3 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n";
  SUBCASE("empty or comment-only") {
    CHECK(contains(error_of("", 0), "end of file"));
    CHECK(contains(error_of("# nothing\n\n", 0), "end of file"));
  }
  SUBCASE("truncated node list") {
    CHECK(contains(error_of("3 3 0 0\n1 0 0 0\n2 1 0 0\n", 3), "end of file"));
    CHECK(contains(error_of("3 3 0 0\n1 0 0 0\n2 1 0\n", 3), "node coordinate"));
  }
  SUBCASE("truncated facet list") {
    CHECK(contains(error_of(header, 4), "facet list header"));
    CHECK(contains(error_of(header + "1 0\n1\n", 6), "end of file"));
    CHECK(contains(error_of(header + "1 0\n1\n3 1 2\n", 7), "end of file"));
    CHECK(contains(error_of(header + "2 0\n1\n3 1 2 3\n", 7), "facet 2 of 2"));
    CHECK(contains(error_of(header + "1 0\n1 1\n3 1 2 3\n", 7), "hole 1 of facet 1"));
  }
  SUBCASE("truncated hole or region list") {
    CHECK(contains(error_of(header + "1 0\n1\n3 1 2 3\n2\n1 0 0 0\n", 9), "volume hole 2"));
    CHECK(contains(error_of(header + "1 0\n1\n3 1 2 3\n0\n1\n1 0 0\n", 10), "region coordinate"));
  }
  SUBCASE("wrong counts leave content over") {
    CHECK(contains(error_of(header + "1 0\n1\n3 1 2 3\n0\n0\n7\n", 10), "unexpected content"));
    // Two nodes declared, three given: the third is read as the facet list header.
    CHECK(contains(error_of("2 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n", 4), "end of file"));
  }
  SUBCASE("bad numbers") {
    CHECK(contains(error_of("3 3 0 0\n1 0 0 0\n2 1 x 0\n3 0 1 0\n", 3), "'x'"));
    CHECK(contains(error_of("3 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n1 0\n1\n3 1 2 3.5\n", 7),
                   "'3.5'"));
    CHECK(contains(error_of("three 3 0 0\n", 1), "number of nodes"));
    CHECK(contains(error_of("3 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 1e999\n", 4), "finite"));
  }
  SUBCASE("nan and inf") {
    CHECK(contains(error_of("3 3 0 0\n1 0 0 0\n2 nan 0 0\n3 0 1 0\n", 3), "'nan'"));
    CHECK(contains(error_of("3 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 -inf 0\n", 4), "'-inf'"));
    CHECK(contains(error_of(header + "1 0\n1 1\n3 1 2 3\n1 0 inf 0\n", 8), "'inf'"));
    CHECK(contains(error_of(header + "1 0\n1\n3 1 2 3\n0\n1\n1 0 0 0 NaN\n", 10), "'NaN'"));
  }
  SUBCASE("out-of-range and negative indices") {
    CHECK(contains(error_of(header + "1 0\n1\n3 1 2 4\n", 7), "out of range [1, 3]"));
    CHECK(contains(error_of(header + "1 0\n1\n3 1 2 0\n", 7), "out of range"));
    CHECK(contains(error_of(header + "1 0\n1\n3 1 -2 3\n", 7), "out of range"));
    CHECK(contains(error_of(header + "1 0\n1\n3 1 2 99999999999999999999\n", 7), "integer"));
    CHECK(contains(error_of("3 3 0 0\n2 0 0 0\n", 2), "first node index"));
    CHECK(contains(error_of("3 3 0 0\n1 0 0 0\n3 1 0 0\n", 3), "out of sequence"));
  }
  SUBCASE("bad counts") {
    CHECK(contains(error_of("-3 3 0 0\n", 1), "between 0 and"));
    CHECK(contains(error_of("3 2 0 0\n", 1), "dimension must be 3"));
    CHECK(contains(error_of(header + "-1 0\n", 5), "number of facets"));
    CHECK(contains(error_of(header + "1 0\n0\n", 6), "has no polygons"));
    CHECK(contains(error_of(header + "1 0\n1 -1\n", 6), "facet holes"));
  }
  SUBCASE("too few vertices in a polygon") {
    CHECK(contains(error_of(header + "1 0\n1\n0\n", 7), "at least 1 corner"));
    CHECK(contains(error_of(header + "1 0\n0\n", 6, TetgenFormat::smesh), "at least 1 corner"));
  }
  SUBCASE("a bogus huge count fails at the end of the file without a huge allocation") {
    CHECK(contains(error_of("2000000000 3 0 0\n1 0 0 0\n", 2), "end of file"));
    CHECK(contains(error_of(header + "2000000000 0\n", 5), "end of file"));
    CHECK(contains(error_of(header + "1 0\n2000000000\n3 1 2 3\n", 7), "end of file"));
    CHECK(contains(error_of(header + "1 0\n1\n2000000000 1 2 3\n", 7), "end of file"));
  }
  SUBCASE("a missing file") {
    try {
      read_poly("/nonexistent/dir/file.poly");
      FAIL("expected InputError");
    } catch (const InputError& e) {
      CHECK(e.file() == "/nonexistent/dir/file.poly");
      CHECK(contains(e.what(), "cannot open"));
    }
  }
}
