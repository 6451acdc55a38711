// The independent mesh checker (io/mesh_check.hpp): valid meshes pass (a Freudenthal-Kuhn
// grid, TetGen's own output), and every deliberate corruption is caught by the check it
// breaks - swapped coordinates, dropped tets, a 2-3 flip that breaks Delaunay, a Steiner
// point moved off its face, a missing vertex, a broken segment chain.
#include "sharpmesh/io/mesh_check.hpp"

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
#include <random>
#include <string>
#include <vector>

using namespace sharpmesh;
using check_test::grid_id;
using check_test::kuhn_grid;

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
