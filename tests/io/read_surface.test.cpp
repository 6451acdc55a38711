#include "sharpmesh/io/read_surface.hpp"

#include "sharpmesh/io/read_input.hpp"
#include "sharpmesh/kernels/predicates.hpp"
#include "sharpmesh/modules/errors.hpp"

#include "tests/test_inputs.hpp"

#include <doctest/doctest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cstring>
#include <map>
#include <set>
#include <string>
#include <vector>

using namespace sharpmesh;
using P = PlcInput::Point;

namespace {

// A third-party surface of the corpus (only in needs:corpus test cases).
std::string real(const std::string& file) { return sharpmesh::test::corpus_path("real/" + file); }

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

ReadOptions merge(bool on) {
  ReadOptions o;
  o.merge_coplanar = on;
  return o;
}

// The InputError of parsing `data` as `name`, checking its line.
std::string error_of(const std::string& data, const std::string& name, int line) {
  try {
    parse_input(data, name, ReadOptions{});
  } catch (const InputError& e) {
    CHECK(e.file() == name);
    CHECK(e.line() == line);
    return e.what();
  }
  FAIL("no InputError for " << name << ":\n" << data);
  return {};
}

void put_u32(std::string& s, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) s += static_cast<char>((v >> (8 * i)) & 0xff);
}
void put_f32(std::string& s, float f) {
  std::uint32_t bits;
  std::memcpy(&bits, &f, 4);
  put_u32(s, bits);
}
std::string binary_stl(const std::string& header,
                       const std::vector<std::array<std::array<float, 3>, 3>>& tris) {
  std::string s = header;
  s.resize(80, ' ');
  put_u32(s, static_cast<std::uint32_t>(tris.size()));
  for (const auto& t : tris) {
    for (int k = 0; k < 3; ++k) put_f32(s, 0);
    for (const auto& v : t) {
      for (float x : v) put_f32(s, x);
    }
    s += std::string(2, '\0');
  }
  return s;
}

// Exact even-odd test of `p` against a planar loop, projected along the loop plane's
// dominant axis; false if p is on the loop.
bool strictly_inside(const PlcInput& in, const std::vector<std::uint32_t>& loop, const P& p3) {
  P normal = P::Zero();  // Newell's normal
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const P& a = in.points[loop[k]];
    const P& b = in.points[loop[(k + 1) % loop.size()]];
    normal += P((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()),
                (a.x() - b.x()) * (a.y() + b.y()));
  }
  int axis = 0;
  for (int k = 1; k < 3; ++k) {
    if (std::abs(normal[k]) > std::abs(normal[axis])) axis = k;
  }
  auto proj = [&](const P& q) {
    return std::array<double, 2>{q[(axis + 1) % 3], q[(axis + 2) % 3]};
  };
  const auto p = proj(p3);
  bool inside = false;
  for (std::size_t k = 0; k < loop.size(); ++k) {
    auto a = proj(in.points[loop[k]]);
    auto b = proj(in.points[loop[(k + 1) % loop.size()]]);
    const int o = to_int(orient2d(a.data(), b.data(), p.data()));
    if (o == 0 && std::min(a[0], b[0]) <= p[0] && p[0] <= std::max(a[0], b[0]) &&
        std::min(a[1], b[1]) <= p[1] && p[1] <= std::max(a[1], b[1])) {
      return false;
    }
    if (a[1] > b[1]) std::swap(a, b);
    // Half-open rule on y; the crossing is right of p iff orient(a, b, p) > 0 with a below b.
    if (a[1] <= p[1] && p[1] < b[1] && to_int(orient2d(a.data(), b.data(), p.data())) > 0) {
      inside = !inside;
    }
  }
  return inside;
}

// Checks that every index is in range and that facets with holes carry one hole point
// per hole loop. Returns the number of polygons.
std::size_t check_well_formed(const PlcInput& in) {
  std::size_t polygons = 0;
  std::vector<bool> used(in.points.size(), false);
  for (const auto& f : in.facets) {
    REQUIRE(!f.polygons.empty());
    for (const auto& poly : f.polygons) {
      CHECK(poly.size() >= 3);
      for (auto v : poly) {
        REQUIRE(v < in.points.size());
        used[v] = true;
      }
    }
    CHECK(f.holes.size() == f.polygons.size() - 1);
    for (std::size_t h = 0; h < f.holes.size() && h + 1 < f.polygons.size(); ++h) {
      CHECK(strictly_inside(in, f.polygons[h + 1], f.holes[h]));
      CHECK(strictly_inside(in, f.polygons[0], f.holes[h]));
    }
    polygons += f.polygons.size();
  }
  CHECK(std::count(used.begin(), used.end(), false) == 0);  // no isolated points
  CHECK(in.point_lines.size() == in.points.size());
  return polygons;
}

// Every loop edge of every facet is used by exactly two facets: the surface stays closed
// and conforming.
void check_closed(const PlcInput& in) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> uses;
  for (const auto& f : in.facets) {
    for (const auto& poly : f.polygons) {
      for (std::size_t k = 0; k < poly.size(); ++k) {
        const auto a = poly[k], b = poly[(k + 1) % poly.size()];
        ++uses[{std::min(a, b), std::max(a, b)}];
      }
    }
  }
  for (const auto& [edge, n] : uses) {
    CAPTURE(edge.first);
    CAPTURE(edge.second);
    CHECK(n == 2);
  }
}

// 12 triangles of the unit cube, some wound inconsistently.
const char* kCubeStl = R"(solid cube
facet normal 0 0 -1
outer loop
vertex 0 0 0
vertex 1 1 0
vertex 1 0 0
endloop
endfacet
facet normal 0 0 -1
outer loop
vertex 0 0 0
vertex 0 1 0
vertex 1 1 0
endloop
endfacet
facet normal 0 0 1
outer loop
vertex 0 0 1
vertex 1 0 1
vertex 1 1 1
endloop
endfacet
facet normal 0 0 1
outer loop
vertex 0 0 1
vertex 0 1 1
vertex 1 1 1
endloop
endfacet
facet normal 0 -1 0
outer loop
vertex 0 0 0
vertex 1 0 0
vertex 1 0 1
endloop
endfacet
facet normal 0 -1 0
outer loop
vertex 0 0 0
vertex 1 0 1
vertex 0 0 1
endloop
endfacet
facet normal 0 1 0
outer loop
vertex 0 1 0
vertex 1 1 1
vertex 1 1 0
endloop
endfacet
facet normal 0 1 0
outer loop
vertex 0 1 0
vertex 1 1 1
vertex 0 1 1
endloop
endfacet
facet normal -1 0 0
outer loop
vertex 0 0 0
vertex 0 0 1
vertex 0 1 1
endloop
endfacet
facet normal -1 0 0
outer loop
vertex 0 0 0
vertex 0 1 1
vertex 0 1 0
endloop
endfacet
facet normal 1 0 0
outer loop
vertex 1 0 0
vertex 1 1 0
vertex 1 1 1
endloop
endfacet
facet normal 1 0 0
outer loop
vertex 1 0 0
vertex 1 0 1
vertex 1 1 1
endloop
endfacet
endsolid cube
)";

SurfaceFormat format_of(const std::string& path) {
  switch (input_format(path)) {
    case InputFormat::off: return SurfaceFormat::off;
    case InputFormat::stl: return SurfaceFormat::stl;
    case InputFormat::obj: return SurfaceFormat::obj;
    case InputFormat::medit: return SurfaceFormat::medit;
    default: FAIL("not a surface: " << path);
  }
  return SurfaceFormat::off;
}

int orient(const P& a, const P& b, const P& c, const P& d) {
  return to_int(orient3d(a.data(), b.data(), c.data(), d.data()));
}

}  // namespace

TEST_CASE("every real surface of the corpus reads with the counts of SOURCES.md"
          * doctest::test_suite("needs:corpus")) {
  struct Case {
    const char* file;
    std::size_t faces;
    std::size_t welded;  // distinct vertices
  };
  for (const Case c : {Case{"schonhardt.off", 8, 6}, Case{"step.off", 16, 10},
                       Case{"fandisk.off", 12946, 6475}, Case{"couplingdown.off", 3714, 1841},
                       Case{"hinge.stl", 1212, 598}, Case{"lever.stl", 774, 377},
                       Case{"520644.stl", 7834, 3919}, Case{"472042.stl", 3632, 1814},
                       Case{"Offset2.obj", 1116, 648}, Case{"c22.mesh", 316, 160}}) {
    CAPTURE(c.file);
    const std::string path = real(c.file);
    SurfaceStats plain;
    const PlcInput in = read_surface(path, format_of(path), merge(false), &plain);
    CHECK(in.source == path);
    CHECK(plain.input_faces == c.faces);
    CHECK(plain.welded_vertices == c.welded);
    // Without merging: one facet per face but the degenerate ones, every vertex used.
    CHECK(in.facets.size() == c.faces - plain.degenerate_faces);
    CHECK(in.points.size() == c.welded);
    CHECK(plain.merged_faces == 0);
    check_well_formed(in);

    // Merged: fewer facets, each planar region one facet; the same as read_input's.
    SurfaceStats merged;
    const PlcInput m = read_surface(path, format_of(path), ReadOptions{}, &merged);
    CHECK(read_input(path).facets.size() == m.facets.size());
    CHECK(merged.welded_vertices == c.welded);
    CHECK(merged.degenerate_faces == plain.degenerate_faces);
    CHECK(m.facets.size() <= in.facets.size());
    CHECK(m.points.size() == c.welded - merged.dropped_vertices);
    check_well_formed(m);
    check_closed(in);
    check_closed(m);
    MESSAGE(std::string(c.file) << ": " << c.faces << " faces, " << plain.degenerate_faces
                   << " degenerate -> " << m.facets.size() << " facets (" << merged.merged_faces
                   << " faces merged, " << merged.holes << " holes, " << merged.unmerged_regions
                   << " regions kept face by face), " << m.points.size() << " of " << c.welded
                   << " vertices kept");
    // Every merged facet is planar: all its vertices on the plane of its outer loop's
    // first three non-collinear vertices.
    for (const auto& f : m.facets) {
      const auto& outer = f.polygons[0];
      const P& a = m.points[outer[0]];
      const P& b = m.points[outer[1]];
      std::size_t k = 2;
      while (k < outer.size() && (m.points[outer[k]] - a).cross(b - a).squaredNorm() == 0) ++k;
      if (k == outer.size() || (f.polygons.size() == 1 && outer.size() == 3)) continue;
      for (const auto& poly : f.polygons) {
        for (auto v : poly) CHECK(orient(a, b, m.points[outer[k]], m.points[v]) == 0);
      }
    }
  }
  // The Schönhardt prism's winding is inconsistent; it must not matter.
  const PlcInput s = read_input(real("schonhardt.off"));
  CHECK(s.facets.size() == 8);
  CHECK(s.points.size() == 6);
}

TEST_CASE("a real binary STL whose header begins with 'solid' is read as binary"
          * doctest::test_suite("needs:corpus")) {
  const PlcInput lever = read_input(real("lever.stl"), merge(false));
  CHECK(lever.points.size() == 377);
  CHECK(lever.facets.size() + 0 <= 774);
}

TEST_CASE("binary STL whose header begins with 'solid' is read as binary") {
  const std::string data = binary_stl("solid trap facet endsolid",
                                      {{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}},
                                       {{{0, 0, 0}, {0, 0, 1}, {1, 0, 0}}}});
  SurfaceStats st;
  const PlcInput in = parse_surface_input(data, "trap.stl", SurfaceFormat::stl, merge(false), &st);
  CHECK(st.input_faces == 2);
  CHECK(st.input_vertices == 6);
  CHECK(in.points.size() == 4);
  CHECK(in.facets.size() == 2);
  CHECK(in.point_lines == std::vector<int>{0, 0, 0, 0});
  CHECK(in.facets[0].polygons[0] == std::vector<std::uint32_t>{0, 1, 2});
  CHECK(in.facets[1].polygons[0] == std::vector<std::uint32_t>{0, 3, 1});
}

TEST_CASE("a unit cube as 12 triangles becomes 6 quadrilateral facets") {
  SurfaceStats st;
  const PlcInput in = parse_surface_input(kCubeStl, "cube.stl", SurfaceFormat::stl, ReadOptions{}, &st);
  CHECK(st.welded_vertices == 8);
  CHECK(st.merged_faces == 12);
  REQUIRE(in.facets.size() == 6);
  CHECK(in.points.size() == 8);
  std::set<std::vector<std::uint32_t>> quads;
  for (const auto& f : in.facets) {
    REQUIRE(f.polygons.size() == 1);
    CHECK(f.holes.empty());
    auto q = f.polygons[0];
    REQUIRE(q.size() == 4);
    // The four corners of one cube face: one coordinate constant.
    int constant = 0;
    for (int k = 0; k < 3; ++k) {
      bool same = true;
      for (auto v : q) same = same && in.points[v][k] == in.points[q[0]][k];
      constant += same;
    }
    CHECK(constant == 1);
    // A quadrilateral, not a bow tie: consecutive corners differ in one coordinate.
    for (std::size_t i = 0; i < 4; ++i) {
      CHECK((in.points[q[i]] - in.points[q[(i + 1) % 4]]).squaredNorm() == 1);
    }
    std::sort(q.begin(), q.end());
    quads.insert(q);
  }
  CHECK(quads.size() == 6);
  CHECK(in.facets[0].line == 2);  // the line of the region's first triangle

  // Without merging: 12 triangle facets.
  const PlcInput tris = parse_surface_input(kCubeStl, "cube.stl", SurfaceFormat::stl, merge(false));
  CHECK(tris.facets.size() == 12);
}

TEST_CASE("a square with a square hole as triangles becomes one facet with a hole point") {
  // Outer square [0,4]^2, inner square [1,3]^2, on the tilted plane z = x/2 + y/4 (exact
  // in binary), as 8 triangles of the annulus in mixed winding.
  auto at = [](double x, double y) { return P(x, y, x / 2 + y / 4); };
  const std::vector<P> corners = {at(0, 0), at(4, 0), at(4, 4), at(0, 4),
                                  at(1, 1), at(3, 1), at(3, 3), at(1, 3)};
  SurfaceMesh mesh;
  mesh.source = "annulus";
  mesh.vertices = corners;
  mesh.faces = {{{0, 1, 5}, 0, 1}, {{0, 5, 4}, 0, 2}, {{1, 2, 6}, 0, 3}, {{1, 6, 5}, 0, 4},
                {{2, 3, 7}, 0, 5}, {{6, 2, 7}, 0, 6}, {{3, 0, 4}, 0, 7}, {{3, 4, 7}, 0, 8}};
  SurfaceStats st;
  const PlcInput in = surface_to_plc(mesh, ReadOptions{}, &st);
  REQUIRE(in.facets.size() == 1);
  const auto& f = in.facets[0];
  REQUIRE(f.polygons.size() == 2);
  CHECK(f.polygons[0].size() == 4);
  CHECK(f.polygons[1].size() == 4);
  std::set<std::uint32_t> outer(f.polygons[0].begin(), f.polygons[0].end());
  std::set<std::uint32_t> inner(f.polygons[1].begin(), f.polygons[1].end());
  CHECK(outer == std::set<std::uint32_t>{0, 1, 2, 3});
  CHECK(inner == std::set<std::uint32_t>{4, 5, 6, 7});
  REQUIRE(f.holes.size() == 1);
  const P h = f.holes[0];
  CHECK(h.x() > 1);
  CHECK(h.x() < 3);
  CHECK(h.y() > 1);
  CHECK(h.y() < 3);
  CHECK(std::abs(h.z() - (h.x() / 2 + h.y() / 4)) < 1e-14);
  CHECK(st.holes == 1);
  CHECK(st.merged_faces == 8);

  // Adding the two triangles that cover the hole closes it: one facet, the outer square.
  mesh.faces.push_back({{4, 5, 6}, 0, 9});
  mesh.faces.push_back({{4, 7, 6}, 0, 10});
  const PlcInput full = surface_to_plc(mesh, ReadOptions{}, &st);
  REQUIRE(full.facets.size() == 1);
  CHECK(full.facets[0].polygons.size() == 1);
  CHECK(full.facets[0].holes.empty());
  CHECK(full.points.size() == 4);  // the inner corners are interior now: dropped
  CHECK(st.dropped_vertices == 4);
}

TEST_CASE("a zero-area sliver is dropped and its vertex spliced into its neighbour") {
  // A tetrahedron a, b, x, y with c, the midpoint of ab, splitting the faces (a, b, y)
  // into (a, c, y), (c, b, y), and the sliver (a, b, c) covering the T-junction at c.
  const P a(0, 0, 0), b(2, 0, 0), c(1, 0, 0), x(1, 2, 0), y(1, 1, 2);
  SurfaceMesh mesh;
  mesh.source = "sliver";
  mesh.vertices = {a, b, c, x, y};
  mesh.faces = {{{0, 3, 1}, 0, 1}, {{0, 1, 2}, 0, 2}, {{0, 2, 4}, 0, 3},
                {{2, 1, 4}, 0, 4}, {{0, 4, 3}, 0, 5}, {{1, 3, 4}, 0, 6}};
  for (bool on : {false, true}) {
    CAPTURE(on);
    SurfaceStats st;
    const PlcInput in = surface_to_plc(mesh, merge(on), &st);
    CHECK(st.degenerate_faces == 1);
    check_closed(in);
    if (!on) {
      REQUIRE(in.facets.size() == 5);
      // (a, x, b) now runs through c.
      const auto& f1 = in.facets[0].polygons[0];
      CHECK(f1.size() == 4);
      CHECK(std::count(f1.begin(), f1.end(), 2u) == 1);
      CHECK(in.points.size() == 5);
    } else {
      // (a, c, y) and (c, b, y) are coplanar: one facet (a, c, b, y) or (a, b, y).
      CHECK(in.facets.size() == 4);
    }
  }
  // Collapsed faces (fewer than 3 distinct vertices after welding) are dropped too.
  mesh.vertices.push_back(a);
  mesh.faces.push_back({{0, 5, 1}, 0, 7});
  SurfaceStats st;
  surface_to_plc(mesh, ReadOptions{}, &st);
  CHECK(st.degenerate_faces == 2);
  CHECK(st.welded_vertices == 5);
}

TEST_CASE("coplanar triangles folded onto one side of their edge are not merged") {
  SurfaceMesh mesh;
  mesh.source = "fold";
  mesh.vertices = {P(0, 0, 0), P(1, 0, 0), P(0, 1, 0), P(1, 1, 0)};
  // (0,1,2) and (0,1,3): both on the same side of edge 01.
  mesh.faces = {{{0, 1, 2}, 0, 1}, {{1, 0, 3}, 0, 2}};
  CHECK(surface_to_plc(mesh, ReadOptions{}).facets.size() == 2);
  // Different markers never merge either.
  mesh.faces = {{{0, 1, 2}, 1, 1}, {{2, 1, 3}, 2, 2}};
  CHECK(surface_to_plc(mesh, ReadOptions{}).facets.size() == 2);
  mesh.faces = {{{0, 1, 2}, 1, 1}, {{2, 1, 3}, 1, 2}};
  const PlcInput one = surface_to_plc(mesh, ReadOptions{});
  REQUIRE(one.facets.size() == 1);
  CHECK(one.facets[0].marker == 1);
  CHECK(one.facets[0].polygons[0].size() == 4);
}

TEST_CASE("a region touching itself at a vertex is kept face by face") {
  // Unit cells of the plane z = 0: A = [1,2]x[1,2] and B = [2,3]x[2,3] touch at (2, 2)
  // and are joined around through five more cells, so the region is edge-connected but
  // its boundary passes (2, 2) twice.
  SurfaceMesh mesh;
  mesh.source = "pinch";
  auto vertex = [&](double x, double y) {
    mesh.vertices.push_back(P(x, y, 0));
    return static_cast<std::uint32_t>(mesh.vertices.size() - 1);
  };
  const int cells[7][2] = {{1, 1}, {1, 0}, {2, 0}, {3, 0}, {3, 1}, {3, 2}, {2, 2}};
  for (const auto& c : cells) {
    const auto v00 = vertex(c[0], c[1]), v10 = vertex(c[0] + 1, c[1]);
    const auto v11 = vertex(c[0] + 1, c[1] + 1), v01 = vertex(c[0], c[1] + 1);
    mesh.faces.push_back({{v00, v10, v11}, 0, 0});
    mesh.faces.push_back({{v00, v11, v01}, 0, 0});
  }
  SurfaceStats st;
  const PlcInput in = surface_to_plc(mesh, ReadOptions{}, &st);
  CHECK(st.welded_vertices == 15);
  CHECK(st.unmerged_regions == 1);
  CHECK(in.facets.size() == 14);
  // Without the pinch (drop cell B) the six cells merge into one facet.
  mesh.faces.resize(12);
  const PlcInput six = surface_to_plc(mesh, ReadOptions{}, &st);
  CHECK(st.unmerged_regions == 0);
  REQUIRE(six.facets.size() == 1);
  CHECK(six.facets[0].polygons.size() == 1);
}

TEST_CASE("OFF variants: header with counts, comments, colours, polygons") {
  const std::string off = "OFF 5 2 0  # counts on the header line\n"
                          "# a comment line\n"
                          "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 0.5 1\n"
                          "4 0 1 2 3  255 0 0\n"
                          "3 0 1\n 4   # wrapped\n";
  const PlcInput in = parse_input(off, "v.off", merge(false));
  CHECK(in.points.size() == 5);
  REQUIRE(in.facets.size() == 2);
  CHECK(in.facets[0].polygons[0] == std::vector<std::uint32_t>{0, 1, 2, 3});
  CHECK(in.facets[0].line == 8);
  CHECK(in.facets[1].polygons[0] == std::vector<std::uint32_t>{0, 1, 4});
  CHECK(in.point_lines == std::vector<int>{3, 4, 5, 6, 7});
  const std::string coff = "COFF\n3 1 0\n0 0 0 1 1 1 1\n1 0 0 1 1 1 1\n0 1 0 1 1 1 1\n3 0 1 2\n";
  CHECK(parse_input(coff, "c.off", ReadOptions{}).facets.size() == 1);
  const std::string headerless = "3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  CHECK(parse_input(headerless, "h.off", ReadOptions{}).facets.size() == 1);
}

TEST_CASE("OBJ: v/vt/vn references, negative indices, ignored statements") {
  const std::string obj = "# comment\nmtllib x.mtl\no thing\n"
                          "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0 1.0\n"
                          "vt 0 0\nvn 0 0 1\ns off\ng group\nusemtl m\n"
                          "f 1/1/1 2/1/1 3/1/1\n"
                          "f -4//1 -2//1 -1//1\n"
                          "l 1 2\n";
  SurfaceStats st;
  const PlcInput in = parse_surface_input(obj, "t.obj", SurfaceFormat::obj, merge(false), &st);
  CHECK(st.input_faces == 2);
  REQUIRE(in.facets.size() == 2);
  CHECK(in.facets[0].polygons[0] == std::vector<std::uint32_t>{0, 1, 2});
  CHECK(in.facets[1].polygons[0] == std::vector<std::uint32_t>{0, 2, 3});
  CHECK(in.facets[1].line == 14);
  // Merged: the unit square.
  const PlcInput sq = parse_input(obj, "t.obj", ReadOptions{});
  REQUIRE(sq.facets.size() == 1);
  CHECK(sq.facets[0].polygons[0].size() == 4);
}

TEST_CASE("Medit .mesh: Triangles and Quadrilaterals with references; other sections skipped") {
  const std::string mesh = "MeshVersionFormatted 2\nDimension\n3\n"
                           "Vertices\n5\n0 0 0 1\n1 0 0 1\n1 1 0 1\n0 1 0 1\n0 0 1 0\n"
                           "Edges\n1\n1 2 7\n"
                           "Quadrilaterals\n1\n1 2 3 4 3\n"
                           "Triangles\n1\n1 2 5 4\n"
                           "Corners\n2\n1 2\nEnd\n";
  const PlcInput in = parse_input(mesh, "t.mesh", ReadOptions{});
  REQUIRE(in.facets.size() == 2);
  CHECK(in.facets[0].marker == 3);
  CHECK(in.facets[0].polygons[0] == std::vector<std::uint32_t>{0, 1, 2, 3});
  CHECK(in.facets[1].marker == 4);
  CHECK(in.facets[1].line == 19);
}

TEST_CASE("Medit .mesh: c22.mesh's surface references 1..7 become facet markers"
          * doctest::test_suite("needs:corpus")) {
  std::set<int> markers;
  for (const auto& f : read_input(real("c22.mesh")).facets) markers.insert(f.marker);
  CHECK(markers == std::set<int>{1, 2, 3, 4, 5, 6, 7});
}

TEST_CASE("vertices weld exactly: -0 and +0 are one vertex, nearby ones are not") {
  const std::string off = "OFF\n6 2 0\n0 0 0\n1 0 0\n0 1 0\n-0 -0.0 0\n1 0 1e-300\n0 1 0\n"
                          "3 0 1 2\n3 3 4 5\n";
  SurfaceStats st;
  const PlcInput in = parse_surface_input(off, "w.off", SurfaceFormat::off, merge(false), &st);
  CHECK(st.welded_vertices == 4);
  CHECK(in.points.size() == 4);
  REQUIRE(in.facets.size() == 2);
  CHECK(in.facets[1].polygons[0] == std::vector<std::uint32_t>{0, 3, 2});
}

TEST_CASE("every malformed surface file is an InputError with the file and the line") {
  SUBCASE("OFF") {
    CHECK(contains(error_of("", "e.off", 0), "end of file"));
    CHECK(contains(error_of("OFF\n", "e.off", 1), "counts"));
    CHECK(contains(error_of("OFF\n3 1 0\n0 0 0\n1 0 0\n", "e.off", 4), "end of file"));
    CHECK(contains(error_of("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1\n3 0 1 2\n", "e.off", 5),
                   "vertex coordinate"));
    CHECK(contains(error_of("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1\n", "e.off", 6), "end of file"));
    CHECK(contains(error_of("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "e.off", 6),
                   "out of range [0, 2]"));
    CHECK(contains(error_of("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", "e.off", 6),
                   "out of range"));
    CHECK(contains(error_of("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n", "e.off", 6),
                   "at least 3 vertices"));
    CHECK(contains(error_of("OFF\n3 1 0\n0 0 0\n1 nan 0\n0 1 0\n3 0 1 2\n", "e.off", 4), "'nan'"));
    CHECK(contains(error_of("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 inf\n3 0 1 2\n", "e.off", 5), "'inf'"));
    CHECK(contains(error_of("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0x\n3 0 1 2\n", "e.off", 5), "'0x'"));
    CHECK(contains(error_of("OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "e.off", 6), "face 1 of 2"));
    CHECK(contains(error_of("OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n", "e.off", 7),
                   "unexpected content"));
    CHECK(contains(error_of("OFF\n-3 1 0\n", "e.off", 2), "between 0 and"));
    CHECK(contains(error_of("OFF BINARY\n", "e.off", 1), "binary OFF"));
    CHECK(contains(error_of("4OFF\n", "e.off", 1), "3D"));
    CHECK(contains(error_of("PLY\n", "e.off", 1), "OFF header"));
    CHECK(contains(error_of("OFF\n2000000000 1 0\n0 0 0\n", "e.off", 3), "end of file"));
  }
  SUBCASE("STL") {
    const std::string ascii = kCubeStl;
    CHECK(contains(error_of(ascii.substr(0, 62), "e.stl", 5), "end of file"));
    CHECK(contains(error_of(ascii.substr(0, ascii.find("endsolid")), "e.stl", 85), "endsolid"));
    std::string bad = ascii;
    bad.replace(bad.find("vertex 1 1 0"), 12, "vertex 1 x 0");
    CHECK(contains(error_of(bad, "e.stl", 5), "'x'"));
    bad = ascii;
    bad.replace(bad.find("outer loop"), 10, "outer lop");
    CHECK(contains(error_of(bad, "e.stl", 3), "'loop'"));
    bad = ascii;
    bad.replace(bad.find("vertex 1 0 0\nendloop"), 12, "endloop\nendloop");  // 2 vertices
    CHECK(contains(error_of(bad, "e.stl", 6), "at least 3"));
    bad = ascii;
    bad.replace(bad.find("vertex 1 1 0"), 12, "vertex 1 inf 0");
    CHECK(contains(error_of(bad, "e.stl", 5), "'inf'"));

    const std::string bin = binary_stl("solid trap", {{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}}});
    CHECK(contains(error_of(bin.substr(0, bin.size() - 1), "e.stl", 0), "does not match"));
    CHECK(contains(error_of(bin + "x", "e.stl", 0), "does not match"));
    CHECK(contains(error_of(bin.substr(0, 50), "e.stl", 0), "not an STL"));
    std::string nan_bin = binary_stl("x", {{{{0, 0, 0}, {1, 0, 0}, {0, NAN, 0}}}});
    CHECK(contains(error_of(nan_bin, "e.stl", 0), "NaN"));
    std::string inf_bin = binary_stl("x", {{{{0, 0, 0}, {1, 0, 0}, {0, INFINITY, 0}}}});
    CHECK(contains(error_of(inf_bin, "e.stl", 0), "infinite"));
    // A count that promises more facets than the file holds.
    std::string big = bin;
    big[80] = '\xff';
    big[83] = '\x7f';
    CHECK(contains(error_of(big, "e.stl", 0), "does not match"));
  }
  SUBCASE("OBJ") {
    CHECK(contains(error_of("v 0 0 0\nv 1 0 0\nf 1 2 3\n", "e.obj", 3), "out of range [1, 2]"));
    CHECK(contains(error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "e.obj", 4), "index 0"));
    CHECK(contains(error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 1 2\n", "e.obj", 4), "before the first"));
    CHECK(contains(error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "e.obj", 4), "at least 3"));
    CHECK(contains(error_of("v 0 0\n", "e.obj", 1), "vertex coordinate"));
    CHECK(contains(error_of("v 0 0 nan\n", "e.obj", 1), "'nan'"));
    CHECK(contains(error_of("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x/1\n", "e.obj", 4), "'x'"));
  }
  SUBCASE("Medit") {
    CHECK(contains(error_of("MeshVersionFormatted 1\nDimension 2\n", "e.mesh", 2), "dimension"));
    CHECK(contains(error_of("MeshVersionFormatted 1\nDimension 3\nVertices\n2\n0 0 0 1\n", "e.mesh", 5),
                   "end of file"));
    CHECK(contains(error_of("Dimension 3\nVertices\n3\n0 0 0 1\n1 0 0 1\n0 1 0 1\nTriangles\n1\n"
                            "1 2 4 0\nEnd\n",
                            "e.mesh", 9),
                   "out of range [1, 3]"));
    CHECK(contains(error_of("Dimension 3\nTriangles\n0\nEnd\n", "e.mesh", 4), "no Vertices"));
    CHECK(contains(error_of("Dimension 3\nVertices\n1\n0 0 nan 1\n", "e.mesh", 4), "'nan'"));
    CHECK(contains(error_of("Dimension 3\nVertices\n1\n0 0 0 1\nEdges\n1\n1 x 0\n", "e.mesh", 7),
                   "'x'"));
    CHECK(contains(error_of("Dimension 3\n42\n", "e.mesh", 2), "keyword"));
  }
  SUBCASE("missing file and unknown extension") {
    try {
      read_input("/nonexistent/x.stl");
      FAIL("expected InputError");
    } catch (const InputError& e) {
      CHECK(e.file() == "/nonexistent/x.stl");
      CHECK(contains(e.what(), "cannot open"));
    }
    CHECK_THROWS_AS(read_input("/nonexistent/x.ply"), InputError);
    CHECK(contains(error_of("", "x.ply", 0), "unknown input format"));
  }
}
