// The independent mesh checker (io/mesh_check.hpp): valid meshes pass (a Freudenthal-Kuhn
// grid, TetGen's own output), and every deliberate corruption is caught by the check it
// breaks - swapped coordinates, dropped tets, a 2-3 flip that breaks Delaunay, a Steiner
// point moved off its face, a missing vertex, a broken segment chain. Domain meshes (an
// L-shaped prism, a cube with a cubic hole) pass as domains, and their corruptions (a tet
// removed, duplicated, reflected, kept outside; a vertex inside a sphere across the
// notch; a hole filled or left without its hole point) are caught; the exact tests and
// the grid the domain checks use are tested on their own.
#include "sharpmesh/io/mesh_check.hpp"

#include "sharpmesh/io/detail/mesh_check_geometry.hpp"
#include "sharpmesh/io/read_input.hpp"
#include "sharpmesh/io/read_tetgen_mesh.hpp"
#include "sharpmesh/modules/plc.hpp"
#include "tests/io/check_fixture.hpp"

#include <Eigen/Geometry>
#include "tests/test_inputs.hpp"

#include <doctest/doctest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

using namespace sharpmesh;
using check_test::centroid;
using check_test::grid_id;
using check_test::keep_tets;
using check_test::kuhn_grid;
using check_test::kuhn_lshape;
using check_test::kuhn_nested_hole;

namespace {

// The cube [0, size]^3 as a PlcInput: 8 corners, 6 square facets.
PlcInput cube_input(double size) {
  PlcInput in;
  in.source = "cube";
  for (int v = 0; v < 8; ++v) in.points.emplace_back(size * (v & 1), size * ((v >> 1) & 1), size * ((v >> 2) & 1));
  const std::vector<std::vector<std::uint32_t>> quads = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                                         {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    PlcInput::Facet f;
    f.polygons.push_back(q);
    in.facets.push_back(f);
  }
  return in;
}

Plc build(const PlcInput& in) {
  Plc::Options o;
  o.add_box = false;
  return Plc::build(in, o);
}

// The cube [0,4]^3 with the square [1,3]^2 x {2} inside (face 6), meshed by kuhn_grid(4):
// its edges are chains of 2 grid edges, its centre (2,2,2) a Steiner point on it.
constexpr int kN = 4;
Plc cube_with_square() {
  PlcInput in = cube_input(kN);
  const std::uint32_t b = static_cast<std::uint32_t>(in.points.size());
  in.points.emplace_back(1, 1, 2);
  in.points.emplace_back(3, 1, 2);
  in.points.emplace_back(3, 3, 2);
  in.points.emplace_back(1, 3, 2);
  PlcInput::Facet f;
  f.polygons.push_back({b, b + 1, b + 2, b + 3});
  in.facets.push_back(f);
  return build(in);
}

Plc cube_with_segment(std::array<double, 3> a, std::array<double, 3> b) {
  PlcInput in = cube_input(2);
  const auto index = [&](std::array<double, 3> p) {
    for (std::uint32_t i = 0; i < in.points.size(); ++i)
      if (in.points[i] == Eigen::Vector3d(p[0], p[1], p[2])) return i;
    in.points.emplace_back(p[0], p[1], p[2]);
    return static_cast<std::uint32_t>(in.points.size() - 1);
  };
  PlcInput::Segment s;
  s.a = index(a);
  s.b = index(b);
  in.segments.push_back(s);
  return build(in);
}

bool has_example(const CheckCount& c, std::vector<std::int64_t> ids) {
  return std::find(c.first.begin(), c.first.end(), ids) != c.first.end();
}

}  // namespace

TEST_CASE("a Kuhn grid conforming to a cube with an inner square passes (a)-(c)") {
  const TetMesh m = kuhn_grid(kN);
  const Plc plc = cube_with_square();
  const CheckReport r = check_mesh(plc, m);
  INFO(summary(r));
  CHECK(r.valid());
  CHECK(r.triangulation.passed);
  CHECK(r.delaunay.passed);
  CHECK(r.conformity.passed);
  CHECK(r.num_vertices == 125);
  CHECK(r.num_tets == 384);
  CHECK(r.num_boundary_triangles == 192);
  CHECK(r.triangulation.cover_count == 1);
  CHECK(r.triangulation.tet_components == 1);
  CHECK(r.triangulation.boundary_components == 1);
  CHECK(r.triangulation.volume == doctest::Approx(64));
  CHECK(r.triangulation.hull_volume == doctest::Approx(64));
  CHECK(r.delaunay.violations.count == 0);
  CHECK(r.delaunay.cospherical.count > 0);  // every cell's corners are cospherical
  CHECK(r.conformity.segment_edges == 12 * 4 + 4 * 2);
  CHECK(r.conformity.face_triangles == 6 * 32 + 8);
  CHECK(r.conformity.max_face_area_deviation < 1e-15);
  // Quality of Kuhn tets: radius-edge sqrt(3)/2, dihedral angles 45, 60 and 90 degrees.
  CHECK(r.quality.worst_ratio == doctest::Approx(std::sqrt(3.0) / 2));
  CHECK(r.quality.above_kappa.count == 0);
  CHECK(r.quality.min_dihedral == doctest::Approx(45));
  CHECK(r.quality.max_dihedral == doctest::Approx(90));
  std::uint64_t angles = 0;
  for (auto n : r.quality.dihedral_histogram) angles += n;
  CHECK(angles == 6 * 384);
  CHECK(r.quality.dihedral_histogram[9] > 0);    // [45, 50)
  CHECK(r.quality.dihedral_histogram[18] > 0);   // [90, 95)
  CHECK(r.quality.ratio_histogram[2] == 384);    // [0.8, 0.9)
  CheckOptions low;
  low.kappa = 0.5;
  CHECK(check_mesh(plc, m, low).quality.above_kappa.count == 384);
}

TEST_CASE("(a) swapped coordinates of two vertices: inverted tets") {
  TetMesh m = kuhn_grid(kN);
  std::swap(m.points[grid_id(kN, 2, 2, 2)], m.points[grid_id(kN, 0, 0, 0)]);
  const CheckReport r = check_mesh(cube_with_square(), m);
  INFO(summary(r));
  CHECK_FALSE(r.valid());
  CHECK_FALSE(r.triangulation.passed);
  CHECK(r.triangulation.inverted_tets.count > 0);
}

TEST_CASE("(a) a dropped tet: inside, a cavity (two boundary components); at a corner, a dent") {
  const Plc plc = cube_with_square();
  {
    // The middle cell of a 3x3x3 grid has no boundary vertex.
    TetMesh g = kuhn_grid(3);
    const auto inner = std::find_if(g.tets.begin(), g.tets.end(), [&](const auto& t) {
      return std::all_of(t.begin(), t.end(), [&](auto v) {
        return g.points[v].minCoeff() > 0 && g.points[v].maxCoeff() < 3;
      });
    });
    REQUIRE(inner != g.tets.end());
    g.tets.erase(inner);
    PlcInput in = cube_input(3);
    const CheckReport r = check_mesh(build(in), g);
    INFO(summary(r));
    CHECK_FALSE(r.triangulation.passed);
    CHECK(r.triangulation.boundary_components == 2);
    CHECK(r.conformity.passed);  // the cube's faces are still covered
  }
  {
    TetMesh m = kuhn_grid(kN);
    m.tets.erase(m.tets.begin());  // at the corner (0,0,0), with a triangle on z = 0
    const CheckReport r = check_mesh(plc, m);
    INFO(summary(r));
    CHECK_FALSE(r.triangulation.passed);
    CHECK(r.triangulation.reflex_boundary_edges.count + r.triangulation.nonconvex_boundary_vertices.count > 0);
    CHECK_FALSE(r.conformity.passed);  // a hole in a face of the cube
    CHECK(r.conformity.uncovered_faces.count >= 1);
  }
}

TEST_CASE("(a) overlaps, non-convex domains, unused and duplicate vertices, no tets") {
  const Plc plc = cube_with_square();
  {
    TetMesh m = kuhn_grid(kN);
    m.tets.push_back(m.tets[5]);  // the same tet twice
    const CheckReport r = check_mesh(plc, m);
    CHECK_FALSE(r.triangulation.passed);
    // The copy's triangles: in three tets (inner) or two on the same side (boundary).
    CHECK(r.triangulation.same_side_triangles.count + r.triangulation.overshared_triangles.count == 4);
    CHECK(r.triangulation.same_side_triangles.count >= 1);
  }
  {
    TetMesh m = kuhn_grid(kN);  // non-convex: drop the octant [2,4]^3
    std::erase_if(m.tets, [&](const auto& t) {
      return std::all_of(t.begin(), t.end(), [&](auto v) { return m.points[v].minCoeff() >= 2; });
    });
    CHECK(m.tets.size() == 384 - 48);
    const CheckReport r = check_mesh(plc, m);
    CHECK_FALSE(r.triangulation.passed);
    CHECK(r.triangulation.reflex_boundary_edges.count > 0);
    CHECK(r.triangulation.cover_count == 1);
  }
  {
    TetMesh m = kuhn_grid(kN);
    m.points.emplace_back(0.5, 0.5, 0.5);  // in no tet
    m.points.push_back(m.points[3]);       // a copy of vertex 3, in no tet
    CheckOptions o;
    o.id_base = 1;
    const CheckReport r = check_mesh(plc, m, o);
    CHECK_FALSE(r.triangulation.passed);
    CHECK(r.triangulation.unused_vertices.count == 2);
    CHECK(has_example(r.triangulation.unused_vertices, {126}));  // ids as in the files
    CHECK(r.triangulation.duplicate_vertices.count == 1);
    CHECK(has_example(r.triangulation.duplicate_vertices, {4, 127}));
  }
  {
    TetMesh m = kuhn_grid(kN);
    m.tets.clear();
    const CheckReport r = check_mesh(plc, m);
    CHECK_FALSE(r.triangulation.passed);
    CHECK_FALSE(r.conformity.passed);
  }
}

TEST_CASE("(b) a 2-3 flip of a Delaunay bipyramid breaks Delaunay, not the triangulation") {
  TetMesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.3, 1}, {0.3, 0.3, -1}};
  // a b c d e = 0 1 2 3 4. Two tets (Delaunay: e is outside the sphere of abcd).
  m.tets = {{0, 1, 2, 3}, {0, 2, 1, 4}};
  PlcInput in;
  in.source = "points";
  in.points = {m.points.begin(), m.points.end()};
  const Plc plc = build(in);
  CheckReport r = check_mesh(plc, m);
  INFO(summary(r));
  CHECK(r.valid());
  CHECK(r.delaunay.cospherical.count == 0);
  // Three tets around the edge de.
  m.tets = {{3, 4, 0, 1}, {3, 4, 1, 2}, {3, 4, 2, 0}};
  for (auto& t : m.tets)
    if ((m.points[t[1]] - m.points[t[0]]).dot((m.points[t[2]] - m.points[t[0]]).cross(m.points[t[3]] - m.points[t[0]])) < 0)
      std::swap(t[2], t[3]);
  r = check_mesh(plc, m);
  INFO(summary(r));
  CHECK(r.triangulation.passed);
  CHECK(r.conformity.passed);
  CHECK_FALSE(r.delaunay.passed);
  CHECK(r.delaunay.violations.count == 3);
  CHECK_FALSE(r.valid());
}

TEST_CASE("(c) a Steiner point moved off its face: within the tolerance passes, beyond fails") {
  const Plc plc = cube_with_square();
  const std::uint32_t centre = grid_id(kN, 2, 2, 2);  // a Steiner point of the inner square
  const double tol = check_mesh(plc, kuhn_grid(kN)).tolerance;
  CHECK(tol == doctest::Approx(1e-12 * std::sqrt(48.0)));
  {
    TetMesh m = kuhn_grid(kN);
    m.points[centre].z() += 1e-14;  // rounding-sized: still on the face
    const CheckReport r = check_mesh(plc, m);
    INFO(summary(r));
    CHECK(r.triangulation.passed);
    CHECK(r.conformity.passed);
  }
  {
    TetMesh m = kuhn_grid(kN);
    m.points[centre].z() += 1e-9;
    const CheckReport r = check_mesh(plc, m);
    INFO(summary(r));
    CHECK(r.triangulation.passed);
    CHECK_FALSE(r.conformity.passed);
    CHECK(r.conformity.uncovered_faces.count == 1);
    CHECK(r.conformity.uncovered_faces.first[0][0] == 6);
    CHECK(r.conformity.crossing_edges.count > 0);
    for (const auto& x : r.conformity.crossing_edges.first) {
      CHECK(x[2] == 6);
      CHECK((x[0] == centre || x[1] == centre));
    }
    CHECK(r.conformity.broken_segments.count == 0);
  }
  {
    TetMesh m = kuhn_grid(kN);
    m.points[grid_id(kN, 2, 1, 2)].x() += 1e-9;  // along its segment: still on it
    m.points[grid_id(kN, 3, 2, 2)].z() += 1e-9;  // off its segment (and the face)
    const CheckReport r = check_mesh(plc, m);
    INFO(summary(r));
    CHECK(r.triangulation.passed);
    CHECK(r.conformity.broken_segments.count >= 1);
  }
}

TEST_CASE("(c) a tet lying flat in a face (a sliver of rounding height) is caught") {
  // A bipyramid over the triangle abc (an inner face), with the sliver abcd on it: d is a
  // Steiner point just above the face, inside the triangle.
  PlcInput in;
  in.source = "bipyramid";
  in.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0.6, 0.4, 1}, {0.6, 0.4, -1}};  // a b c t s
  for (const std::vector<std::uint32_t>& f : std::vector<std::vector<std::uint32_t>>{
           {0, 1, 3}, {1, 2, 3}, {2, 0, 3}, {0, 1, 4}, {1, 2, 4}, {2, 0, 4}, {0, 1, 2}}) {
    PlcInput::Facet facet;
    facet.polygons.push_back(f);
    in.facets.push_back(facet);
  }
  const Plc plc = build(in);
  for (const double height : {1e-15, 1e-3}) {
    CAPTURE(height);
    TetMesh m;
    m.points = {in.points.begin(), in.points.end()};
    m.points.emplace_back(0.7, 0.3, height);  // d = 5
    m.tets = {{0, 2, 1, 4}, {0, 1, 2, 5}, {0, 1, 5, 3}, {1, 2, 5, 3}, {2, 0, 5, 3}};
    const CheckReport r = check_mesh(plc, m);
    INFO(summary(r));
    CHECK(r.triangulation.passed);
    if (height < 1e-12) {  // d counts as on the face: the sliver's two sides both lie on it
      CHECK(r.conformity.flat_tets_on_faces.count == 1);
      CHECK(has_example(r.conformity.flat_tets_on_faces, {1, 6}));
      CHECK(r.conformity.uncovered_faces.count == 1);
    } else {  // d is off the face: abc alone covers it
      CHECK(r.conformity.passed);
    }
  }
}

TEST_CASE("(c) a missing input vertex, a broken segment chain, listed faces and edges") {
  {
    PlcInput in = cube_input(2);
    in.points.emplace_back(0.5, 0.5, 0.5);  // an isolated input point the mesh lacks
    const CheckReport r = check_mesh(build(in), kuhn_grid(2));
    CHECK(r.triangulation.passed);
    CHECK_FALSE(r.conformity.passed);
    CHECK(r.conformity.missing_vertices.count == 1);
    CHECK(has_example(r.conformity.missing_vertices, {8}));
  }
  {
    // The main diagonal is a chain of two Kuhn edges through the centre; the
    // anti-diagonal crosses the centre too but along no edge.
    const CheckReport ok = check_mesh(cube_with_segment({0, 0, 0}, {2, 2, 2}), kuhn_grid(2));
    INFO(summary(ok));
    CHECK(ok.conformity.passed);
    CHECK(ok.conformity.segment_edges == 12 * 2 + 2);
    const CheckReport bad = check_mesh(cube_with_segment({0, 2, 0}, {2, 0, 2}), kuhn_grid(2));
    CHECK_FALSE(bad.conformity.passed);
    CHECK(bad.conformity.broken_segments.count == 1);
    CHECK(bad.conformity.broken_segments.first[0][1] == grid_id(2, 0, 2, 0));
  }
  {
    TetMesh m = kuhn_grid(kN);
    m.faces.push_back({{0, 1, 5}, 0});  // not a triangle of the Kuhn grid (0-6 is the diagonal)
    m.faces.push_back({{0, 1, 6}, 0});
    m.edges.push_back({{0, 1}, 0});
    m.edges.push_back({{0, 124}, 0});
    const CheckReport r = check_mesh(cube_with_square(), m);
    CHECK(r.conformity.unlisted_faces.count == 1);
    CHECK(r.conformity.unlisted_edges.count == 1);
    CHECK_FALSE(r.valid());
  }
}

TEST_CASE("random corruptions of a valid mesh are never reported valid, and never crash") {
  std::mt19937 rng(2008);  // raw mt19937 output is the same on every platform
  const auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng() % n); };
  const Plc plc = cube_with_square();
  const TetMesh base = kuhn_grid(kN);
  for (int i = 0; i < 200; ++i) {
    TetMesh m = base;
    auto& t = m.tets[pick(m.tets.size())];
    switch (i % 4) {
      case 0:  // two vertices of a tet exchanged: it is inverted
      {
        const std::size_t k = pick(4);
        std::swap(t[k], t[(k + 1 + pick(3)) % 4]);
      }
        break;
      case 1: {  // a vertex of a tet replaced by another vertex
        std::uint32_t w = 0;
        do w = static_cast<std::uint32_t>(pick(m.points.size()));
        while (std::count(t.begin(), t.end(), w));
        t[pick(4)] = w;
        break;
      }
      case 2: {  // a vertex on the boundary or the inner square moved off its plane
        std::uint32_t v = 0;
        for (;;) {
          v = static_cast<std::uint32_t>(pick(m.points.size()));
          const auto& p = m.points[v];
          const bool on_square = p.z() == 2 && p.x() >= 1 && p.x() <= 3 && p.y() >= 1 && p.y() <= 3;
          if (on_square || p.minCoeff() == 0 || p.maxCoeff() == kN) break;
        }
        auto& p = m.points[v];
        const int axis = p.z() == 2 && p.x() > 0 && p.x() < kN && p.y() > 0 && p.y() < kN ? 2
                         : p.x() == 0 || p.x() == kN ? 0
                         : p.y() == 0 || p.y() == kN ? 1
                                                     : 2;
        p[axis] += (rng() % 2 ? 0.3 : -0.3);
        p[(axis + 1) % 3] += 0.1 * (static_cast<double>(rng() % 1000) / 1000 - 0.5);
        break;
      }
      default: {  // the coordinates of two vertices exchanged
        const std::size_t a = pick(m.points.size());
        std::size_t b = pick(m.points.size() - 1);
        if (b >= a) ++b;
        std::swap(m.points[a], m.points[b]);
      }
    }
    CAPTURE(i);
    CheckReport r;
    CHECK_NOTHROW(r = check_mesh(plc, m));
    CHECK_FALSE(r.valid());
  }
}

TEST_CASE("to_json: one line, every section, ids and counts") {
  TetMesh m = kuhn_grid(kN);
  m.tets.push_back(m.tets[0]);
  CheckOptions o;
  o.id_base = 1;
  const CheckReport r = check_mesh(cube_with_square(), m, o);
  const std::string j = to_json(r);
  CHECK(j.find('\n') == std::string::npos);
  CHECK(j.rfind("{\"valid\":false,\"counts\":{\"vertices\":125,\"tets\":385,", 0) == 0);
  CHECK(j.back() == '}');
  for (const char* key : {"\"triangulation\":{\"passed\":false", "\"delaunay\":{\"passed\":",
                          "\"conformity\":{\"passed\":", "\"quality\":{\"kappa\":2",
                          "\"inverted_tets\":{\"count\":0,\"first\":[]}", "\"dihedral_histogram\":[",
                          "\"ratio_bin_edges\":[0,0.7,0.8,"})
    CHECK_MESSAGE(j.find(key) != std::string::npos, key);
  // Balanced brackets outside strings.
  int depth = 0;
  bool in_string = false;
  for (char ch : j) {
    if (ch == '"') in_string = !in_string;
    if (in_string) continue;
    if (ch == '{' || ch == '[') ++depth;
    if (ch == '}' || ch == ']') --depth;
    CHECK(depth >= 0);
  }
  CHECK(depth == 0);
  CHECK(summary(r).find("result: INVALID") != std::string::npos);
}

TEST_CASE("options out of range are refused") {
  CheckOptions o;
  o.kappa = 0;
  CHECK_THROWS_AS(check_mesh(cube_with_square(), kuhn_grid(kN), o), std::invalid_argument);
  TetMesh m = kuhn_grid(kN);
  m.tets[0][0] = 999;
  CHECK_THROWS_AS(check_mesh(cube_with_square(), m), std::invalid_argument);
}

namespace {

// Runs `tetgen SWITCHES` on generated input `name` in a scratch directory and reads the
// result.
void run_tetgen(const std::string& name, const std::string& switches, TetgenMesh& out, Plc& plc) {
  const std::string input = name + ".poly";
  const auto dir = std::filesystem::temp_directory_path() /
                   ("sharpmesh-mesh-check-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string file = sharpmesh::test::input_file(name);
  std::filesystem::copy_file(file, dir / input, std::filesystem::copy_options::overwrite_existing);
  const std::string cmd = "cd '" + dir.string() + "' && tetgen " + switches + " " + input + " >/dev/null 2>&1";
  REQUIRE(std::system(cmd.c_str()) == 0);
  const std::string stem = input.substr(0, input.rfind('.'));
  out = read_tetgen_mesh((dir / (stem + ".1")).string());
  plc = build(read_input(file));
  std::filesystem::remove_all(dir);
}

}  // namespace

TEST_CASE("TetGen's own output (tetgen -pq, -pqa): (a) and (c) pass"
          * doctest::test_suite("needs:tetgen")) {
  struct Case {
    const char* input;
    const char* switches;
  };
  for (const Case c : {Case{"cube", "-pq"}, Case{"pyramid", "-pq"},
                       Case{"cube", "-pqa0.01"}, Case{"pyramid", "-pqa0.005"},
                       Case{"nested_cubes", "-pq"}, Case{"tjunction", "-pqa0.01"},
                       Case{"cube", "-pqO0a0.01"}, Case{"pyramid", "-pqO0a0.005"},
                       Case{"nested_cubes", "-pqO0"}}) {
    TetgenMesh tg;
    Plc plc = cube_with_square();
    run_tetgen(c.input, c.switches, tg, plc);
    CheckOptions o;
    o.id_base = tg.index_base;
    const CheckReport r = check_mesh(plc, tg.mesh, o);
    const std::string name = std::string(c.input) + " tetgen " + c.switches;
    CAPTURE(name);
    INFO(summary(r));
    CHECK(r.triangulation.passed);
    CHECK(r.conformity.passed);
    // TetGen's default mesh optimization (-O2: flips and smoothing for dihedral angles)
    // leaves non-Delaunay triangles, so (b) may fail; without it (-O0) these inputs'
    // meshes are Delaunay (docs/check.md records what was seen).
    if (std::string(c.switches).find("O0") != std::string::npos) CHECK(r.delaunay.passed);
    MESSAGE(name << ": " << r.num_tets << " tets, "
                    << r.delaunay.violations.count << " non-Delaunay, "
                    << r.delaunay.cospherical.count << " cospherical");
  }
}

// ---- domain meshes ----

namespace {

// A Plc (without the box) from .poly text, through the reader.
Plc plc_from_poly(const std::string& text, const std::string& name) {
  const auto path = sharpmesh::test::scratch_dir() / (name + ".poly");
  {
    std::ofstream out(path);
    out << text;
  }
  return build(read_input(path.string()));
}

CheckReport check_as(const Plc& plc, const TetMesh& m, CoverMode mode) {
  CheckOptions o;
  o.covers = mode;
  return check_mesh(plc, m, o);
}

// The ids of a tet's boundary triangles in m (those in no other tet).
std::vector<std::array<std::uint32_t, 3>> boundary_faces(const TetMesh& m, std::size_t t) {
  std::vector<std::array<std::uint32_t, 3>> out;
  const auto& v = m.tets[t];
  for (int k = 0; k < 4; ++k) {
    std::array<std::uint32_t, 3> f{};
    for (int i = 0, j = 0; i < 4; ++i)
      if (i != k) f[j++] = v[i];
    std::sort(f.begin(), f.end());
    bool shared = false;
    for (std::size_t u = 0; u < m.tets.size() && !shared; ++u) {
      if (u == t) continue;
      shared = std::all_of(f.begin(), f.end(), [&](auto x) {
        return std::count(m.tets[u].begin(), m.tets[u].end(), x) == 1;
      });
    }
    if (!shared) out.push_back(f);
  }
  return out;
}

// Right-handed order of four corners.
std::array<std::uint32_t, 4> right_handed(const TetMesh& m, std::array<std::uint32_t, 4> t) {
  const auto& p = m.points;
  if ((p[t[1]] - p[t[0]]).dot((p[t[2]] - p[t[0]]).cross(p[t[3]] - p[t[0]])) < 0) std::swap(t[2], t[3]);
  return t;
}

}  // namespace

TEST_CASE("(a) exact tests of the domain checks: segment and triangle against an open tet, coplanar overlap") {
  using namespace sharpmesh::detail::check;
  const double a[3] = {0, 0, 0}, b[3] = {1, 0, 0}, c[3] = {0, 1, 0}, d[3] = {0, 0, 1};
  const TetCorners t = {a, b, c, d};  // right-handed
  REQUIRE(orient3d(a, b, c, d) == Sign::negative);
  const auto seg = [&](std::array<double, 3> u, std::array<double, 3> w) {
    return segment_meets_open_tet(u.data(), w.data(), t);
  };
  CHECK(seg({0.1, 0.1, 0.1}, {5, 5, 5}));       // from inside
  CHECK(seg({-1, 0.2, 0.2}, {2, 0.2, 0.2}));     // through
  CHECK(seg({0.5, 0.5, -1}, {0, 0, 2}));         // in through the face a b c
  CHECK_FALSE(seg({0, 0, 0}, {1, 0, 0}));        // an edge of the tet
  CHECK_FALSE(seg({-1, 0, 0}, {2, 0, 0}));       // along an edge's line
  CHECK_FALSE(seg({0.5, 0.5, 0}, {0, 0, 1}));    // in the face b c d
  CHECK_FALSE(seg({1, 1, 1}, {2, 2, 2}));        // beyond the face b c d
  CHECK_FALSE(seg({0.2, 0.2, 0}, {0.4, 0.1, 0}));  // in the face a b c
  CHECK_FALSE(seg({0.5, -1, 0.5}, {0.5, 1, -0.5}));  // touches the edge a b only
  // Through two opposite edges' interiors: a b (0.5, 0, 0) and c d (0, 0.5, 0.5), it
  // crosses no open face but the open tet.
  CHECK(seg({0.75, -0.25, -0.25}, {-0.25, 0.75, 0.75}));
  const auto tri = [&](std::array<double, 3> p, std::array<double, 3> q, std::array<double, 3> r) {
    return triangle_meets_open_tet(p.data(), q.data(), r.data(), t);
  };
  CHECK(tri({-1, -1, 0.2}, {3, -1, 0.2}, {-1, 3, 0.2}));   // the tet's cross-section lies inside it
  CHECK_FALSE(tri({0, 0, 0}, {1, 0, 0}, {0, -1, 0}));     // a neighbour across the edge a b
  CHECK_FALSE(tri({0, 0, 0}, {1, 0, 0}, {0, 1, 0}));      // the tet's own face
  CHECK_FALSE(tri({1, 0, 0}, {0, 1, 0}, {0, 0, 1}));      // the face b c d
  CHECK(tri({0.1, 0.1, 0.1}, {5, 0, 0}, {0, 5, 0}));      // a vertex inside
  CHECK_FALSE(tri({2, 2, 2}, {3, 2, 2}, {2, 3, 2}));
  const auto overlap = [](std::array<double, 3> p, std::array<double, 3> q, std::array<double, 3> r,
                          std::array<double, 3> x, std::array<double, 3> y, std::array<double, 3> z) {
    return coplanar_triangles_overlap(p.data(), q.data(), r.data(), x.data(), y.data(), z.data());
  };
  CHECK(overlap({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.2, 0.2, 0}, {2, 0.2, 0}, {0.2, 2, 0}));
  CHECK_FALSE(overlap({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}));  // share an edge
  CHECK_FALSE(overlap({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {2, 0, 0}, {1, 1, 0}));  // share a vertex
  CHECK(overlap({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}, {0, 1, 0}, {1, 0, 0}));        // the same, flipped
  CHECK(overlap({0, 0, 0}, {0, 0, 1}, {0, 1, 0}, {0, 0.1, 0.1}, {0, 0.2, 0.1}, {0, 0.1, 0.2}));  // x = 0, nested
  CHECK_FALSE(overlap({0, 0, 0}, {0, 0, 1}, {0, 1, 0}, {0, 1, 1}, {0, 2, 1}, {0, 1, 2}));
  // The Minkowski case: a wide flat triangle below a vertex, separated by its own edge.
  CHECK_FALSE(overlap({0, 0, 0}, {-1, 1, 0}, {1, 1, 0}, {-10, -1, 0}, {0, -2, 0}, {10, -1, 0}));
}

TEST_CASE("(a) BoxGrid lists every item whose box meets a query box") {
  using namespace sharpmesh::detail::check;
  std::mt19937 rng(7);
  const auto u = [&] { return static_cast<double>(rng() % 100000) / 1000; };
  std::vector<std::array<Vec3, 2>> boxes;
  for (int i = 0; i < 500; ++i) {
    Vec3 lo(u(), u(), u());
    Vec3 hi = lo + Vec3(u(), u(), u()) / 20;
    if (i % 5 == 0) hi = lo;  // points
    boxes.push_back({lo, hi});
  }
  BoxGrid grid;
  grid.init(Vec3::Zero(), Vec3::Constant(105), 100);
  grid.fill(boxes.size(), [&](std::size_t i) { return std::pair{boxes[i][0], boxes[i][1]}; });
  for (int q = 0; q < 200; ++q) {
    const Vec3 lo(u(), u(), u());
    const Vec3 hi = q % 3 == 0 ? lo : Vec3(lo + Vec3(u(), u(), u()) / 10);
    std::vector<std::uint32_t> found;
    grid.visit(lo, hi, [&](std::uint32_t i) {
      found.push_back(i);
      return false;
    });
    std::sort(found.begin(), found.end());
    for (std::uint32_t i = 0; i < boxes.size(); ++i) {
      const bool meets = !((boxes[i][1].array() < lo.array()).any() || (boxes[i][0].array() > hi.array()).any());
      if (meets) CHECK(std::binary_search(found.begin(), found.end(), i));
    }
  }
  // Queries outside the grid's box clamp to its border cells.
  std::size_t n = 0;
  grid.visit(Vec3::Constant(-1e300), Vec3::Constant(1e300), [&](std::uint32_t) { return ++n, false; });
  CHECK(n == grid.num_entries());
}

TEST_CASE("(a, domain) a Kuhn L-shaped prism passes as a domain (automatically), not as a hull") {
  const Plc plc = plc_from_poly(check_test::lshape_poly(4), "lshape4");
  const TetMesh m = kuhn_lshape(4);
  CHECK(m.tets.size() == 384 - 96);
  const CheckReport r = check_mesh(plc, m);
  INFO(summary(r));
  CHECK(r.valid());
  CHECK(r.triangulation.covers == CoverMode::domain);
  CHECK(r.triangulation.reflex_boundary_edges.count > 0);  // not a failure for a domain
  CHECK(r.triangulation.boundary_off_faces.count == 0);
  CHECK(r.triangulation.boundary_overlaps.count == 0);
  CHECK(r.triangulation.cover_count == 1);
  CHECK(r.triangulation.tet_components == 1);
  CHECK(r.triangulation.regions == 1);
  CHECK(r.triangulation.cavities == 0);
  CHECK(r.triangulation.volume == doctest::Approx(48));
  CHECK(r.delaunay.spheres_tested);
  CHECK(r.delaunay.sphere_violations.count == 0);
  CHECK(r.delaunay.sphere_cospherical.count > 0);  // the cells' corners
  CHECK(r.conformity.passed);
  CHECK(r.conformity.face_triangles == r.num_boundary_triangles);
  const std::string j = to_json(r);
  CHECK(j.find("\"triangulation\":{\"passed\":true,\"covers\":\"domain\"") != std::string::npos);
  CHECK(j.find("\"spheres_tested\":true") != std::string::npos);

  const CheckReport hull = check_as(plc, m, CoverMode::hull);
  CHECK(hull.triangulation.covers == CoverMode::hull);
  CHECK_FALSE(hull.triangulation.passed);
  CHECK(hull.triangulation.reflex_boundary_edges.count > 0);
  CHECK_FALSE(hull.delaunay.spheres_tested);
  // The cube's Kuhn grid: a hull automatically, and a domain when asked.
  const Plc cube = build(cube_input(4));
  CHECK(check_mesh(cube, kuhn_grid(4)).triangulation.covers == CoverMode::hull);
  const CheckReport as_domain = check_as(cube, kuhn_grid(4), CoverMode::domain);
  INFO(summary(as_domain));
  CHECK(as_domain.valid());
  CHECK(as_domain.triangulation.covers == CoverMode::domain);
}

TEST_CASE("(a, domain) broken L-shapes fail with the right offender") {
  const Plc plc = plc_from_poly(check_test::lshape_poly(6), "lshape6");
  const TetMesh base = kuhn_lshape(6);
  REQUIRE(check_mesh(plc, base).valid());
  SUBCASE("a tet removed from the middle: a cavity bounded by no face") {
    const auto inner = std::find_if(base.tets.begin(), base.tets.end(), [&](const auto& t) {
      return std::all_of(t.begin(), t.end(), [&](auto v) {
        const auto& p = base.points[v];
        return p.minCoeff() > 0 && p.maxCoeff() < 6 && (p.x() < 3 || p.y() < 3) && !(p.x() == 3 && p.y() >= 3) &&
               !(p.y() == 3 && p.x() >= 3);
      });
    });
    REQUIRE(inner != base.tets.end());
    TetMesh m = base;
    const auto removed = *inner;
    m.tets.erase(m.tets.begin() + (inner - base.tets.begin()));
    const CheckReport r = check_mesh(plc, m);
    INFO(summary(r));
    CHECK(r.triangulation.covers == CoverMode::domain);
    CHECK_FALSE(r.triangulation.passed);
    CHECK(r.triangulation.boundary_off_faces.count == 4);
    for (const auto& f : r.triangulation.boundary_off_faces.first)
      for (auto v : f) CHECK(std::count(removed.begin(), removed.end(), static_cast<std::uint32_t>(v)) == 1);
    CHECK(r.triangulation.boundary_components == 2);
    CHECK(r.triangulation.cavities == 1);
    CHECK(r.triangulation.cavities_without_holes.count == 1);
    CHECK(r.triangulation.boundary_overlaps.count == 0);
    CHECK(r.conformity.passed);
  }
  SUBCASE("a tet duplicated") {
    TetMesh m = base;
    m.tets.push_back(m.tets[40]);
    const CheckReport r = check_mesh(plc, m);
    INFO(summary(r));
    CHECK_FALSE(r.triangulation.passed);
    CHECK(r.triangulation.overshared_triangles.count + r.triangulation.same_side_triangles.count == 4);
  }
  SUBCASE("a boundary tet reflected across its boundary triangle (the triangle flipped)") {
    // The first tet with a triangle on the bottom z = 0: its far vertex mirrored below.
    std::size_t t = 0;
    std::array<std::uint32_t, 3> f{};
    for (; t < base.tets.size(); ++t) {
      const auto bf = boundary_faces(base, t);
      const auto it = std::find_if(bf.begin(), bf.end(), [&](const auto& g) {
        return std::all_of(g.begin(), g.end(), [&](auto v) { return base.points[v].z() == 0; });
      });
      if (it != bf.end()) {
        f = *it;
        break;
      }
    }
    REQUIRE(t < base.tets.size());
    TetMesh m = base;
    std::uint32_t far = 0;
    for (auto v : m.tets[t])
      if (std::count(f.begin(), f.end(), v) == 0) far = v;
    m.points.push_back({m.points[far].x(), m.points[far].y(), -m.points[far].z()});
    m.tets[t] = right_handed(m, {f[0], f[1], f[2], static_cast<std::uint32_t>(m.points.size() - 1)});
    const CheckReport r = check_mesh(plc, m);
    INFO(summary(r));
    CHECK(r.triangulation.covers == CoverMode::domain);
    CHECK_FALSE(r.triangulation.passed);
    CHECK(r.triangulation.inverted_tets.count == 0);
    // The reflected tet's other three triangles, and the original's left open.
    CHECK(r.triangulation.boundary_off_faces.count >= 4);
    CHECK(r.triangulation.boundary_overlaps.count == 0);
  }
  SUBCASE("an exterior tet kept: one of the notch's, against the L") {
    const TetMesh full = kuhn_grid(6);
    bool added = false;
    const TetMesh m = keep_tets(full, [&](const TetMesh& g, const auto& t) {
      const auto c = centroid(g, t);
      if (c.x() < 3 || c.y() < 3) return true;
      // a notch tet with a triangle on y = 3, x in [3, 4], z in [0, 1]
      const int on = static_cast<int>(std::count_if(t.begin(), t.end(), [&](auto v) { return g.points[v].y() == 3; }));
      if (!added && on == 3 && c.x() < 4 && c.z() < 1) return added = true;
      return false;
    });
    REQUIRE(added);
    const CheckReport r = check_mesh(plc, m);
    INFO(summary(r));
    CHECK(r.triangulation.covers == CoverMode::domain);
    CHECK_FALSE(r.triangulation.passed);
    CHECK(r.triangulation.boundary_off_faces.count == 3);
    CHECK(r.triangulation.regions == 2);  // its triangle on y = 3 lies on a face: a region of its own
  }
}

TEST_CASE("(b, domain) a vertex inside the circumspheres of tets across the notch: not Delaunay, (a) and (c) hold") {
  // The cells of the arm x in [2, 4], y in [0, 2] next to the reflex edge x = y = 2 have
  // spheres reaching beyond the notch into the other arm: a point (1.95, 2.1, 1.5) of the
  // cell [1,2] x [2,3] x [1,2] lies in the sphere of the cell [2,3] x [1,2] x [1,2]. Local
  // Delaunay across interior triangles cannot see it (the notch is not meshed).
  const Plc plc = plc_from_poly(check_test::lshape_poly(4), "lshape4");
  TetMesh m = kuhn_lshape(4);
  const std::uint32_t xi = check_test::insert_vertex(m, Vec3(1.95, 2.1, 1.5));
  REQUIRE(xi == m.points.size() - 1);
  CheckOptions all;
  all.max_examples = 1000;
  const CheckReport r = check_mesh(plc, m, all);
  INFO(summary(r));
  CHECK(r.triangulation.covers == CoverMode::domain);
  CHECK(r.triangulation.passed);
  CHECK(r.conformity.passed);
  CHECK_FALSE(r.delaunay.passed);
  CHECK(r.delaunay.sphere_violations.count > 0);
  bool across = false;  // a tet of the arm x >= 2 with the new vertex in its sphere
  for (const auto& v : r.delaunay.sphere_violations.first)
    if (v[1] == xi && centroid(m, m.tets[static_cast<std::size_t>(v[0])]).x() > 2) across = true;
  CHECK(across);
  CHECK(r.delaunay.max_sphere_violation_depth > 0);
}

TEST_CASE("(a, domain) two triangulations of one cube on top of each other: boundary overlaps") {
  // kuhn_grid(4) and kuhn_grid(2) scaled by 2 on the same vertices: every boundary
  // triangle lies on a face of the cube, each layer's triangles tile it, but the tets
  // cover the cube twice.
  TetMesh m = kuhn_grid(4);
  const TetMesh coarse = kuhn_grid(2);
  for (const auto& t : coarse.tets) {
    std::array<std::uint32_t, 4> u{};
    for (int k = 0; k < 4; ++k) {
      const Vec3 p = 2 * coarse.points[t[k]];
      u[k] = grid_id(4, static_cast<int>(p.x()), static_cast<int>(p.y()), static_cast<int>(p.z()));
    }
    m.tets.push_back(u);
  }
  const Plc plc = build(cube_input(4));
  const CheckReport r = check_as(plc, m, CoverMode::domain);
  INFO(summary(r));
  CHECK_FALSE(r.triangulation.passed);
  CHECK(r.triangulation.boundary_off_faces.count == 0);
  CHECK(r.triangulation.boundary_overlaps.count > 0);
  CHECK(r.triangulation.cover_count == 2);
  CHECK_FALSE(r.conformity.passed);  // each face covered twice
  CHECK_FALSE(check_mesh(plc, m).triangulation.passed);  // as a hull: two components
}

TEST_CASE("(a, domain) a cube with a cubic hole: the hole point explains the cavity; filled, it is caught") {
  const Plc holed = plc_from_poly(check_test::nested_cubes_poly(4, true), "nested_hole4");
  const Plc plain = plc_from_poly(check_test::nested_cubes_poly(4, false), "nested4");
  const TetMesh m = kuhn_nested_hole(4);
  CHECK(m.tets.size() == 384 - 48);
  const CheckReport r = check_mesh(holed, m);
  INFO(summary(r));
  CHECK(r.valid());
  CHECK(r.triangulation.covers == CoverMode::domain);
  CHECK(r.triangulation.boundary_components == 2);
  CHECK(r.triangulation.cavities == 1);
  CHECK(r.triangulation.cavities_without_holes.count == 0);
  CHECK(r.triangulation.volume == doctest::Approx(56));
  // Without a hole point the inner cube is a region of the domain, left out.
  const CheckReport no_hole = check_mesh(plain, m);
  CHECK_FALSE(no_hole.triangulation.passed);
  CHECK(no_hole.triangulation.cavities_without_holes.count == 1);
  CHECK(no_hole.conformity.passed);
  // The hole filled: a hull automatically (it says nothing about holes), not a domain.
  const TetMesh full = kuhn_grid(4);
  CHECK(check_mesh(holed, full).valid());
  const CheckReport filled = check_as(holed, full, CoverMode::domain);
  CHECK_FALSE(filled.triangulation.passed);
  CHECK(filled.triangulation.filled_holes.count == 1);
  CHECK(has_example(filled.triangulation.filled_holes, {0}));
  CHECK(filled.triangulation.regions == 2);
  // Both regions of the plain input meshed: a domain too.
  CHECK(check_as(plain, full, CoverMode::domain).valid());
}

TEST_CASE("(c, domain) input features outside the domain are not required, inside they are") {
  // The L-shaped prism with a square facet, a segment and an isolated point: in the
  // notch (outside the domain), then inside the L, where the mesh lacks them.
  const auto path = sharpmesh::test::scratch_dir() / "lshape4_features.poly";
  {
    std::ofstream out(path);
    out << check_test::lshape_poly(4);
  }
  const auto with_features = [&](double x0, double y0) {
    PlcInput in = read_input(path.string());
    const auto n = static_cast<std::uint32_t>(in.points.size());
    for (const Vec3& p : {Vec3(x0, y0, 1.5), Vec3(x0 + 0.5, y0, 1.5), Vec3(x0 + 0.5, y0 + 0.5, 1.5),
                          Vec3(x0, y0 + 0.5, 1.5), Vec3(x0 + 0.2, y0 + 0.2, 2.5), Vec3(x0 + 0.6, y0 + 0.3, 3),
                          Vec3(x0 + 0.3, y0 + 0.7, 0.5)})
      in.points.push_back(p);
    PlcInput::Facet square;
    square.polygons.push_back({n, n + 1, n + 2, n + 3});
    in.facets.push_back(square);
    PlcInput::Segment seg;
    seg.a = n + 4;
    seg.b = n + 5;
    in.segments.push_back(seg);
    return build(in);  // point n + 6 stands alone
  };
  const TetMesh m = kuhn_lshape(4);
  {
    const Plc plc = with_features(2.75, 2.75);
    const CheckReport r = check_mesh(plc, m);
    INFO(summary(r));
    CHECK(r.valid());
    CHECK(r.conformity.outside_vertices.count == 7);
    CHECK(r.conformity.outside_segments.count == 5);
    CHECK(r.conformity.outside_face_cells.count == 1);
    CHECK(has_example(r.conformity.outside_face_cells, {8, 0}));
    CHECK(r.conformity.missing_vertices.count == 0);
  }
  {
    const Plc plc = with_features(0.75, 0.75);
    const CheckReport r = check_mesh(plc, m);
    INFO(summary(r));
    CHECK(r.triangulation.passed);
    CHECK_FALSE(r.conformity.passed);
    CHECK(r.conformity.missing_vertices.count == 7);
    CHECK(r.conformity.broken_segments.count == 5);
    CHECK(has_example(r.conformity.uncovered_faces, {8}));  // the square's cell, inside, has no triangles
    CHECK(r.conformity.outside_vertices.count + r.conformity.outside_segments.count +
              r.conformity.outside_face_cells.count == 0);
  }
}

TEST_CASE("(b) every circumsphere, for the hull too when asked") {
  TetMesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.3, 1}, {0.3, 0.3, -1}};
  m.tets = {{3, 4, 0, 1}, {3, 4, 1, 2}, {3, 4, 2, 0}};
  for (auto& t : m.tets) t = right_handed(m, t);
  PlcInput in;
  in.source = "points";
  in.points = {m.points.begin(), m.points.end()};
  CheckOptions o;
  o.empty_spheres_in_hull = true;
  const CheckReport r = check_mesh(build(in), m, o);
  CHECK(r.triangulation.covers == CoverMode::hull);
  CHECK(r.delaunay.spheres_tested);
  CHECK(r.delaunay.violations.count == 3);
  CHECK(r.delaunay.sphere_violations.count == 3);
  const CheckReport k = check_mesh(cube_with_square(), kuhn_grid(kN), o);
  CHECK(k.valid());
  CHECK(k.delaunay.sphere_violations.count == 0);
  CHECK(k.delaunay.sphere_cospherical.count == 384 * 4);  // each cell's other four corners
}

TEST_CASE("TetGen's -p output of non-convex inputs: (a, domain) and (c) pass"
          * doctest::test_suite("needs:tetgen")) {
  struct Case {
    const char* name;
    std::string poly;
    const char* switches;
  };
  for (const Case& c : {Case{"lshape", check_test::lshape_poly(4), "-pq"},
                        Case{"lshape", check_test::lshape_poly(4), "-pqa0.05"},
                        Case{"nested_hole", check_test::nested_cubes_poly(4, true), "-pq"},
                        Case{"nested_hole", check_test::nested_cubes_poly(4, true), "-pqO0a0.05"}}) {
    const std::string name = std::string(c.name) + " tetgen " + c.switches;
    CAPTURE(name);
    const auto dir = sharpmesh::test::scratch_dir() / ("tetgen-" + std::string(c.name));
    std::filesystem::create_directories(dir);
    {
      std::ofstream out(dir / (std::string(c.name) + ".poly"));
      out << c.poly;
    }
    const std::string cmd = "cd '" + dir.string() + "' && tetgen " + c.switches + " " + c.name + ".poly >/dev/null 2>&1";
    REQUIRE(std::system(cmd.c_str()) == 0);
    const TetgenMesh tg = read_tetgen_mesh((dir / (std::string(c.name) + ".1")).string());
    const Plc plc = build(read_input((dir / (std::string(c.name) + ".poly")).string()));
    CheckOptions o;
    o.id_base = tg.index_base;
    const CheckReport r = check_mesh(plc, tg.mesh, o);
    INFO(summary(r));
    CHECK(r.triangulation.covers == CoverMode::domain);
    CHECK(r.triangulation.passed);
    CHECK(r.conformity.passed);
    CHECK(r.delaunay.spheres_tested);
    MESSAGE(name << ": " << r.num_tets << " tets, " << r.delaunay.violations.count << " not locally Delaunay, "
                 << r.delaunay.sphere_violations.count << " vertices in circumspheres");
  }
}
