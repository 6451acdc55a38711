// Plc validation: every kind of bad input is refused with an InputError naming the file,
// the line or the feature ids and the measured quantity; valid contacts are accepted.
#include "sharpmesh/modules/plc.hpp"

#include "sharpmesh/io/read_tetgen.hpp"
#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/detail/plc_exact.hpp"
#include "tests/modules/plc_fixture.hpp"
#include "tests/test_inputs.hpp"
#include "tools/gen/generators.hpp"

#include <doctest/doctest.h>

#include <chrono>
#include <filesystem>
#include <random>
#include <set>

using namespace sharpmesh;
using sharpmesh::test::InputBuilder;

namespace {

struct Outcome {
  bool ok = true;
  std::string message;
  int line = 0;
};

Outcome build(const PlcInput& in, const Plc::Options& o = {}) {
  try {
    Plc::build(in, o);
    return {};
  } catch (const InputError& e) {
    return {false, e.what(), e.line()};
  }
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

#define CHECK_REFUSED(outcome, ...)                                         \
  do {                                                                      \
    const Outcome o_ = (outcome);                                           \
    INFO(o_.message);                                                       \
    CHECK(!o_.ok);                                                          \
    for (const char* part_ : {__VA_ARGS__}) CHECK(contains(o_.message, part_)); \
  } while (0)

#define CHECK_ACCEPTED(outcome)  \
  do {                           \
    const Outcome o_ = (outcome); \
    INFO(o_.message);            \
    CHECK(o_.ok);                \
  } while (0)

// Two unit squares in the plane x = 0 and y = 0 ... general helper: a square from a
// corner and two edge vectors.
std::vector<std::uint32_t> quad(InputBuilder& b, Vec3 c, Vec3 e1, Vec3 e2, int line = 0) {
  return {b.point(c.x(), c.y(), c.z(), line), b.point((c + e1).x(), (c + e1).y(), (c + e1).z(), line),
          b.point((c + e1 + e2).x(), (c + e1 + e2).y(), (c + e1 + e2).z(), line),
          b.point((c + e2).x(), (c + e2).y(), (c + e2).z(), line)};
}

}  // namespace

TEST_CASE("non-finite coordinates") {
  for (double bad : {std::nan(""), HUGE_VAL, -HUGE_VAL}) {
    InputBuilder b;
    b.point(0, 0, 0, 5);
    b.point(1, bad, 0, 6);
    const Outcome o = build(b.in);
    CHECK_REFUSED(o, "test.poly:6:", "vertex 1 (line 6)", "non-finite");
  }
  InputBuilder b;
  b.facet({b.square(0, 0, 0, 1)}, {Vec3(std::nan(""), 0, 0)}, 0, 9);
  CHECK_REFUSED(build(b.in), "test.poly:9:", "hole point 0", "non-finite");
}

TEST_CASE("empty PLC, ids out of range, bad options") {
  CHECK_REFUSED(build(PlcInput{}), "empty");
  InputBuilder b;
  b.facet({{0, 1, 7}}, {}, 0, 4);
  b.point(0, 0, 0);
  b.point(1, 0, 0);
  CHECK_REFUSED(build(b.in), ":4:", "vertex id 7 is out of range");
  Plc::Options o;
  o.box_margin = 0;
  CHECK_REFUSED(build(test::cube_input(), o), "box_margin");
  o = {};
  o.planarity_tolerance = -1;
  CHECK_REFUSED(build(test::cube_input(), o), "planarity_tolerance");
}

TEST_CASE("duplicate points: both ids and both lines") {
  InputBuilder b;
  b.point(0, 0, 0, 3);
  b.point(1, 2, 3, 4);
  b.point(5, 5, 5, 5);
  b.point(1, 2, 3, 6);
  CHECK_REFUSED(build(b.in), "test.poly:6:", "vertex 1 (line 4)", "vertex 3 (line 6)", "(1, 2, 3)");
}

TEST_CASE("zero-length segments") {
  InputBuilder b;
  b.point(0, 0, 0);
  b.point(1, 0, 0);
  b.segment(1, 1, 0, 8);
  CHECK_REFUSED(build(b.in), ":8:", "segment 0", "zero length", "vertex 1");
  InputBuilder c;
  auto sq = c.square(0, 0, 0, 1);
  c.facet({{sq[0], sq[1], sq[1], sq[2], sq[3]}}, {}, 0, 12);
  CHECK_REFUSED(build(c.in), ":12:", "facet 0", "polygon 0", "zero-length edge", "vertex 1");
  InputBuilder d;
  d.point(0, 0, 0);
  d.point(1, 0, 0);
  d.facet({{0, 1}, {1, 1}}, {}, 0, 2);  // a 2-vertex polygon joining a vertex to itself
  CHECK_REFUSED(build(d.in), "polygon 1", "zero-length");
}

TEST_CASE("degenerate faces: fewer than 3 distinct vertices, zero area") {
  InputBuilder b;
  b.point(0, 0, 0);
  b.point(1, 0, 0);
  b.point(2, 0, 0);
  b.facet({{0, 1, 0, 1}}, {}, 0, 7);
  CHECK_REFUSED(build(b.in), ":7:", "fewer than 3 distinct vertices (2)");
  b.in.facets.clear();
  b.facet({{0, 1, 2}}, {}, 0, 8);
  CHECK_REFUSED(build(b.in), ":8:", "zero area", "collinear");
  // A polygon that only goes back and forth along a tree of edges encloses nothing.
  InputBuilder c;
  c.point(0, 0, 0);
  c.point(1, 0, 0);
  c.point(0, 1, 0);
  c.facet({{0, 1, 0, 2}}, {}, 0, 9);
  CHECK_REFUSED(build(c.in), ":9:", "enclose no area");
  // Every region is a hole.
  InputBuilder d;
  d.facet({d.square(0, 0, 0, 1)}, {Vec3(0.5, 0.5, 0)}, 0, 10);
  CHECK_REFUSED(build(d.in), ":10:", "encloses no area", "hole point");
}

TEST_CASE("non-planar faces report the deviation; small deviations are accepted") {
  InputBuilder b;
  b.point(0, 0, 0);
  b.point(1, 0, 0);
  b.point(1, 1, 0.01, 4);
  b.point(0, 1, 0);
  b.facet({{0, 1, 2, 3}}, {}, 0, 9);
  const Outcome o = build(b.in);
  CHECK_REFUSED(o, ":9:", "facet 0", "off the facet's plane", "tolerance");
  CHECK(contains(o.message, "0.00249"));  // the Newell plane splits the offset 4 ways
  Plc::Options loose;
  loose.planarity_tolerance = 0.01;
  CHECK_ACCEPTED(build(b.in, loose));
  InputBuilder c;
  c.point(0, 0, 0);
  c.point(1, 0, 0);
  c.point(1, 1, 1e-9);
  c.point(0, 1, 0);
  c.facet({{0, 1, 2, 3}});
  CHECK_ACCEPTED(build(c.in));
}

TEST_CASE("self-intersecting and self-overlapping polygons") {
  SUBCASE("bow tie") {
    InputBuilder b;
    b.point(0, 0, 0);
    b.point(1, 1, 0);
    b.point(1, 0, 0);
    b.point(0, 1, 0);
    b.facet({{0, 1, 2, 3}}, {}, 0, 3);
    CHECK_REFUSED(build(b.in), ":3:", "facet 0", "crosses edge");
  }
  SUBCASE("an edge through another vertex of the polygon") {
    InputBuilder b;
    b.point(0, 0, 0);
    b.point(2, 0, 0);
    b.point(1, 0, 0);
    b.point(1, 1, 0);
    b.facet({{0, 1, 2, 3}}, {}, 0, 3);  // 0-1 passes through 2, then 1-2 doubles back
    CHECK_REFUSED(build(b.in), ":3:", "vertex 2", "lies on edge (0, 1)");
  }
  SUBCASE("two polygons of a facet crossing") {
    InputBuilder b;
    auto p = b.square(0, 0, 0, 2);
    auto q = b.square(1, 1, 0, 2);
    b.facet({p, q}, {}, 0, 5);
    CHECK_REFUSED(build(b.in), ":5:", "crosses edge");
  }
  SUBCASE("a hole point on an edge") {
    InputBuilder b;
    auto p = b.square(0, 0, 0, 2);
    auto q = b.square(0.5, 0.5, 0, 1);
    b.facet({p, q}, {Vec3(1, 0.5, 0)}, 0, 5);
    CHECK_REFUSED(build(b.in), ":5:", "hole point 0", "lies on edge");
  }
}

TEST_CASE("a segment crossing a face, or ending inside it") {
  InputBuilder b;
  b.facet({b.square(0, 0, 0, 2)}, {}, 0, 20);
  const Index p = b.point(1, 1, -1, 30), q = b.point(1, 1, 1, 31);
  b.segment(p, q, 0, 40);
  CHECK_REFUSED(build(b.in), "test.poly:40:",
                "segment 4 (4, 5) (line 40) intersects face 0 (facet 0) (line 20) near (1, 1, 0)");
  b.in.points[q] = Vec3(1, 1, 0);
  CHECK_REFUSED(build(b.in), ":31:", "vertex 5 (line 31)", "lies in face 0");
  b.in.points[p] = Vec3(1, 1, 1e-300);  // just above the face: fine
  b.in.points[q] = Vec3(1, 1, 1);
  CHECK_ACCEPTED(build(b.in));
  b.in.points[p] = Vec3(-1, 1, -1);  // through the boundary edge at (0, 1, 0)
  CHECK_REFUSED(build(b.in), "segment", "intersect", "near (0, 1, 0)");
  b.in.points[p] = Vec3(-1, 1, 0);  // in the plane, across the boundary and the face
  b.in.points[q] = Vec3(3, 1.5, 0);
  CHECK_REFUSED(build(b.in), "segment", "intersect");
  b.in.points[p] = Vec3(-1, 3, 0);  // in the plane, outside the face: fine
  b.in.points[q] = Vec3(3, 2.5, 0);
  CHECK_ACCEPTED(build(b.in));
}

TEST_CASE("a segment from a face vertex: out of the plane or outward is fine, inward is not") {
  InputBuilder b;
  auto sq = b.square(0, 0, 0, 1);
  b.facet({sq});
  const Index x = b.point(1.5, 0.5, 0);
  b.segment(sq[1], x, 0, 7);  // coplanar, outward from (1, 0, 0)
  CHECK_ACCEPTED(build(b.in));
  b.in.points[x] = Vec3(0.5, 0.5, 1e-12);  // nearly in the face, but above it
  CHECK_ACCEPTED(build(b.in));
  b.in.points[x] = Vec3(0.2, 0.8, 0);  // into the face from its vertex, ending inside
  CHECK_REFUSED(build(b.in), "vertex 4", "lies in face 0");
  b.in.points[x] = Vec3(3, 0, 0);  // along the line of an edge of the face, away from it
  CHECK_ACCEPTED(build(b.in));
  b.in.points[x] = Vec3(0.5, 0, 0);  // back along the edge (1,0)-(0,0): overlap
  CHECK_REFUSED(build(b.in), "vertex 4", "lies on segment");
  b.in.segments.clear();
  b.in.points[x] = Vec3(5, 5, 5);
  b.segment(sq[0], sq[2], 0, 8);  // the diagonal
  CHECK_REFUSED(build(b.in), ":8:", "segment 4 (0, 2) (line 8)", "inside", "face 0");
  b.in.segments.clear();
  b.segment(sq[1], sq[3], 0, 8);  // the other diagonal
  CHECK_REFUSED(build(b.in), ":8:", "segment 4 (1, 3) (line 8)", "inside", "face 0");
}

TEST_CASE("two segments crossing, overlapping, or a vertex on a segment") {
  InputBuilder b;
  const Index a = b.point(0, 0, 0), c = b.point(2, 0, 0), d = b.point(1, -1, 0), e = b.point(1, 1, 0);
  b.segment(a, c, 0, 3);
  b.segment(d, e, 0, 4);
  CHECK_REFUSED(build(b.in), ":3:", "segment 0 (0, 1) (line 3)", "segment 1 (2, 3) (line 4)",
                "intersect near (1, 0, 0)");
  b.in.points[d] = Vec3(1, 0, 0);  // touching at an interior point: vertex on segment
  CHECK_REFUSED(build(b.in), "vertex 2", "lies on segment 0");
  b.in.points[d] = Vec3(1, 1e-300, 0);  // just off it: fine
  CHECK_ACCEPTED(build(b.in));
  b.in.points[d] = Vec3(1, 0, 1e-300);  // just off it, the other way: fine
  CHECK_ACCEPTED(build(b.in));
  b.in.segments = {};
  b.in.points[d] = Vec3(3, 0, 0);
  b.in.points[e] = Vec3(5, 0, 0);
  b.segment(a, c);
  b.segment(a, d, 0, 6);  // collinear, same direction from the shared vertex a
  CHECK_REFUSED(build(b.in), "vertex 1", "lies on segment 1");
  b.in.segments = {};
  b.in.points[e] = Vec3(-1, 0, 0);
  b.segment(a, c);
  b.segment(a, e);  // collinear, opposite directions: fine
  CHECK_ACCEPTED(build(b.in));
  b.in.segments = {};
  b.in.points[d] = Vec3(1, 0, 0);
  b.in.points[e] = Vec3(3, 0, 0);
  b.segment(a, c);
  b.segment(d, e);  // collinear, overlapping, no shared vertex
  CHECK_REFUSED(build(b.in), "lies on segment");
}

TEST_CASE("two faces crossing") {
  SUBCASE("perpendicular squares through each other's interiors") {
    InputBuilder b;
    b.facet({quad(b, {0, 0, 0}, {2, 0, 0}, {0, 2, 0})}, {}, 0, 3);
    b.facet({quad(b, {1, 0.5, -1}, {0, 1, 0}, {0, 0, 2})}, {}, 0, 4);
    CHECK_REFUSED(build(b.in), "(line 4)", "intersects face 0 (facet 0) (line 3) near");
  }
  SUBCASE("triangles sharing a vertex, one through the other") {
    InputBuilder b;
    const Index v = b.point(0, 0, 0);
    b.facet({{v, b.point(2, 0, 0), b.point(0, 2, 0)}});
    b.facet({{v, b.point(1, 1, -1), b.point(1, 1, 1)}});  // crosses the first along a line from v
    CHECK_REFUSED(build(b.in), "intersect");
  }
  SUBCASE("triangles sharing a vertex, touching only there") {
    InputBuilder b;
    const Index v = b.point(0, 0, 0);
    b.facet({{v, b.point(2, 0, 0), b.point(0, 2, 0)}});
    b.facet({{v, b.point(-1, -1, -1), b.point(-1, -1, 1)}});
    CHECK_ACCEPTED(build(b.in));
  }
  SUBCASE("coplanar faces sharing an edge: opposite sides fine, same side overlap") {
    InputBuilder b;
    const Index u = b.point(0, 0, 0), w = b.point(1, 0, 0);
    b.facet({{u, w, b.point(0.5, 1, 0)}});
    const Index x = b.point(0.5, -1, 0);
    b.facet({{u, w, x}});
    CHECK_ACCEPTED(build(b.in));
    b.in.points[x] = Vec3(0.3, 2, 0);
    CHECK_REFUSED(build(b.in), "vertex 2", "lies in face 1");
    b.in.points[x] = Vec3(0.5, 1.5, 0);  // apexes on one line through the edge: overlap
    CHECK_REFUSED(build(b.in), "vertex 2", "lies in face 1");
  }
  SUBCASE("an edge of one face inside the other face (no shared segment)") {
    InputBuilder b;
    b.facet({b.square(0, 0, 0, 2)});
    b.facet({quad(b, {0.5, 1, 0}, {1, 0, 0}, {0, 0, 1})});  // T-junction, not embedded
    CHECK_REFUSED(build(b.in), "vertex 4", "lies in face 0");
  }
  SUBCASE("the same T-junction with the edge embedded in the base facet is fine") {
    InputBuilder b;
    auto base = b.square(0, 0, 0, 2);
    auto wall = quad(b, {0.5, 1, 0}, {1, 0, 0}, {0, 0, 1});
    b.facet({base, {wall[0], wall[1]}});
    b.facet({wall});
    CHECK_ACCEPTED(build(b.in));
  }
  SUBCASE("faces meeting along a shared vertex pair that is not a shared segment") {
    InputBuilder b;
    auto sq = b.square(0, 0, 0, 1);
    b.facet({sq});
    b.facet({{sq[0], sq[2], b.point(0.5, 0.5, 1)}});  // its edge is the square's diagonal
    CHECK_REFUSED(build(b.in), "segment", "(0, 2)", "inside", "face 0");
  }
  SUBCASE("a face inside another, coplanar") {
    InputBuilder b;
    b.facet({b.square(0, 0, 0, 4)});
    b.facet({b.square(1, 1, 0, 1)});
    CHECK_REFUSED(build(b.in), "vertex 4", "lies in face 0");
  }
}

TEST_CASE("nearly touching features are accepted (exact tests, no tolerance)") {
  InputBuilder b;
  b.facet({b.square(0, 0, 0, 1)});
  b.facet({b.square(0, 0, 1e-15, 1)});  // parallel, 1e-15 apart
  const Index p = b.point(0.5, 0.5, 5e-16), q = b.point(0.7, 0.2, 6e-16);
  b.segment(p, q);  // between them
  CHECK_ACCEPTED(build(b.in));
}

TEST_CASE("slightly non-planar faces (within tolerance) meeting at shared edges validate") {
  // A strip of quads bent along a curve, each 1e-7 off planar, sharing edges.
  InputBuilder b;
  std::vector<Index> lo, hi;
  for (int i = 0; i <= 10; ++i) {
    const double t = 0.1 * i;
    lo.push_back(b.point(std::cos(t), std::sin(t), 0));
    hi.push_back(b.point(std::cos(t), std::sin(t), 1 + (i % 2 ? 1e-7 : 0)));
  }
  for (int i = 0; i < 10; ++i) b.facet({{lo[i], lo[i + 1], hi[i + 1], hi[i]}});
  CHECK_ACCEPTED(build(b.in));
}

TEST_CASE("every generated input validates") {
  for (const std::string& name : gen::example_names()) {
    CAPTURE(name);
    CHECK_ACCEPTED(build(gen::example(name)));
  }
}

TEST_CASE("corpus: the TetGen/user .poly files validate" * doctest::test_suite("needs:corpus")) {
  for (const char* f : {"example.poly", "pittest1.poly"}) {
    CAPTURE(f);
    CHECK_ACCEPTED(build(read_poly(test::corpus_path(std::string("real/") + f))));
  }
}

TEST_CASE("pittest1.poly: its quads are ~3e-5 off planar, refused with a tight tolerance"
          * doctest::test_suite("needs:corpus")) {
  const PlcInput in = read_poly(test::corpus_path("real/pittest1.poly"));
  Plc::Options tight;
  tight.planarity_tolerance = 1e-9;
  CHECK_REFUSED(build(in, tight), "pittest1.poly:", "off the facet's plane");
}

TEST_CASE("a corrupted input is refused: multiwheel with one spoke pushed into another") {
  PlcInput in = gen::multiwheel();
  CHECK_ACCEPTED(build(in));
  // Move a vertex of the first facet onto the centroid of another facet's first triangle.
  const auto& f1 = in.facets[1].polygons[0];
  const Vec3 c = (in.points[f1[0]] + in.points[f1[1]] + in.points[f1[2]]) / 3;
  const Index v = in.facets[0].polygons[0][2];
  in.points[v] = c;
  CHECK(!build(in).ok);
}

TEST_CASE("validation of a 40000-triangle sphere plus a crossing segment (speed and correctness)") {
  // A UV sphere: 200 x 100 quads split into triangles.
  InputBuilder b;
  const int nu = 200, nv = 100;
  const Index north = b.point(0, 0, 1), south = b.point(0, 0, -1);
  std::vector<Index> grid;
  for (int j = 1; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double th = std::numbers::pi * j / nv, ph = 2 * std::numbers::pi * i / nu;
      grid.push_back(b.point(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
    }
  const auto g = [&](int i, int j) { return grid[std::size_t(j - 1) * nu + (i % nu)]; };
  for (int i = 0; i < nu; ++i) {
    b.facet({{north, g(i, 1), g(i + 1, 1)}});
    b.facet({{south, g(i + 1, nv - 1), g(i, nv - 1)}});
    for (int j = 1; j + 1 < nv; ++j) {
      b.facet({{g(i, j), g(i, j + 1), g(i + 1, j + 1)}});
      b.facet({{g(i, j), g(i + 1, j + 1), g(i + 1, j)}});
    }
  }
  const auto t0 = std::chrono::steady_clock::now();
  CHECK_ACCEPTED(build(b.in));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  MESSAGE("built and validated " << b.in.facets.size() << " faces in " << seconds << " s");
  const Index inside = b.point(0.1, 0.2, 0.3), outside = b.point(2, 0.1, 0.1);
  b.segment(inside, outside, 0, 99);
  CHECK_REFUSED(build(b.in), ":99:", "intersect");
}

TEST_CASE("random small inputs: accepted or refused with an InputError, never anything else") {
  // Points on a 3x3x3 grid, random facets, segments and hole points: most inputs are bad
  // in some way. Accepted ones are re-checked by brute force over all pairs.
  std::mt19937 rng(2024);
  const auto pick = [&](int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng); };
  int accepted = 0, refused = 0;
  for (int it = 0; it < 3000; ++it) {
    CAPTURE(it);
    InputBuilder b;
    std::set<std::array<int, 3>> used;
    const int np = pick(4, 10);
    while (int(b.in.points.size()) < np) {
      const std::array<int, 3> c{pick(0, 2), pick(0, 2), pick(0, 2)};
      if (used.insert(c).second) b.point(c[0], c[1], it % 3 == 0 ? c[2] : 0.5 * c[2] * c[0]);
    }
    const int nfac = pick(0, 3);
    for (int f = 0; f < nfac; ++f) {
      std::vector<std::vector<std::uint32_t>> polys(pick(1, 2));
      for (auto& poly : polys) {
        const int m = pick(1, 5);
        for (int k = 0; k < m; ++k) poly.push_back(std::uint32_t(pick(0, np - 1)));
      }
      std::vector<Vec3> holes;
      if (pick(0, 3) == 0) holes.push_back(b.in.points[pick(0, np - 1)] * 0.5 + Vec3(0.25, 0.25, 0));
      b.facet(polys, holes);
    }
    for (int s = pick(0, 2); s > 0; --s) b.segment(pick(0, np - 1), pick(0, np - 1));
    try {
      const Plc plc = Plc::build(b.in);
      ++accepted;
      for (Index s = 0; s < plc.num_segments(); ++s) {
        const PlcSegment& p = plc.segment(s);
        if (p.box) continue;
        for (Index v = 0; v < plc.num_input_points(); ++v)
          if (v != p.a && v != p.b) CHECK(!detail::point_on_segment(plc.point(v), plc.point(p.a), plc.point(p.b)));
        for (Index t = s + 1; t < plc.num_segments(); ++t) {
          const PlcSegment& q = plc.segment(t);
          if (q.box || q.a == p.a || q.a == p.b || q.b == p.a || q.b == p.b) continue;
          CHECK(!detail::segments_intersect(plc.point(p.a), plc.point(p.b), plc.point(q.a), plc.point(q.b)));
        }
      }
      for (Index f = 0; f < plc.num_faces(); ++f) {
        if (plc.face(f).box) continue;
        for (const auto& t : plc.face_triangles(f))
          for (Index v = 0; v < plc.num_input_points(); ++v)
            if (!plc.face_has_vertex(f, v))
              CHECK(!detail::point_in_triangle(plc.point(v), plc.point(t[0]), plc.point(t[1]), plc.point(t[2])));
      }
    } catch (const InputError&) {
      ++refused;
    }
  }
  MESSAGE(accepted << " accepted, " << refused << " refused");
  CHECK(accepted > 100);
  CHECK(refused > 100);
}

// Benchmarks (skipped by default; run with
//   test_modules_plc_validate --no-skip -tc='benchmark*'
// in a Release build). docs/plc.md quotes the figures.
namespace {

double seconds_to_build(const PlcInput& in) {
  const auto t0 = std::chrono::steady_clock::now();
  const Plc plc = Plc::build(in);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(plc.num_faces() == in.facets.size() + 6);
  return s;
}

}  // namespace

TEST_CASE("benchmark: 10^5-face soups" * doctest::skip()) {
  {  // UV sphere, 250 x 200 quads split into 100000 triangles
    InputBuilder b;
    const int nu = 250, nv = 201;
    const Index north = b.point(0, 0, 1), south = b.point(0, 0, -1);
    std::vector<Index> grid;
    for (int j = 1; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        const double th = std::numbers::pi * j / nv, ph = 2 * std::numbers::pi * i / nu;
        grid.push_back(b.point(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
      }
    const auto g = [&](int i, int j) { return grid[std::size_t(j - 1) * nu + (i % nu)]; };
    for (int i = 0; i < nu; ++i) {
      b.facet({{north, g(i, 1), g(i + 1, 1)}});
      b.facet({{south, g(i + 1, nv - 1), g(i, nv - 1)}});
      for (int j = 1; j + 1 < nv; ++j) {
        b.facet({{g(i, j), g(i, j + 1), g(i + 1, j + 1)}});
        b.facet({{g(i, j), g(i + 1, j + 1), g(i + 1, j)}});
      }
    }
    MESSAGE("sphere, " << b.in.facets.size() << " triangles: " << seconds_to_build(b.in) << " s");
  }
  {  // 316 x 316 quads sharing edges, in a tilted plane (off-plane by rounding)
    InputBuilder b;
    const int k = 316;
    for (int i = 0; i <= k; ++i)
      for (int j = 0; j <= k; ++j) b.point(i * 0.1, j * 0.1, 0.03 * i + 0.07 * j);
    const auto id = [&](int i, int j) { return std::uint32_t(i * (k + 1) + j); };
    for (int i = 0; i < k; ++i)
      for (int j = 0; j < k; ++j) b.facet({{id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)}});
    MESSAGE("tilted grid, " << b.in.facets.size() << " quads: " << seconds_to_build(b.in) << " s");
  }
  {  // 100000 disjoint random triangles, one per cell of a 47^3 lattice
    InputBuilder b;
    std::mt19937 rng(1);
    std::uniform_real_distribution<double> u(0.05, 0.95);
    const int k = 47;
    int count = 0;
    for (int i = 0; i < k && count < 100000; ++i)
      for (int j = 0; j < k && count < 100000; ++j)
        for (int l = 0; l < k && count < 100000; ++l, ++count) {
          std::vector<std::uint32_t> t;
          for (int c = 0; c < 3; ++c) t.push_back(b.point(i + u(rng), j + u(rng), l + u(rng)));
          b.facet({t});
        }
    MESSAGE("soup, " << b.in.facets.size() << " triangles: " << seconds_to_build(b.in) << " s");
  }
}
