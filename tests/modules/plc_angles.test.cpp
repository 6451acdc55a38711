// Plc angles: segment-segment, segment-face and face-face (dihedral) minima, overall and
// per feature, on hand-made cases with known angles and on the generated inputs (the angles they are designed with).
#include "sharpmesh/modules/plc.hpp"

#include "sharpmesh/io/read_tetgen.hpp"
#include "tests/modules/plc_fixture.hpp"
#include "tools/gen/generators.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

using namespace sharpmesh;
using sharpmesh::test::deg;
using sharpmesh::test::InputBuilder;

namespace {

double min_over(const std::vector<double>& v, std::size_t n) {
  return *std::min_element(v.begin(), v.begin() + std::ptrdiff_t(n));
}

// The per-feature arrays agree with the overall minima (the box is disjoint from the input,
// so input features see only input pairs).
void check_consistent(const Plc& plc) {
  const PlcAngles& a = plc.angles();
  REQUIRE(a.per_vertex.size() == plc.num_points());
  REQUIRE(a.per_segment.size() == plc.num_segments());
  REQUIRE(a.per_face.size() == plc.num_faces());
  CHECK(min_over(a.per_vertex, plc.num_input_points()) == doctest::Approx(a.min_overall()));
  double seg = 180, face = 180;
  for (Index s = 0; s < plc.num_segments(); ++s)
    if (!plc.segment(s).box) seg = std::min(seg, a.per_segment[s]);
  for (Index f = 0; f < plc.num_faces(); ++f)
    if (!plc.face(f).box) face = std::min(face, a.per_face[f]);
  if (plc.num_segments() > 12) CHECK(seg == doctest::Approx(a.min_overall()));
  if (plc.num_faces() > 6)
    CHECK(face == doctest::Approx(std::min(a.min_segment_face, a.min_face_face)));
  for (Index v = plc.num_input_points(); v < plc.num_points(); ++v)
    CHECK(a.per_vertex[v] == doctest::Approx(90));
}

// Square (0,0,0),(1,0,0),(1,1,0),(0,1,0) and a second unit square hinged on its edge
// x = 0..1, y = 0, at dihedral angle theta (degrees).
PlcInput hinge(double theta) {
  InputBuilder b;
  auto sq = b.square(0, 0, 0, 1);
  const double t = theta * std::numbers::pi / 180;
  const Index p = b.point(1, std::cos(t), std::sin(t)), q = b.point(0, std::cos(t), std::sin(t));
  b.facet({sq});
  b.facet({{sq[0], sq[1], p, q}});
  return b.in;
}

}  // namespace

TEST_CASE("pyramid: dihedral atan(2), apex segments acos(2/3), lateral edge to base") {
  InputBuilder b;
  auto base = b.square(0, 0, 0, 1);
  const Index apex = b.point(0.5, 0.5, 1);
  b.facet({base});
  for (int i = 0; i < 4; ++i) b.facet({{base[i], base[(i + 1) % 4], apex}});
  const Plc plc = Plc::build(b.in);
  const PlcAngles& a = plc.angles();
  CHECK(a.min_face_face == doctest::Approx(deg(std::atan(2.0))));
  CHECK(a.min_segment_segment == doctest::Approx(deg(std::acos(2.0 / 3))));
  CHECK(a.min_segment_face == doctest::Approx(deg(std::asin(1 / std::sqrt(1.5)))));
  CHECK(a.min_overall() == doctest::Approx(deg(std::acos(2.0 / 3))));
  CHECK(a.per_face[0] == doctest::Approx(deg(std::asin(1 / std::sqrt(1.5)))));  // base
  check_consistent(plc);
}

TEST_CASE("hinged squares: the dihedral angle, and the same angle between their edges") {
  for (double theta : {90.0, 30.0, 5.0, 0.5, 150.0}) {
    CAPTURE(theta);
    const Plc plc = Plc::build(hinge(theta));
    const PlcAngles& a = plc.angles();
    CHECK(a.min_face_face == doctest::Approx(theta));
    // The far edges at the hinge ends meet at theta; each lies on the other face's
    // boundary direction, so it also counts as a segment-face angle.
    CHECK(a.min_segment_segment == doctest::Approx(std::min(theta, 90.0)));
    CHECK(a.min_segment_face == doctest::Approx(theta <= 90 ? theta : 180.0));
    const Index h = plc.find_segment(0, 1);
    CHECK(a.per_segment[h] == doctest::Approx(std::min(theta, 90.0)));
    check_consistent(plc);
  }
}

TEST_CASE("a face hinged on an interior segment of another: min(theta, 180 - theta)") {
  for (double theta : {2.0, 20.0, 90.0, 160.0, 178.0}) {
    CAPTURE(theta);
    InputBuilder b;
    auto sq = b.square(-1, -1, 0, 3);
    const Index u = b.point(0, 0, 0), w = b.point(1, 0, 0);
    const double t = theta * std::numbers::pi / 180;
    const Index p = b.point(1, 0.5 * std::cos(t), 0.5 * std::sin(t));
    const Index q = b.point(0, 0.5 * std::cos(t), 0.5 * std::sin(t));
    b.facet({sq, {u, w}});
    b.facet({{u, w, p, q}});
    const Plc plc = Plc::build(b.in);
    const double expect = std::min(theta, 180 - theta);
    CHECK(plc.angles().min_face_face == doctest::Approx(expect));
    CHECK(plc.angles().min_segment_face == doctest::Approx(expect));
    CHECK(plc.angles().per_segment[plc.find_segment(u, w)] == doctest::Approx(expect));
    check_consistent(plc);
  }
}

TEST_CASE("coplanar faces on opposite sides of a shared segment: 180") {
  InputBuilder b;
  auto s1 = b.square(0, 0, 0, 1);
  const Index a = b.point(2, 0, 0), c = b.point(2, 1, 0);
  b.facet({s1});
  b.facet({{s1[1], a, c, s1[2]}});
  const Plc plc = Plc::build(b.in);
  CHECK(plc.angles().min_face_face == doctest::Approx(180));
  CHECK(plc.angles().min_segment_segment == doctest::Approx(90));
  CHECK(plc.angles().min_segment_face == doctest::Approx(180));  // no segment leaves a face
}

TEST_CASE("a segment ending at an isolated point of a face: its angle to the plane") {
  for (double alpha : {90.0, 45.0, 3.0, 0.1}) {
    CAPTURE(alpha);
    InputBuilder b;
    auto sq = b.square(-1, -1, 0, 2);
    const Index o = b.point(0, 0, 0);
    b.facet({sq, {o}});
    const double t = alpha * std::numbers::pi / 180;
    const Index x = b.point(0.7 * std::cos(t), 0, 0.7 * std::sin(t));
    b.segment(o, x);
    const Plc plc = Plc::build(b.in);
    CHECK(plc.face(0).isolated_points.size() == 1);
    CHECK(plc.angles().min_segment_face == doctest::Approx(alpha));
    CHECK(plc.angles().per_vertex[o] == doctest::Approx(alpha));
    CHECK(plc.angles().min_segment_segment == doctest::Approx(90));  // only the square's corners
  }
}

TEST_CASE("a segment pointing away from a face at its corner: only segment-segment angles") {
  InputBuilder b;
  auto sq = b.square(0, 0, 0, 1);
  b.facet({sq});
  const Index x = b.point(-1, -1, 1);
  b.segment(sq[0], x);
  const Plc plc = Plc::build(b.in);
  const double expect = deg(std::acos(-1 / std::sqrt(3.0)));  // to (1,0,0) and (0,1,0)
  CHECK(plc.angles().min_segment_face == doctest::Approx(180));
  CHECK(plc.angles().per_segment[plc.find_segment(sq[0], x)] == doctest::Approx(expect));
  // Leaning over the face instead: the projection points into it.
  b.in.points[x] = Vec3(1, 1, 1);
  const Plc over = Plc::build(b.in);
  CHECK(over.angles().min_segment_face == doctest::Approx(deg(std::atan(1 / std::sqrt(2.0)))));
}

TEST_CASE("the generated inputs' minimum angles are as designed (tools/gen/generators.hpp)") {
  // The corpus description gives nan where no pair of that kind exists; we give 180. It also gives 90
  // segment-face for lshape_hole and coplanar_squares, which have no segment leaving a
  // face at a shared vertex (our 180).
  struct Row {
    const char* file;
    double dihedral, seg_seg, seg_face;
  };
  const Row rows[] = {
      {"pyramid", 63.4349, 48.1897, 54.7356},
      {"wheel20", 18, 18, 18},
      {"multiwheel", 22.5, 22.5, 22.5},
      {"needle", 1, 0.894425, 0.894418},
      {"fan", 180, 2.598, 3},
      {"comb", 90, 90, 90},
      {"cube_slit2deg", 2, 90, 2},
      {"cone", 63.4626, 2.51477, 63.4349},
      {"tjunction", 90, 90, 90},
      {"lshape_hole", 180, 90, 180},
      {"cube", 90, 90, 90},
      {"nested_cubes", 90, 90, 90},
      {"wheel20_nobase", 18, 18, 18},
      {"wheel12", 30, 30, 30},
      {"multiwheel_base", 22.5, 22.5, 22.5},
      {"coplanar_squares_1e-2", 180, 90, 180},
      {"coplanar_squares_1e-3", 180, 90, 180},
  };
  for (const Row& r : rows) {
    CAPTURE(r.file);
    const Plc plc = Plc::build(gen::example(r.file));
    const PlcAngles& a = plc.angles();
    CHECK(a.min_face_face == doctest::Approx(r.dihedral).epsilon(1e-5));
    CHECK(a.min_segment_segment == doctest::Approx(r.seg_seg).epsilon(1e-5));
    CHECK(a.min_segment_face == doctest::Approx(r.seg_face).epsilon(1e-5));
    check_consistent(plc);
  }
}

TEST_CASE("the per-face minimum of a wheel's spokes is the spoke spacing") {
  const Plc plc = Plc::build(gen::example("wheel20"));
  for (Index f = 0; f < plc.num_faces(); ++f) {
    if (plc.face(f).box) continue;
    const bool spoke = plc.face(f).vertices.size() == 4 && plc.face_has_vertex(f, 0);
    CAPTURE(f);
    if (spoke) CHECK(plc.angles().per_face[f] == doctest::Approx(18));
  }
}

TEST_CASE("a sliver face whose floating-point normal vanishes still measures angles") {
  // Exactly non-degenerate (orientation -eps^2), but (b - v) x (c - v) rounds to zero.
  const double eps = std::ldexp(1.0, -52);
  InputBuilder b;
  const Index v = b.point(0, 0, 0);
  b.facet({{v, b.point(1, 1 + eps, 0), b.point(1 + eps, 1 + 2 * eps, 0)}});
  const double c = std::cos(std::numbers::pi / 6) / std::sqrt(2.0), s = 0.5;
  b.segment(v, b.point(c, c, s));
  const Plc plc = Plc::build(b.in);
  CHECK(plc.face(0).normal.norm() == doctest::Approx(1));
  CHECK(std::abs(plc.face(0).normal.z()) == doctest::Approx(1));
  CHECK(plc.angles().min_segment_face == doctest::Approx(30).epsilon(1e-6));
  CHECK(plc.angles().min_segment_segment < 1e-10);  // the sliver's own corner, ~eps^2 rad
}
