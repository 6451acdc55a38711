// TetGen .node/.ele/.face/.edge writer: the files read back to exactly the mesh written
// (1-based, TetGen's header lines, bit-exact coordinates, attributes and markers).
#include "sharpmesh/io/write_tetgen.hpp"

#include "tests/io/writer_fixture.hpp"

#include <doctest/doctest.h>

#include <sstream>
#include <stdexcept>

using namespace writer_test;
using sharpmesh::TetMesh;

namespace {

// A TetGen file: the header's numbers, then one token row per entry. The entries must
// follow the header immediately; the only other lines allowed are comments after them.
struct TetgenFile {
  std::vector<long long> header;
  std::vector<std::vector<std::string>> rows;
};

TetgenFile parse_tetgen(const std::string& text, std::size_t columns_per_row) {
  const auto lines = lines_of(text);
  REQUIRE(!lines.empty());
  TetgenFile f;
  for (const auto& t : split(lines[0])) f.header.push_back(parse_int(t));
  REQUIRE(!f.header.empty());
  const auto n = static_cast<std::size_t>(f.header[0]);
  REQUIRE(lines.size() >= n + 1);
  for (std::size_t i = 1; i <= n; ++i) {
    f.rows.push_back(split(lines[i]));
    REQUIRE_MESSAGE(f.rows.back().size() == columns_per_row, "line " << i + 1 << ": " << lines[i]);
    CHECK(parse_int(f.rows.back()[0]) == static_cast<long long>(i));  // 1-based numbering
  }
  for (std::size_t i = n + 1; i < lines.size(); ++i) CHECK(lines[i].rfind("# ", 0) == 0);
  CHECK(text.back() == '\n');
  return f;
}

template <class F>
std::string to_string(F write, const TetMesh& m) {
  std::ostringstream os;
  write(os, m);
  return os.str();
}

}  // namespace

TEST_CASE("the test mesh is right-handed, as TetMesh requires") {
  const TetMesh m = cube_mesh();
  CHECK_NOTHROW(sharpmesh::validate(m));
  for (const auto& t : m.tets) CHECK(volume_sign(m, t) == 1);
}

TEST_CASE(".node: header '<n> 3 <attributes> <markers>', coordinates bit-exact, owner/kind attributes, marker") {
  const TetMesh m = cube_mesh();
  const auto f = parse_tetgen(to_string(sharpmesh::write_tetgen_node, m), 1 + 3 + 3 + 1);
  CHECK(f.header == std::vector<long long>{9, 3, 3, 1});
  for (std::size_t i = 0; i < m.points.size(); ++i) {
    const auto& r = f.rows[i];
    for (int k = 0; k < 3; ++k) CHECK(same_bits(parse_double(r[1 + k]), m.points[i][k]));
    CHECK(parse_int(r[4]) == m.point_owner_dim[i]);
    CHECK(parse_int(r[5]) == m.point_owner_id[i]);
    CHECK(parse_int(r[6]) == static_cast<int>(m.point_kind[i]));
    CHECK(parse_int(r[7]) == m.point_marker[i]);
  }
  // Shortest round-trip form, not 17 digits always.
  CHECK(f.rows[0][1] == "0.1");
}

TEST_CASE(".node without the optional arrays: '<n> 3 0 0' and coordinates only") {
  const TetMesh m = bare_cube_mesh();
  const auto f = parse_tetgen(to_string(sharpmesh::write_tetgen_node, m), 4);
  CHECK(f.header == std::vector<long long>{9, 3, 0, 0});
  for (std::size_t i = 0; i < m.points.size(); ++i)
    for (int k = 0; k < 3; ++k) CHECK(same_bits(parse_double(f.rows[i][1 + k]), m.points[i][k]));

  TetMesh kind_only = m;  // one attribute column when only the kind is known
  kind_only.point_kind = cube_mesh().point_kind;
  const auto g = parse_tetgen(to_string(sharpmesh::write_tetgen_node, kind_only), 5);
  CHECK(g.header == std::vector<long long>{9, 3, 1, 0});
  CHECK(g.rows[8][4] == "1");  // point 8 is a box point
}

TEST_CASE(".ele: '<m> 4 1', 1-based vertices in the stored order, region attribute") {
  const TetMesh m = cube_mesh();
  const auto f = parse_tetgen(to_string(sharpmesh::write_tetgen_ele, m), 6);
  CHECK(f.header == std::vector<long long>{6, 4, 1});
  for (std::size_t i = 0; i < m.tets.size(); ++i) {
    for (int k = 0; k < 4; ++k) CHECK(parse_int(f.rows[i][1 + k]) == m.tets[i][k] + 1);
    CHECK(parse_int(f.rows[i][5]) == m.tet_region[i]);
  }
  const auto g = parse_tetgen(to_string(sharpmesh::write_tetgen_ele, bare_cube_mesh()), 5);
  CHECK(g.header == std::vector<long long>{6, 4, 0});
}

TEST_CASE(".face and .edge: '<k> 1', 1-based vertices, input feature id as marker") {
  const TetMesh m = cube_mesh();
  const auto f = parse_tetgen(to_string(sharpmesh::write_tetgen_face, m), 5);
  CHECK(f.header == std::vector<long long>{12, 1});
  for (std::size_t i = 0; i < m.faces.size(); ++i) {
    for (int k = 0; k < 3; ++k) CHECK(parse_int(f.rows[i][1 + k]) == m.faces[i].v[k] + 1);
    CHECK(parse_int(f.rows[i][4]) == m.faces[i].marker);
  }
  const auto e = parse_tetgen(to_string(sharpmesh::write_tetgen_edge, m), 4);
  CHECK(e.header == std::vector<long long>{12, 1});
  for (std::size_t i = 0; i < m.edges.size(); ++i) {
    for (int k = 0; k < 2; ++k) CHECK(parse_int(e.rows[i][1 + k]) == m.edges[i].v[k] + 1);
    CHECK(parse_int(e.rows[i][3]) == m.edges[i].marker);
  }
  TetMesh none = m;
  none.faces.clear();
  none.edges.clear();
  CHECK(parse_tetgen(to_string(sharpmesh::write_tetgen_face, none), 5).header ==
        std::vector<long long>{0, 1});
  CHECK(parse_tetgen(to_string(sharpmesh::write_tetgen_edge, none), 4).header ==
        std::vector<long long>{0, 1});
}

TEST_CASE("coordinates round-trip bit-exactly for awkward doubles") {
  TetMesh m;
  const double values[] = {0.1,
                           1.0 / 3.0,
                           -2.0 / 3.0,
                           std::numeric_limits<double>::denorm_min(),
                           std::numeric_limits<double>::min(),
                           std::numeric_limits<double>::max(),
                           -std::numeric_limits<double>::max(),
                           std::nextafter(1.0, 0.0),
                           std::nextafter(1.0, 2.0),
                           1e23,
                           9007199254740993.0,
                           -0.0,
                           123456789.123456789e-300};
  for (double a : values)
    for (double b : values) m.points.emplace_back(a, b, -a);
  const auto f = parse_tetgen(to_string(sharpmesh::write_tetgen_node, m), 4);
  REQUIRE(f.rows.size() == m.points.size());
  for (std::size_t i = 0; i < m.points.size(); ++i)
    for (int k = 0; k < 3; ++k) CHECK(same_bits(parse_double(f.rows[i][1 + k]), m.points[i][k]));
}

TEST_CASE("write_tetgen writes the four files, exactly the stream writers' content, and nothing else") {
  const TetMesh m = cube_mesh();
  TempDir dir("tetgen");
  const auto paths = sharpmesh::write_tetgen(m, dir / "out");
  CHECK(paths == std::vector<std::string>{dir / "out.node", dir / "out.ele", dir / "out.face",
                                          dir / "out.edge"});
  CHECK(entries(dir.path()) == std::vector<std::string>{"out.edge", "out.ele", "out.face", "out.node"});
  CHECK(read_file(dir / "out.node") == to_string(sharpmesh::write_tetgen_node, m));
  CHECK(read_file(dir / "out.ele") == to_string(sharpmesh::write_tetgen_ele, m));
  CHECK(read_file(dir / "out.face") == to_string(sharpmesh::write_tetgen_face, m));
  CHECK(read_file(dir / "out.edge") == to_string(sharpmesh::write_tetgen_edge, m));

  // A mesh without faces and edges still replaces stale .face/.edge files.
  TetMesh none = m;
  none.faces.clear();
  none.edges.clear();
  sharpmesh::write_tetgen(none, dir / "out");
  CHECK(parse_tetgen(read_file(dir / "out.face"), 5).header == std::vector<long long>{0, 1});
  CHECK(parse_tetgen(read_file(dir / "out.edge"), 4).header == std::vector<long long>{0, 1});
  CHECK(entries(dir.path()).size() == 4);
}

TEST_CASE("a malformed mesh is refused with std::invalid_argument before any file is written") {
  TempDir dir("tetgen-bad");
  auto refuse = [&](const TetMesh& m, const std::string& what) {
    CHECK_THROWS_WITH_AS(sharpmesh::write_tetgen(m, dir / "bad"), doctest::Contains(what.c_str()),
                         std::invalid_argument);
    std::ostringstream os;
    CHECK_THROWS_AS(sharpmesh::write_tetgen_node(os, m), std::invalid_argument);
    CHECK(entries(dir.path()).empty());
  };
  TetMesh m = cube_mesh();
  m.tets[2][1] = 9;
  refuse(m, "tet 2 has vertex id 9");
  m = cube_mesh();
  m.tets[0][3] = m.tets[0][0];
  refuse(m, "tet 0 repeats vertex 0");
  m = cube_mesh();
  m.faces[11].v[2] = 100;
  refuse(m, "face 11");
  m = cube_mesh();
  m.edges[3].v[1] = m.edges[3].v[0];
  refuse(m, "edge 3");
  m = cube_mesh();
  m.points[4].y() = std::nan("");
  refuse(m, "point 4 has a non-finite coordinate");
  m = cube_mesh();
  m.points[4].z() = std::numeric_limits<double>::infinity();
  refuse(m, "point 4 has a non-finite coordinate");
  m = cube_mesh();
  m.tet_region.pop_back();
  refuse(m, "tet_region has 5 entries, expected 0 or 6");
  m = cube_mesh();
  m.point_marker.push_back(1);
  refuse(m, "point_marker has 10 entries");
  m = cube_mesh();
  m.point_owner_id.clear();
  refuse(m, "both or neither");
  m = cube_mesh();
  m.point_owner_dim[2] = 4;
  refuse(m, "owner_dim 4");
  m = cube_mesh();
  m.point_kind[1] = static_cast<TetMesh::PointKind>(7);
  refuse(m, "kind 7");
}
