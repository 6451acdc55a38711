// Medit .mesh writer: the keyword sections read back to exactly the mesh written
// (1-based references, refs = markers / regions, bit-exact coordinates).
#include "sharpmesh/io/write_medit.hpp"

#include "tests/io/writer_fixture.hpp"

#include <doctest/doctest.h>

#include <map>
#include <sstream>

using namespace writer_test;
using sharpmesh::TetMesh;

namespace {

// Sections by keyword: each entry a row of tokens.
struct Medit {
  std::vector<std::string> order;  // keywords in file order
  std::map<std::string, std::vector<std::vector<std::string>>> sections;
};

Medit parse_medit(const std::string& text) {
  std::istringstream is(text);
  Medit m;
  std::string word;
  REQUIRE((is >> word));
  CHECK(word == "MeshVersionFormatted");
  REQUIRE((is >> word));
  CHECK(word == "2");
  REQUIRE((is >> word));
  CHECK(word == "Dimension");
  REQUIRE((is >> word));
  CHECK(word == "3");
  const std::map<std::string, int> columns = {
      {"Vertices", 4}, {"Edges", 3}, {"Triangles", 4}, {"Tetrahedra", 5}};
  while (is >> word) {
    if (word == "End") break;
    REQUIRE_MESSAGE(columns.count(word), "unexpected keyword " << word);
    m.order.push_back(word);
    std::string count;
    REQUIRE((is >> count));
    const auto n = parse_int(count);
    CHECK(n > 0);  // empty sections are left out
    auto& rows = m.sections[word];
    for (long long i = 0; i < n; ++i) {
      rows.emplace_back(columns.at(word));
      for (auto& t : rows.back()) REQUIRE((is >> t));
    }
  }
  CHECK(word == "End");
  CHECK(!(is >> word));  // nothing after End
  return m;
}

std::string medit_of(const TetMesh& m) {
  std::ostringstream os;
  sharpmesh::write_medit(os, m);
  return os.str();
}

}  // namespace

TEST_CASE(".mesh: vertices with marker refs, edges, triangles and tets with 1-based vertices and refs") {
  const TetMesh m = cube_mesh();
  const Medit f = parse_medit(medit_of(m));
  CHECK(f.order == std::vector<std::string>{"Vertices", "Edges", "Triangles", "Tetrahedra"});
  const auto& v = f.sections.at("Vertices");
  REQUIRE(v.size() == m.points.size());
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (int k = 0; k < 3; ++k) CHECK(same_bits(parse_double(v[i][k]), m.points[i][k]));
    CHECK(parse_int(v[i][3]) == m.point_marker[i]);
  }
  const auto& e = f.sections.at("Edges");
  REQUIRE(e.size() == m.edges.size());
  for (std::size_t i = 0; i < e.size(); ++i) {
    for (int k = 0; k < 2; ++k) CHECK(parse_int(e[i][k]) == m.edges[i].v[k] + 1);
    CHECK(parse_int(e[i][2]) == m.edges[i].marker);
  }
  const auto& t = f.sections.at("Triangles");
  REQUIRE(t.size() == m.faces.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    for (int k = 0; k < 3; ++k) CHECK(parse_int(t[i][k]) == m.faces[i].v[k] + 1);
    CHECK(parse_int(t[i][3]) == m.faces[i].marker);
  }
  const auto& tt = f.sections.at("Tetrahedra");
  REQUIRE(tt.size() == m.tets.size());
  for (std::size_t i = 0; i < tt.size(); ++i) {
    for (int k = 0; k < 4; ++k) CHECK(parse_int(tt[i][k]) == m.tets[i][k] + 1);
    CHECK(parse_int(tt[i][4]) == m.tet_region[i]);
  }
}

TEST_CASE(".mesh without optional arrays writes refs 0; empty sections are left out") {
  const Medit f = parse_medit(medit_of(bare_cube_mesh()));
  for (const auto& row : f.sections.at("Vertices")) CHECK(row[3] == "0");
  for (const auto& row : f.sections.at("Tetrahedra")) CHECK(row[4] == "0");

  TetMesh only_tets = bare_cube_mesh();
  only_tets.faces.clear();
  only_tets.edges.clear();
  CHECK(parse_medit(medit_of(only_tets)).order == std::vector<std::string>{"Vertices", "Tetrahedra"});
  CHECK(parse_medit(medit_of(TetMesh{})).order.empty());
}

TEST_CASE("write_medit to a file writes exactly the stream content") {
  const TetMesh m = cube_mesh();
  TempDir dir("medit");
  sharpmesh::write_medit(m, dir / "a.mesh");
  CHECK(entries(dir.path()) == std::vector<std::string>{"a.mesh"});
  CHECK(read_file(dir / "a.mesh") == medit_of(m));
}
