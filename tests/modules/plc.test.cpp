// Plc model: points and box, facets -> faces (TetGen semantics), segments, incidence and
// the disjointness query.
#include "sharpmesh/modules/plc.hpp"

#include "sharpmesh/io/read_tetgen.hpp"
#include "sharpmesh/modules/errors.hpp"
#include "tests/modules/plc_fixture.hpp"
#include "tests/test_inputs.hpp"
#include "tools/gen/generators.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <random>
#include <set>

using namespace sharpmesh;
using sharpmesh::test::InputBuilder;

namespace {

bool sorted_unique(std::span<const Index> s) {
  return std::adjacent_find(s.begin(), s.end(), [](Index a, Index b) { return a >= b; }) == s.end();
}

// Every face: orthonormal frame, loops counterclockwise (outer) or clockwise (holes)
// with the region on their left, triangles counterclockwise covering the region.
void check_faces(const Plc& plc) {
  for (Index f = 0; f < plc.num_faces(); ++f) {
    const PlcFace& face = plc.face(f);
    CHECK(face.normal.norm() == doctest::Approx(1));
    CHECK(face.u.norm() == doctest::Approx(1));
    CHECK(std::abs(face.u.dot(face.normal)) < 1e-12);
    CHECK((face.u.cross(face.v) - face.normal).norm() < 1e-12);
    double loops = 0;
    for (const auto& loop : face.loops) {
      CHECK(loop.size() >= 3);
      loops += test::loop_area(plc, f, loop);
    }
    CHECK(test::face_area(plc, f) == doctest::Approx(loops));
    for (const auto& t : plc.face_triangles(f)) {
      const Vec3 n = (plc.point(t[1]) - plc.point(t[0])).cross(plc.point(t[2]) - plc.point(t[0]));
      CHECK(n.dot(face.normal) > 0);
    }
    CHECK(std::is_sorted(face.vertices.begin(), face.vertices.end()));
  }
}

}  // namespace

TEST_CASE("cube: points in file order, then the 8 box corners") {
  const Plc plc = Plc::build(test::cube_input());
  REQUIRE(plc.num_input_points() == 8);
  REQUIRE(plc.num_points() == 16);
  CHECK(plc.point(5) == Vec3(1, 0, 1));
  CHECK(!plc.is_box_vertex(7));
  CHECK(plc.is_box_vertex(8));
  CHECK(plc.input_lo() == Vec3(0, 0, 0));
  CHECK(plc.input_hi() == Vec3(1, 1, 1));
  for (int i = 0; i < 3; ++i) {
    CHECK(plc.box_lo()[i] == doctest::Approx(-0.1));
    CHECK(plc.box_hi()[i] == doctest::Approx(1.1));
  }
  for (Index v = 8; v < 16; ++v) {
    for (int i = 0; i < 3; ++i)
      CHECK((plc.point(v)[i] == plc.box_lo()[i] || plc.point(v)[i] == plc.box_hi()[i]));
  }
  CHECK(plc.source() == "test.poly");
}

TEST_CASE("cube: segments, faces and incidence") {
  const Plc plc = Plc::build(test::cube_input());
  REQUIRE(plc.num_segments() == 24);
  REQUIRE(plc.num_faces() == 12);
  int box_segments = 0, box_faces = 0;
  for (const auto& s : plc.segments()) {
    CHECK(s.a < s.b);
    box_segments += s.box;
    CHECK(s.box == (s.a >= 8));
  }
  for (const auto& f : plc.faces()) box_faces += f.box;
  CHECK(box_segments == 12);
  CHECK(box_faces == 6);
  check_faces(plc);
  for (Index f = 0; f < 6; ++f) {
    const PlcFace& face = plc.face(f);
    CHECK(face.facet == f);
    CHECK(face.marker == int(f) + 1);
    CHECK(face.line == int(f) + 11);
    REQUIRE(face.loops.size() == 1);
    CHECK(face.loops[0].size() == 4);
    CHECK(face.boundary_segments.size() == 4);
    CHECK(face.interior_segments.empty());
    CHECK(face.isolated_points.empty());
    CHECK(face.vertices.size() == 4);
    CHECK(test::face_area(plc, f) == doctest::Approx(1));
  }
  // Box faces: outward normals, counterclockwise loops about them.
  const Vec3 centre = 0.5 * (plc.box_lo() + plc.box_hi());
  for (Index f = 6; f < 12; ++f) {
    const PlcFace& face = plc.face(f);
    CHECK(face.box);
    CHECK((plc.point(face.loops[0][0]) - centre).dot(face.normal) > 0);
    CHECK(test::loop_area(plc, f, face.loops[0]) == doctest::Approx(1.2 * 1.2));
  }
  for (Index v = 0; v < plc.num_points(); ++v) {
    CHECK(plc.segments_at(v).size() == 3);
    CHECK(plc.faces_at(v).size() == 3);
    CHECK(sorted_unique(plc.segments_at(v)));
    CHECK(sorted_unique(plc.faces_at(v)));
    for (Index s : plc.segments_at(v))
      CHECK((plc.segment(s).a == v || plc.segment(s).b == v));
    for (Index f : plc.faces_at(v)) CHECK(plc.face_has_vertex(f, v));
  }
  for (Index s = 0; s < plc.num_segments(); ++s) {
    const auto fs = plc.faces_of_segment(s);
    CHECK(fs.size() == 2);
    CHECK(sorted_unique(fs));
    for (Index f : fs) {
      CHECK(plc.face_has_segment(f, s));
      CHECK(plc.face(f).box == plc.segment(s).box);
    }
    CHECK(plc.find_segment(plc.segment(s).a, plc.segment(s).b) == s);
    CHECK(plc.find_segment(plc.segment(s).b, plc.segment(s).a) == s);
  }
  CHECK(plc.find_segment(0, 7) == kNoIndex);  // a diagonal
  CHECK(plc.find_segment(3, 3) == kNoIndex);
  CHECK(!plc.face_has_vertex(0, 7));
}

TEST_CASE("without the box") {
  const Plc plc = Plc::build(test::cube_input(), test::no_box());
  CHECK(plc.num_points() == 8);
  CHECK(plc.num_segments() == 12);
  CHECK(plc.num_faces() == 6);
  CHECK(plc.box_lo() == plc.input_lo());
  CHECK(plc.box_hi() == plc.input_hi());
}

TEST_CASE("box of degenerate inputs: one point, collinear points, coplanar points") {
  SUBCASE("one point: side 1") {
    InputBuilder b;
    b.point(3, 4, 5);
    const Plc plc = Plc::build(b.in);
    CHECK(plc.num_points() == 9);
    CHECK(plc.num_segments() == 12);
    CHECK(plc.num_faces() == 6);
    CHECK((plc.box_lo() - Vec3(2.9, 3.9, 4.9)).norm() < 1e-12);
    CHECK((plc.box_hi() - Vec3(3.1, 4.1, 5.1)).norm() < 1e-12);
  }
  SUBCASE("collinear points: the longest side") {
    InputBuilder b;
    b.point(0, 0, 0);
    b.point(2, 0, 0);
    b.point(1, 0, 0);
    Plc::Options o;
    o.box_margin = 0.5;
    const Plc plc = Plc::build(b.in, o);
    CHECK((plc.box_lo() - Vec3(-1, -1, -1)).norm() < 1e-12);
    CHECK((plc.box_hi() - Vec3(3, 1, 1)).norm() < 1e-12);
  }
  SUBCASE("a planar input gets a box of positive thickness") {
    InputBuilder b;
    b.facet({b.square(0, 0, 7, 2)});
    const Plc plc = Plc::build(b.in);
    CHECK(plc.box_lo().z() == doctest::Approx(6.8));
    CHECK(plc.box_hi().z() == doctest::Approx(7.2));
    check_faces(plc);
  }
  SUBCASE("huge coordinates still give a box strictly around the input") {
    InputBuilder b;
    b.point(1e17, 0, 0);
    b.point(1e17, 1e-3, 0);
    const Plc plc = Plc::build(b.in);
    CHECK(plc.box_lo().x() < 1e17);
    CHECK(plc.box_hi().x() > 1e17);
  }
}

TEST_CASE("facet with a hole polygon and a hole point") {
  InputBuilder b;
  auto outer = b.square(0, 0, 0, 4);
  auto inner = b.square(1, 1, 0, 2);
  b.facet({outer, inner}, {Vec3(2, 2, 0)});
  const Plc plc = Plc::build(b.in, test::no_box());
  REQUIRE(plc.num_faces() == 1);
  const PlcFace& f = plc.face(0);
  REQUIRE(f.loops.size() == 2);
  int ccw = 0, cw = 0;
  for (const auto& l : f.loops) (test::loop_area(plc, 0, l) > 0 ? ccw : cw)++;
  CHECK(ccw == 1);
  CHECK(cw == 1);
  CHECK(f.boundary_segments.size() == 8);
  CHECK(f.interior_segments.empty());
  CHECK(f.vertices.size() == 8);
  CHECK(test::face_area(plc, 0) == doctest::Approx(16 - 4));
  check_faces(plc);
}

TEST_CASE("a polygon nested without a hole point adds interior segments") {
  InputBuilder b;
  auto outer = b.square(0, 0, 0, 4);
  auto inner = b.square(1, 1, 0, 2);
  b.facet({outer, inner});
  const Plc plc = Plc::build(b.in, test::no_box());
  const PlcFace& f = plc.face(0);
  CHECK(f.loops.size() == 1);
  CHECK(f.boundary_segments.size() == 4);
  CHECK(f.interior_segments.size() == 4);
  CHECK(test::face_area(plc, 0) == doctest::Approx(16));
  for (Index s : f.interior_segments) CHECK(plc.segment(s).a >= 4);
  check_faces(plc);
}

TEST_CASE("nested regions: only the region containing the hole point is removed") {
  InputBuilder b;
  auto p0 = b.square(0, 0, 0, 6);
  auto p1 = b.square(1, 1, 0, 4);
  auto p2 = b.square(2, 2, 0, 2);
  b.facet({p0, p1, p2}, {Vec3(1.5, 1.5, 0)});
  const Plc plc = Plc::build(b.in, test::no_box());
  const PlcFace& f = plc.face(0);
  CHECK(f.loops.size() == 3);  // outer ring (2 loops) + the island
  CHECK(f.boundary_segments.size() == 12);
  CHECK(test::face_area(plc, 0) == doctest::Approx(36 - 16 + 4));
  check_faces(plc);
}

TEST_CASE("interior segments and isolated points of a facet") {
  InputBuilder b;
  auto sq = b.square(0, 0, 0, 2);
  const Index p = b.point(0.5, 0.5, 0), q = b.point(1.5, 1.2, 0), r = b.point(1.5, 0.5, 0);
  const Index outside = b.point(5, 5, 0);
  b.facet({sq, {p, q}, {r}, {outside}});
  const Plc plc = Plc::build(b.in, test::no_box());
  const PlcFace& f = plc.face(0);
  CHECK(f.loops.size() == 1);
  REQUIRE(f.interior_segments.size() == 1);
  CHECK(plc.segment(f.interior_segments[0]).a == p);
  CHECK(plc.segment(f.interior_segments[0]).b == q);
  REQUIRE(f.isolated_points.size() == 1);
  CHECK(f.isolated_points[0] == r);
  CHECK(f.vertices.size() == 7);
  CHECK(!plc.face_has_vertex(0, outside));
  CHECK(plc.faces_of_segment(f.interior_segments[0]).size() == 1);
  CHECK(test::face_area(plc, 0) == doctest::Approx(4));
  check_faces(plc);
}

TEST_CASE("a segment of a facet outside its region is a segment, not part of the face") {
  InputBuilder b;
  auto sq = b.square(0, 0, 0, 1);
  const Index x = b.point(2, 0, 0);
  b.facet({sq, {sq[1], x}});
  const Plc plc = Plc::build(b.in, test::no_box());
  const Index s = plc.find_segment(sq[1], x);
  REQUIRE(s != kNoIndex);
  CHECK(plc.faces_of_segment(s).empty());
  CHECK(plc.face(0).boundary_segments.size() == 4);
  CHECK(!plc.face_has_vertex(0, x));
}

TEST_CASE("a facet with two disjoint polygons is one face with two outer loops") {
  InputBuilder b;
  b.facet({b.square(0, 0, 0, 1), b.square(3, 0, 0, 1)});
  const Plc plc = Plc::build(b.in, test::no_box());
  REQUIRE(plc.num_faces() == 1);
  CHECK(plc.face(0).loops.size() == 2);
  for (const auto& l : plc.face(0).loops) CHECK(test::loop_area(plc, 0, l) == doctest::Approx(1));
}

TEST_CASE("a polygon through one vertex twice (bow tie) gives two simple loops") {
  InputBuilder b;
  const Index c = b.point(0, 0, 0);
  const Index a1 = b.point(1, -1, 0), a2 = b.point(1, 1, 0);
  const Index b1 = b.point(-1, 1, 0), b2 = b.point(-1, -1, 0);
  b.facet({{c, a1, a2, c, b1, b2}});
  const Plc plc = Plc::build(b.in, test::no_box());
  const PlcFace& f = plc.face(0);
  REQUIRE(f.loops.size() == 2);
  for (const auto& l : f.loops) {
    CHECK(l.size() == 3);
    CHECK(test::loop_area(plc, 0, l) == doctest::Approx(1));
  }
  CHECK(f.boundary_segments.size() == 6);
  check_faces(plc);
}

TEST_CASE("a hole touching the outer boundary at a vertex: loops split at the pinch") {
  InputBuilder b;
  auto outer = b.square(0, 0, 0, 4);
  const Index p = b.point(2, 2, 0), q = b.point(2, 0.5, 0);
  // triangular hole (outer[0], q, p) touching the boundary at outer[0]
  b.facet({outer, {outer[0], q, p}}, {Vec3(1.6, 1.2, 0)});
  const Plc plc = Plc::build(b.in, test::no_box());
  const PlcFace& f = plc.face(0);
  REQUIRE(f.loops.size() == 2);
  double sum = 0;
  for (const auto& l : f.loops) sum += test::loop_area(plc, 0, l);
  const double hole = 0.5 * std::abs((2 - 0) * (2 - 0) - (0.5) * (2));  // |q x p| / 2
  CHECK(sum == doctest::Approx(16 - hole));
  CHECK(test::face_area(plc, 0) == doctest::Approx(16 - hole));
  check_faces(plc);
}

TEST_CASE("non-convex polygon (L shape) with a hole; polygon orientation is irrelevant") {
  for (bool reversed : {false, true}) {
    InputBuilder b;
    std::vector<std::uint32_t> l = {b.point(0, 0, 0), b.point(2, 0, 0), b.point(2, 1, 0),
                                    b.point(1, 1, 0), b.point(1, 2, 0), b.point(0, 2, 0)};
    if (reversed) std::reverse(l.begin(), l.end());
    auto hole = b.square(0.25, 0.25, 0, 0.5);
    b.facet({l, hole}, {Vec3(0.5, 0.5, 0)});
    const Plc plc = Plc::build(b.in, test::no_box());
    CHECK(test::face_area(plc, 0) == doctest::Approx(3 - 0.25));
    CHECK(plc.face(0).loops.size() == 2);
    check_faces(plc);
  }
}

TEST_CASE("a facet of only segments and points makes segments, no face") {
  InputBuilder b;
  const Index a = b.point(0, 0, 0), c = b.point(1, 0, 0), d = b.point(1, 1, 0);
  b.facet({{a, c}, {c, d}, {d}});
  const Plc plc = Plc::build(b.in, test::no_box());
  CHECK(plc.num_faces() == 0);
  CHECK(plc.num_segments() == 2);
  CHECK(plc.find_segment(a, c) != kNoIndex);
}

TEST_CASE("segments are deduplicated across facets; standalone markers are kept") {
  InputBuilder b;
  auto sq = b.square(0, 0, 0, 1);
  const Index top = b.point(0.5, 0.5, 1);
  b.facet({sq}, {}, 0, 3);
  b.facet({{sq[0], sq[1], top}}, {}, 0, 4);
  b.segment(sq[1], sq[0], 42, 9);  // same as an edge of both facets
  const Index far = b.point(3, 3, 3);
  b.segment(top, far, 7, 10);
  const Plc plc = Plc::build(b.in, test::no_box());
  CHECK(plc.num_segments() == 4 + 2 + 1);
  const Index s = plc.find_segment(sq[0], sq[1]);
  CHECK(plc.segment(s).marker == 42);
  CHECK(plc.segment(s).line == 9);
  CHECK(plc.faces_of_segment(s).size() == 2);
  const Index t = plc.find_segment(far, top);
  CHECK(plc.segment(t).marker == 7);
  CHECK(plc.faces_of_segment(t).empty());
  CHECK(plc.segment(plc.find_segment(sq[1], sq[2])).line == 3);
}

TEST_CASE("regions and volume holes are carried over") {
  PlcInput in = test::cube_input();
  in.regions.push_back({Vec3(0.5, 0.5, 0.5), 3, 0.01});
  in.volume_holes.push_back(Vec3(0.2, 0.2, 0.2));
  const Plc plc = Plc::build(in);
  REQUIRE(plc.regions().size() == 1);
  CHECK(plc.regions()[0].attribute == 3);
  CHECK(plc.volume_holes().size() == 1);
}

namespace {

// Brute force: the set of vertices of a feature.
std::set<Index> vertex_set(const Plc& plc, FeatureRef r) {
  switch (r.dim) {
    case FeatureDim::vertex:
      return {r.id};
    case FeatureDim::segment:
      return {plc.segment(r.id).a, plc.segment(r.id).b};
    case FeatureDim::face:
      return {plc.face(r.id).vertices.begin(), plc.face(r.id).vertices.end()};
    default:
      return {};
  }
}

void check_disjoint_brute_force(const Plc& plc) {
  std::vector<FeatureRef> all;
  for (Index v = 0; v < plc.num_points(); ++v) all.push_back({FeatureDim::vertex, v});
  for (Index s = 0; s < plc.num_segments(); ++s) all.push_back({FeatureDim::segment, s});
  for (Index f = 0; f < plc.num_faces(); ++f) all.push_back({FeatureDim::face, f});
  std::vector<std::set<Index>> sets;
  for (const auto& r : all) sets.push_back(vertex_set(plc, r));
  std::size_t mismatches = 0, disjoint_pairs = 0;
  for (std::size_t i = 0; i < all.size(); ++i) {
    CHECK(!plc.disjoint(all[i], {FeatureDim::volume, kNoIndex}));
    for (std::size_t j = 0; j < all.size(); ++j) {
      bool expect = i != j;
      for (Index v : sets[i]) expect = expect && !sets[j].count(v);
      const bool got = plc.disjoint(all[i], all[j]);
      mismatches += got != expect;
      disjoint_pairs += got;
    }
  }
  CHECK(mismatches == 0);
  CHECK(disjoint_pairs > 0);
}

}  // namespace

TEST_CASE("disjoint: the cube and its box, against brute force") {
  check_disjoint_brute_force(Plc::build(test::cube_input()));
}

TEST_CASE("disjoint: a fan of 40 triangles on a hub vertex, plus strays") {
  InputBuilder b;
  const Index apex = b.point(0, 0, 0);
  std::vector<Index> rim;
  for (int i = 0; i < 80; ++i) {
    const double t = 2 * std::numbers::pi * i / 80;
    rim.push_back(b.point(std::cos(t), std::sin(t), 0.3 + 0.1 * (i % 2)));
  }
  for (int i = 0; i < 80; i += 2) b.facet({{apex, rim[i], rim[i + 1]}});
  const Index s0 = b.point(5, 0, 0), s1 = b.point(5, 1, 0), s2 = b.point(5, 0, 1);
  b.facet({{s0, s1, s2}});
  b.facet({{s0, s1, b.point(6, 0, 0)}});
  const Plc plc = Plc::build(b.in);
  CHECK(plc.faces_at(apex).size() == 40);
  check_disjoint_brute_force(plc);
}

TEST_CASE("counts of the generated inputs (tools/gen/generators.hpp)") {
  struct Row {
    const char* file;
    Index vertices, segments, faces;
  };
  const Row rows[] = {
      {"pyramid", 5, 8, 5},          {"wheel20", 46, 65, 21},
      {"multiwheel", 1556, 2134, 678}, {"needle", 4, 6, 4},
      {"fan", 21, 30, 10},           {"comb", 36, 36, 9},
      {"cube_slit2deg", 12, 16, 7},  {"cone", 65, 128, 65},
      {"tjunction", 12, 16, 7},      {"lshape_hole", 10, 10, 1},
      {"cube", 8, 12, 6},            {"nested_cubes", 16, 24, 12},
      {"wheel20_nobase", 42, 61, 20}, {"wheel12", 30, 41, 13},
      {"multiwheel_base", 1956, 2534, 778}, {"coplanar_squares_1e-2", 8, 8, 2},
      {"coplanar_squares_1e-3", 8, 8, 2},
  };
  for (const Row& r : rows) {
    CAPTURE(r.file);
    const Plc plc = Plc::build(gen::example(r.file));
    Index segs = 0, faces = 0;
    for (const auto& s : plc.segments()) segs += !s.box;
    for (const auto& f : plc.faces()) faces += !f.box;
    CHECK(plc.num_input_points() == r.vertices);
    CHECK(segs == r.segments);
    CHECK(faces == r.faces);
    check_faces(plc);
  }
}

TEST_CASE("corpus: TetGen's example.poly and pittest1.poly (facet holes, nested polygons)"
          * doctest::test_suite("needs:corpus")) {
  for (const char* file : {"example.poly", "pittest1.poly"}) {
    CAPTURE(file);
    const Plc plc = Plc::build(read_poly(test::corpus_path(std::string("real/") + file)));
    check_faces(plc);
    std::size_t holes = 0;
    for (Index f = 0; f < plc.num_faces(); ++f)
      for (const auto& l : plc.face(f).loops) holes += test::loop_area(plc, f, l) < 0;
    CHECK(holes >= 1);
  }
}

TEST_CASE("random star-shaped polygons with star-shaped holes, in tilted planes") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u01(0, 1);
  for (int it = 0; it < 60; ++it) {
    CAPTURE(it);
    const int n = 3 + it * 3;
    // Plane frame: tilted, so coordinates are rounded off the exact plane.
    const Vec3 nrm = Vec3(u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) + 0.1).normalized();
    const Vec3 e1 = nrm.unitOrthogonal(), e2 = nrm.cross(e1);
    const Vec3 origin(u01(rng), u01(rng), u01(rng));
    InputBuilder b;
    const auto star = [&](double r0, double r1, int m, bool reverse) {
      // Stratified angles: consecutive gaps below 1.4 * 2 pi / m < pi, so the polygon is
      // simple and contains the origin at distance >= r0 cos(1.4 pi / m) from its edges.
      std::vector<double> ang(m);
      for (int i = 0; i < m; ++i) ang[i] = 2 * std::numbers::pi * (i + 0.3 + 0.4 * u01(rng)) / m;
      std::vector<std::uint32_t> poly;
      double area = 0;
      std::vector<std::array<double, 2>> uv;
      for (int i = 0; i < m; ++i) {
        const double r = r0 + (r1 - r0) * u01(rng);
        uv.push_back({r * std::cos(ang[i]), r * std::sin(ang[i])});
      }
      for (int i = 0; i < m; ++i) {
        const auto& p = uv[i];
        const auto& q = uv[(i + 1) % m];
        area += 0.5 * (p[0] * q[1] - p[1] * q[0]);
        const Vec3 x = origin + p[0] * e1 + p[1] * e2;
        poly.push_back(b.point(x.x(), x.y(), x.z()));
      }
      if (reverse) std::reverse(poly.begin(), poly.end());
      return std::pair{poly, area};
    };
    auto [outer, area] = star(0.5, 1.0, n, it % 2 == 1);
    const double inscribed = 0.5 * std::cos(1.4 * std::numbers::pi / n);
    std::vector<std::vector<std::uint32_t>> polys{outer};
    std::vector<Vec3> holes;
    if (it % 3 != 0) {
      auto [inner, hole_area] = star(0.3 * inscribed, 0.9 * inscribed, 3 + it, it % 4 == 0);
      polys.push_back(inner);
      if (it % 3 == 1) {
        holes.push_back(origin);
        area -= hole_area;
      }
    }
    b.facet(polys, holes);
    const Plc plc = Plc::build(b.in, test::no_box());
    REQUIRE(plc.num_faces() == 1);
    CHECK(test::face_area(plc, 0) == doctest::Approx(area).epsilon(1e-9));
    CHECK(plc.face(0).loops.size() == (it % 3 == 1 ? 2u : 1u));
    CHECK(plc.face(0).interior_segments.size() == (it % 3 == 2 ? std::size_t(3 + it) : 0u));
    CHECK(plc.face_triangles(0).size() ==
          (it % 3 == 1 ? std::size_t(n + 3 + it) : it % 3 == 2 ? std::size_t(n + 2 * (3 + it) - 2)
                                                              : std::size_t(n - 2)));
    check_faces(plc);
  }
}

TEST_CASE("a grid facet: many collinear boundary vertices and isolated points") {
  for (int k : {2, 3, 7, 20}) {
    CAPTURE(k);
    InputBuilder b;
    std::vector<std::vector<std::uint32_t>> id(k + 1, std::vector<std::uint32_t>(k + 1));
    for (int i = 0; i <= k; ++i)
      for (int j = 0; j <= k; ++j) id[i][j] = b.point(i, j, 0.5 * i);  // in a tilted plane
    std::vector<std::uint32_t> boundary;
    for (int i = 0; i < k; ++i) boundary.push_back(id[i][0]);
    for (int j = 0; j < k; ++j) boundary.push_back(id[k][j]);
    for (int i = k; i > 0; --i) boundary.push_back(id[i][k]);
    for (int j = k; j > 0; --j) boundary.push_back(id[0][j]);
    std::vector<std::vector<std::uint32_t>> polys{boundary};
    for (int i = 1; i < k; ++i)
      for (int j = 1; j < k; ++j) polys.push_back({id[i][j]});
    b.facet(polys);
    const Plc plc = Plc::build(b.in, test::no_box());
    CHECK(test::face_area(plc, 0) == doctest::Approx(k * k * std::sqrt(1.25)));
    CHECK(plc.face(0).isolated_points.size() == std::size_t((k - 1) * (k - 1)));
    CHECK(plc.face(0).boundary_segments.size() == std::size_t(4 * k));
    CHECK(plc.face_triangles(0).size() == std::size_t(2 * k * k));
    check_faces(plc);
  }
}
