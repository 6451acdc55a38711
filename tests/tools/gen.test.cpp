// Generators of the paper's Section 5 inputs and of the controls and hard sharp cases
// (tools/gen/generators.hpp): counts, geometry, angles, disjointness of the multiwheel's
// wheels, determinism, parameter checks, `sharpmesh gen NAME`, and (where the corpus is
// present) equality with the corpus files the tests used to read.
#include "tools/gen/generators.hpp"

#include "sharpmesh/io/read_input.hpp"
#include "sharpmesh/modules/plc.hpp"
#include "tests/tools/tool_runner.hpp"

#include <doctest/doctest.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

using namespace sharpmesh;
using sharpmesh::gen::MultiwheelOptions;
using sharpmesh::gen::WheelOptions;

namespace {

struct Counts {
  std::size_t vertices = 0, segments = 0, faces = 0;
  friend bool operator==(const Counts&, const Counts&) = default;
};

// Counts as a PLC sees them: segments are the distinct polygon edges plus the standalone
// segments, faces the facets.
Counts raw_counts(const PlcInput& in) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
  for (const auto& f : in.facets) {
    for (const auto& poly : f.polygons) {
      if (poly.size() < 2) continue;
      for (std::size_t i = 0; i < poly.size(); ++i) {
        std::uint32_t a = poly[i], b = poly[(i + 1) % poly.size()];
        if (poly.size() == 2 && i == 1) break;
        edges.insert(std::minmax(a, b));
      }
    }
  }
  for (const auto& s : in.segments) edges.insert(std::minmax(s.a, s.b));
  return {in.points.size(), edges.size(), in.facets.size()};
}

// Counts of the input features of a built Plc (the enclosing box excluded).
Counts plc_counts(const Plc& plc) {
  Counts c;
  c.vertices = plc.num_input_points();
  for (const auto& s : plc.segments()) c.segments += s.box ? 0 : 1;
  for (const auto& f : plc.faces()) c.faces += f.box ? 0 : 1;
  return c;
}

bool same_bits(const PlcInput& a, const PlcInput& b) {
  if (a.points.size() != b.points.size() || a.facets.size() != b.facets.size()) return false;
  if (std::memcmp(a.points.data(), b.points.data(), a.points.size() * sizeof(PlcInput::Point)))
    return false;
  for (std::size_t i = 0; i < a.facets.size(); ++i) {
    if (a.facets[i].polygons != b.facets[i].polygons) return false;
  }
  return true;
}

// Every vertex id used by a facet is in range and each polygon has distinct vertices.
void check_indices(const PlcInput& in) {
  for (const auto& f : in.facets) {
    for (const auto& poly : f.polygons) {
      std::set<std::uint32_t> distinct(poly.begin(), poly.end());
      CHECK(distinct.size() == poly.size());
      for (auto v : poly) CHECK(v < in.points.size());
    }
  }
}

// Angle in degrees between the half-planes of two spoke rectangles (hub a-b, outer
// vertices p and q).
double spoke_angle(const PlcInput::Point& a, const PlcInput::Point& b, const PlcInput::Point& p,
                   const PlcInput::Point& q) {
  const PlcInput::Point axis = (b - a).normalized();
  PlcInput::Point u = p - a, v = q - a;
  u -= u.dot(axis) * axis;
  v -= v.dot(axis) * axis;
  return std::acos(std::clamp(u.normalized().dot(v.normalized()), -1.0, 1.0)) * 180 /
         std::numbers::pi;
}

}  // namespace

TEST_CASE("pyramid: 5 vertices, 8 segments, 5 faces; apex above the unit base") {
  const PlcInput in = gen::pyramid();
  const Counts c = raw_counts(in);
  CHECK(c.vertices == 5);
  CHECK(c.segments == 8);
  CHECK(c.faces == 5);
  check_indices(in);
  CHECK(in.points[4] == PlcInput::Point(0.5, 0.5, 1));
  // Base-side dihedral: the side (0,1,apex) has normal (0,-2,1)/sqrt 5 against the base's z.
  const PlcInput::Point n = (in.points[1] - in.points[0]).cross(in.points[4] - in.points[0]);
  const double dihedral = std::acos(std::abs(n.normalized().z())) * 180 / std::numbers::pi;
  CHECK(180 - dihedral == doctest::Approx(180 - std::atan(2.0) * 180 / std::numbers::pi));
  CHECK(std::atan(2.0) * 180 / std::numbers::pi == doctest::Approx(63.4349).epsilon(1e-5));
}

TEST_CASE("wheel: counts 2K+2(+4) / 3K+1(+4) / K(+1), spokes 360/K apart, base 0.01 below") {
  SUBCASE("the paper's 20 spokes with base: 46 / 65 / 21 like corpus wheel20.poly") {
    const PlcInput in = gen::wheel();
    const Counts c = raw_counts(in);
    CHECK(c.vertices == 46);
    CHECK(c.segments == 65);
    CHECK(c.faces == 21);
    check_indices(in);
    // Hub (0,0,0)-(0,0,1); spokes of radius 1 at 18 degree steps; base 2.5 x 2.5 at -0.01.
    CHECK(in.points[0] == PlcInput::Point(0, 0, 0));
    CHECK(in.points[1] == PlcInput::Point(0, 0, 1));
    for (int j = 0; j < 20; ++j) {
      const auto& low = in.points[2 + 2 * j];
      const auto& high = in.points[3 + 2 * j];
      CHECK(low.z() == 0);
      CHECK(high.z() == doctest::Approx(1));
      CHECK(std::hypot(low.x(), low.y()) == doctest::Approx(1));
      CHECK(std::atan2(low.y(), low.x()) * 180 / std::numbers::pi ==
            doctest::Approx(j <= 10 ? 18.0 * j : 18.0 * j - 360).epsilon(1e-12));
      CHECK(in.facets[j].polygons ==
            std::vector<std::vector<std::uint32_t>>{
                {0, std::uint32_t(2 + 2 * j), std::uint32_t(3 + 2 * j), 1}});
    }
    for (int k = 42; k < 46; ++k) {
      CHECK(in.points[k].z() == doctest::Approx(-0.01));
      CHECK(std::abs(in.points[k].x()) == doctest::Approx(1.25));
      CHECK(std::abs(in.points[k].y()) == doctest::Approx(1.25));
    }
    CHECK(spoke_angle(in.points[0], in.points[1], in.points[2], in.points[4]) ==
          doctest::Approx(18));
  }
  SUBCASE("without base: 42 / 61 / 20 like corpus wheel20_nobase.poly") {
    const Counts c = raw_counts(gen::wheel({.spokes = 20, .base = false}));
    CHECK(c.vertices == 42);
    CHECK(c.segments == 61);
    CHECK(c.faces == 20);
  }
  SUBCASE("12 spokes: 30 / 41 / 13 like corpus wheel12.poly") {
    const Counts c = raw_counts(gen::wheel({.spokes = 12}));
    CHECK(c.vertices == 30);
    CHECK(c.segments == 41);
    CHECK(c.faces == 13);
  }
  SUBCASE("fewer than one spoke is refused") {
    CHECK_THROWS_AS(gen::wheel({.spokes = 0}), std::invalid_argument);
  }
}

TEST_CASE("multiwheel spoke counts: 100 wheels, 3..16 spokes, 678 in all, both extremes") {
  for (std::uint64_t seed : {2008ULL, 0ULL, 1ULL, 42ULL, 123456789ULL}) {
    CAPTURE(seed);
    const std::vector<int> k = gen::multiwheel_spoke_counts(seed);
    REQUIRE(k.size() == 100);
    CHECK(std::accumulate(k.begin(), k.end(), 0) == 678);
    CHECK(*std::min_element(k.begin(), k.end()) == 3);
    CHECK(*std::max_element(k.begin(), k.end()) == 16);
    CHECK(k == gen::multiwheel_spoke_counts(seed));
  }
  CHECK(gen::multiwheel_spoke_counts(1) != gen::multiwheel_spoke_counts(2));
}

TEST_CASE("multiwheel: the paper's Table 1 counts, disjoint wheels, deterministic") {
  const PlcInput in = gen::multiwheel();
  const Counts c = raw_counts(in);
  CHECK(c.vertices == 1556);
  CHECK(c.segments == 2134);
  CHECK(c.faces == 678);
  check_indices(in);

  // Recover the wheels from the facets (hub = first and last vertex of a spoke) and check
  // their spoke counts, even spacing and pairwise disjoint bounding spheres.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> wheels;
  for (const auto& f : in.facets) {
    REQUIRE(f.polygons.size() == 1);
    const auto& p = f.polygons[0];
    REQUIRE(p.size() == 4);
    wheels[{p[0], p[3]}].push_back(p[1]);
  }
  REQUIRE(wheels.size() == 100);
  const std::vector<int> expected = gen::multiwheel_spoke_counts(gen::kDefaultSeed);
  std::vector<int> got;
  struct Sphere {
    PlcInput::Point centre;
    double radius;
  };
  std::vector<Sphere> spheres;
  for (const auto& [hub, outer] : wheels) {
    got.push_back(static_cast<int>(outer.size()));
    const auto& a = in.points[hub.first];
    const auto& b = in.points[hub.second];
    const double step = 360.0 / static_cast<double>(outer.size());
    CHECK(spoke_angle(a, b, in.points[outer[0]], in.points[outer[1]]) ==
          doctest::Approx(step).epsilon(1e-9));
    const PlcInput::Point centre = (a + b) / 2;
    double r = 0;
    for (auto v : outer) {
      r = std::max(r, (in.points[v] - centre).norm());
      r = std::max(r, (in.points[v + 1] - centre).norm());
    }
    spheres.push_back({centre, r});
    for (auto v : outer) {
      for (int d = 0; d < 3; ++d) {
        CHECK(in.points[v][d] >= 0);
        CHECK(in.points[v][d] <= 12);
      }
    }
  }
  std::vector<int> sorted_expected = expected;
  std::sort(sorted_expected.begin(), sorted_expected.end());
  std::sort(got.begin(), got.end());
  CHECK(got == sorted_expected);
  int overlaps = 0;
  for (std::size_t i = 0; i < spheres.size(); ++i) {
    for (std::size_t j = i + 1; j < spheres.size(); ++j) {
      if ((spheres[i].centre - spheres[j].centre).norm() <= spheres[i].radius + spheres[j].radius) {
        ++overlaps;
      }
    }
  }
  CHECK(overlaps == 0);

  SUBCASE("same seed, same bits; another seed, another input") {
    CHECK(same_bits(in, gen::multiwheel()));
    CHECK(same_bits(gen::multiwheel({.seed = 7}), gen::multiwheel({.seed = 7})));
    CHECK_FALSE(same_bits(in, gen::multiwheel({.seed = 7})));
  }
  SUBCASE("with base faces: 1956 / 2534 / 778 like corpus multiwheel_base.poly") {
    const Counts cb = raw_counts(gen::multiwheel({.seed = gen::kDefaultSeed, .bases = true}));
    CHECK(cb.vertices == 1956);
    CHECK(cb.segments == 2534);
    CHECK(cb.faces == 778);
  }
}

TEST_CASE("Plc::build accepts every generated input, with the expected counts and angles") {
  const double atan2_deg = std::atan(2.0) * 180 / std::numbers::pi;  // 63.4349
  SUBCASE("pyramid: base-side dihedral atan 2 = 63.43 deg, the smallest angles of the corpus") {
    const Plc plc = Plc::build(gen::pyramid());
    const Counts c = plc_counts(plc);
    CHECK(c.vertices == 5);
    CHECK(c.segments == 8);
    CHECK(c.faces == 5);
    const PlcAngles& a = plc.angles();
    CHECK(a.min_face_face == doctest::Approx(atan2_deg).epsilon(1e-9));
    CHECK(a.min_face_face == doctest::Approx(63.4349).epsilon(1e-5));
    CHECK(a.min_segment_segment == doctest::Approx(48.1897).epsilon(1e-5));  // acos(2/3)
    CHECK(a.min_segment_face == doctest::Approx(54.7356).epsilon(1e-5));     // asin(sqrt(2/3))
    // Each base edge's smallest angle is its base-side dihedral (< 90: it needs a collar).
    int base_edges = 0;
    for (Index s = 0; s < plc.num_segments(); ++s) {
      const PlcSegment& seg = plc.segment(s);
      if (seg.box || plc.point(seg.a).z() != 0 || plc.point(seg.b).z() != 0) continue;
      ++base_edges;
      CHECK(plc.angles().per_segment.at(s) == doctest::Approx(atan2_deg).epsilon(1e-9));
    }
    CHECK(base_edges == 4);
  }
  SUBCASE("wheel: 46 / 65 / 21, every smallest angle 18 deg") {
    const Plc plc = Plc::build(gen::wheel());
    const Counts c = plc_counts(plc);
    CHECK(c.vertices == 46);
    CHECK(c.segments == 65);
    CHECK(c.faces == 21);
    CHECK(plc.angles().min_face_face == doctest::Approx(18).epsilon(1e-9));
    CHECK(plc.angles().min_segment_segment == doctest::Approx(18).epsilon(1e-9));
    CHECK(plc.angles().min_overall() == doctest::Approx(18).epsilon(1e-9));
    // The hub segment carries the 18 degree dihedrals; the base face is disjoint from the
    // wheel, so no angle involves it.
    const Index hub = plc.find_segment(0, 1);
    REQUIRE(hub != kNoIndex);
    CHECK(plc.angles().per_segment.at(hub) == doctest::Approx(18).epsilon(1e-9));
    CHECK(plc.faces_of_segment(hub).size() == 20);
    int bases = 0;
    for (Index f = 0; f < plc.num_faces(); ++f) {
      if (plc.face(f).box || plc.face(f).facet != 20) continue;
      ++bases;
      CHECK(plc.angles().per_face.at(f) == 180);
      CHECK(plc.disjoint({FeatureDim::face, f}, {FeatureDim::segment, hub}));
    }
    CHECK(bases == 1);
  }
  SUBCASE("wheel with 7 spokes, no base: dihedral 360/7") {
    const Plc plc = Plc::build(gen::wheel({.spokes = 7, .base = false}));
    const Counts c = plc_counts(plc);
    CHECK(c.vertices == 16);
    CHECK(c.segments == 22);
    CHECK(c.faces == 7);
    CHECK(plc.angles().min_face_face == doctest::Approx(360.0 / 7).epsilon(1e-9));
  }
  SUBCASE("multiwheel: the paper's 1556 / 2134 / 678, smallest dihedral 360/16 = 22.5 deg") {
    for (std::uint64_t seed : {gen::kDefaultSeed, std::uint64_t{1}}) {
      CAPTURE(seed);
      const Plc plc = Plc::build(gen::multiwheel({.seed = seed}));
      const Counts c = plc_counts(plc);
      CHECK(c.vertices == 1556);
      CHECK(c.segments == 2134);
      CHECK(c.faces == 678);
      CHECK(plc.angles().min_face_face == doctest::Approx(22.5).epsilon(1e-9));
    }
  }
  SUBCASE("multiwheel with bases: 1956 / 2534 / 778") {
    const Plc plc = Plc::build(gen::multiwheel({.seed = gen::kDefaultSeed, .bases = true}));
    const Counts c = plc_counts(plc);
    CHECK(c.vertices == 1956);
    CHECK(c.segments == 2534);
    CHECK(c.faces == 778);
  }
}

namespace {

// One named example with its counts and smallest angles, as tabulated for the corpus
// files these inputs replace, in the project's conventions (tests/modules/
// plc_angles.test.cpp): 180 where no pair of that kind exists (the table: nan), and 180
// segment-face for lshape_hole and the coplanar squares, which have no segment leaving a
// face at a shared vertex (the table: 90).
struct ExampleRow {
  const char* name;
  Counts counts;
  double face_face, segment_segment, segment_face;
};

const ExampleRow kExampleRows[] = {
    {"pyramid", {5, 8, 5}, 63.4349, 48.1897, 54.7356},
    {"cube", {8, 12, 6}, 90, 90, 90},
    {"nested_cubes", {16, 24, 12}, 90, 90, 90},
    {"tjunction", {12, 16, 7}, 90, 90, 90},
    {"needle", {4, 6, 4}, 1, 0.894425, 0.894418},
    {"fan", {21, 30, 10}, 180, 2.598, 3},
    {"comb", {36, 36, 9}, 90, 90, 90},
    {"cube_slit2deg", {12, 16, 7}, 2, 90, 2},
    {"cone", {65, 128, 65}, 63.4626, 2.51477, 63.4349},
    {"coplanar_squares_1e-2", {8, 8, 2}, 180, 90, 180},
    {"coplanar_squares_1e-3", {8, 8, 2}, 180, 90, 180},
    {"lshape_hole", {10, 10, 1}, 180, 90, 180},
    {"wheel12", {30, 41, 13}, 30, 30, 30},
    {"wheel20", {46, 65, 21}, 18, 18, 18},
    {"wheel20_nobase", {42, 61, 20}, 18, 18, 18},
    {"multiwheel", {1556, 2134, 678}, 22.5, 22.5, 22.5},
    {"multiwheel_base", {1956, 2534, 778}, 22.5, 22.5, 22.5},
};

// `a` is `b` up to a rotation of the vertex cycle.
bool same_cycle(const std::vector<std::uint32_t>& a, const std::vector<std::uint32_t>& b) {
  if (a.size() != b.size()) return false;
  const std::size_t n = a.size();
  for (std::size_t r = 0; r < std::max<std::size_t>(n, 1); ++r) {
    bool same = true;
    for (std::size_t i = 0; i < n && same; ++i) same = a[(i + r) % n] == b[i];
    if (same) return true;
  }
  return false;
}

bool same_bits(const Vec3& a, const Vec3& b) {
  return std::memcmp(a.data(), b.data(), sizeof(Vec3)) == 0;
}

// The segments of `ids` of `plc` as sorted endpoint pairs.
std::set<std::pair<Index, Index>> endpoints(const Plc& plc, const std::vector<Index>& ids) {
  std::set<std::pair<Index, Index>> out;
  for (Index s : ids) out.insert({plc.segment(s).a, plc.segment(s).b});
  return out;
}

}  // namespace

TEST_CASE("example_names: the documented names, each built with the README's counts and angles") {
  SUBCASE("every name builds, with the README's counts and smallest angles") {
    std::vector<std::string> expected;
    for (const ExampleRow& r : kExampleRows) expected.emplace_back(r.name);
    CHECK(gen::example_names() == expected);
    for (const ExampleRow& r : kExampleRows) {
      CAPTURE(r.name);
      const PlcInput in = gen::example(r.name);
      CHECK(in.source == "gen:" + std::string(r.name));
      check_indices(in);
      CHECK(raw_counts(in) == r.counts);
      const Plc plc = Plc::build(in);  // throws (and fails the case) if the input is invalid
      const Counts c = plc_counts(plc);
      CHECK(c.vertices == r.counts.vertices);
      CHECK(c.segments == r.counts.segments);
      CHECK(c.faces == r.counts.faces);
      const PlcAngles& a = plc.angles();
      CHECK(a.min_face_face == doctest::Approx(r.face_face).epsilon(1e-5));
      CHECK(a.min_segment_segment == doctest::Approx(r.segment_segment).epsilon(1e-5));
      CHECK(a.min_segment_face == doctest::Approx(r.segment_face).epsilon(1e-5));
    }
  }
  SUBCASE("the wheels and multiwheels by name are the parametric generators' inputs") {
    CHECK(same_bits(gen::example("wheel12"), gen::wheel({.spokes = 12, .base = true})));
    CHECK(same_bits(gen::example("wheel20"), gen::wheel()));
    CHECK(same_bits(gen::example("wheel20_nobase"), gen::wheel({.spokes = 20, .base = false})));
    CHECK(same_bits(gen::example("multiwheel"), gen::multiwheel()));
    CHECK(same_bits(gen::example("multiwheel_base"), gen::multiwheel({.bases = true})));
  }
  SUBCASE("an unknown name is refused, naming it and the known ones") {
    CHECK_THROWS_AS(gen::example("wheel"), std::invalid_argument);
    try {
      (void)gen::example("cylinder");
      FAIL("no exception");
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      CHECK(what.find("'cylinder'") != std::string::npos);
      for (const std::string& name : gen::example_names()) {
        CHECK(what.find(name) != std::string::npos);
      }
    }
  }
}

TEST_CASE("the controls and sharp cases: geometry of the defaults") {
  SUBCASE("needle: D = (0.5, cos 1 deg, sin 1 deg), faces ABC and ABD at 1 deg along AB") {
    const PlcInput in = gen::needle();
    const double a = 1 * (std::numbers::pi / 180);
    CHECK(in.points[3] == PlcInput::Point(0.5, std::cos(a), std::sin(a)));
    const Plc plc = Plc::build(in);
    CHECK(plc.angles().per_segment.at(plc.find_segment(0, 1)) == doctest::Approx(1));
  }
  SUBCASE("fan: triangle k at azimuth 3k deg, its outer vertices at polar 60 and 90 deg") {
    const PlcInput in = gen::fan();
    for (int k = 0; k < 10; ++k) {
      const auto& p = in.points[1 + 2 * k];
      const auto& q = in.points[2 + 2 * k];
      CHECK(p.norm() == doctest::Approx(1));
      CHECK(q.norm() == doctest::Approx(1));
      CHECK(p.z() == doctest::Approx(0.5));
      CHECK(q.z() == doctest::Approx(0).epsilon(1e-15));
      CHECK(std::atan2(p.y(), p.x()) * 180 / std::numbers::pi == doctest::Approx(3.0 * k));
      CHECK(std::atan2(q.y(), q.x()) * 180 / std::numbers::pi == doctest::Approx(3.0 * k));
      CHECK(in.facets[k].polygons == std::vector<std::vector<std::uint32_t>>{
                                         {0, std::uint32_t(1 + 2 * k), std::uint32_t(2 + 2 * k)}});
    }
  }
  SUBCASE("comb: 8 plates 0.01 apart about x = 0.5, their bottom edges in the base facet") {
    const PlcInput in = gen::comb();
    REQUIRE(in.facets.size() == 9);
    REQUIRE(in.facets[8].polygons.size() == 9);
    for (int k = 0; k < 8; ++k) {
      CHECK(in.points[4 + 4 * k].x() == doctest::Approx(0.465 + 0.01 * k));
      CHECK(in.facets[8].polygons[1 + k] ==
            std::vector<std::uint32_t>{std::uint32_t(4 + 4 * k), std::uint32_t(5 + 4 * k)});
    }
    const Plc plc = Plc::build(in);
    CHECK(plc.face(8).interior_segments.size() == 8);
  }
  SUBCASE("tjunction and cube_slit: the edge inside the cube's top or bottom face") {
    const Plc t = Plc::build(gen::tjunction());
    CHECK(t.face(1).interior_segments.size() == 1);
    CHECK(t.angles().per_segment.at(t.find_segment(0, 1)) == doctest::Approx(90));
    const Plc s = Plc::build(gen::cube_slit());
    CHECK(s.face(0).interior_segments.size() == 1);
    CHECK(s.angles().per_segment.at(s.find_segment(0, 1)) == doctest::Approx(2));
    CHECK(s.point(2).x() == 0.3 + 0.5 * std::cos(2 * (std::numbers::pi / 180)));
  }
  SUBCASE("cone: base vertices 0.5 (cos, sin)(2 pi k/64) at z = 0, apex (0, 0, 1)") {
    const PlcInput in = gen::cone();
    CHECK(in.points[0] == PlcInput::Point(0, 0, 1));
    for (int k = 0; k < 64; ++k) {
      const double a = 2 * std::numbers::pi * k / 64;
      CHECK(in.points[1 + k] == PlcInput::Point(0.5 * std::cos(a), 0.5 * std::sin(a), 0));
    }
    CHECK(in.facets[0].polygons[0].size() == 64);
  }
  SUBCASE("lshape_hole: one facet, the L and the hole loop, the hole point inside it") {
    const PlcInput in = gen::lshape_hole();
    REQUIRE(in.facets.size() == 1);
    CHECK(in.facets[0].polygons.size() == 2);
    CHECK(in.facets[0].holes == std::vector<PlcInput::Point>{{0.5, 0.5, 0}});
    const Plc plc = Plc::build(in);
    CHECK(plc.face(0).loops.size() == 2);
  }
  SUBCASE("coplanar squares: the gap and the (0.25, 0.25) offset") {
    const PlcInput in = gen::coplanar_squares(1e-3);
    for (int k = 0; k < 4; ++k) {
      CHECK(in.points[4 + k] - in.points[k] == PlcInput::Point(0.25, 0.25, 1e-3));
    }
  }
}

TEST_CASE("parametric generators: other parameters, and out-of-range ones refused") {
  SUBCASE("other parameters give the expected counts and angles") {
    CHECK(Plc::build(gen::needle(5)).angles().min_face_face == doctest::Approx(5));
    CHECK(Plc::build(gen::fan(4, 20)).angles().min_segment_face == doctest::Approx(20));
    CHECK(raw_counts(gen::fan(4, 20)) == Counts{9, 12, 4});
    CHECK(raw_counts(gen::fan(1, 360)) == Counts{3, 3, 1});
    CHECK(raw_counts(gen::comb(3, 0.1)) == Counts{16, 16, 4});
    CHECK(Plc::build(gen::comb(3, 0.1)).angles().min_face_face == doctest::Approx(90));
    CHECK(Plc::build(gen::cube_slit(30)).angles().min_face_face == doctest::Approx(30));
    CHECK(Plc::build(gen::cube_slit(120)).angles().min_face_face == doctest::Approx(60));
    CHECK(raw_counts(gen::cone(3)) == Counts{4, 6, 4});
    CHECK(plc_counts(Plc::build(gen::cone(8))) == Counts{9, 16, 9});
    CHECK(plc_counts(Plc::build(gen::coplanar_squares(0.5))) == Counts{8, 8, 2});
  }
  SUBCASE("out of range") {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    CHECK_THROWS_AS(gen::needle(0), std::invalid_argument);
    CHECK_THROWS_AS(gen::needle(180), std::invalid_argument);
    CHECK_THROWS_AS(gen::needle(-1), std::invalid_argument);
    CHECK_THROWS_AS(gen::needle(nan), std::invalid_argument);
    CHECK_THROWS_AS(gen::fan(0), std::invalid_argument);
    CHECK_THROWS_AS(gen::fan(10, 0), std::invalid_argument);
    CHECK_THROWS_AS(gen::fan(10, 40), std::invalid_argument);  // past one turn
    CHECK_THROWS_AS(gen::fan(10, nan), std::invalid_argument);
    CHECK_THROWS_AS(gen::comb(0), std::invalid_argument);
    CHECK_THROWS_AS(gen::comb(8, 0), std::invalid_argument);
    CHECK_THROWS_AS(gen::comb(8, 0.5), std::invalid_argument);  // wider than the base
    CHECK_THROWS_AS(gen::cube_slit(0), std::invalid_argument);
    CHECK_THROWS_AS(gen::cube_slit(130), std::invalid_argument);  // leaves the cube
    CHECK_THROWS_AS(gen::cube_slit(nan), std::invalid_argument);
    CHECK_THROWS_AS(gen::cone(2), std::invalid_argument);
    CHECK_THROWS_AS(gen::coplanar_squares(0), std::invalid_argument);
    CHECK_THROWS_AS(gen::coplanar_squares(-0.01), std::invalid_argument);
    CHECK_THROWS_AS(gen::coplanar_squares(nan), std::invalid_argument);
  }
}

TEST_CASE("the generated inputs equal the corpus files the tests used to read" *
          doctest::test_suite("needs:corpus")) {
  // Same points (bit-identical where the formulas round alike: reported), same facets
  // (as polygons, up to a rotation of the cycle) after Plc::build of both, so the mesh
  // results the tests assert carry over. The multiwheels come from another random
  // generator: only their counts are compared.
  std::vector<std::string> bitwise, close;
  for (const ExampleRow& r : kExampleRows) {
    CAPTURE(r.name);
    const std::string file = std::string(SHARPMESH_CORPUS_DIR) + "/generated/" + r.name + ".poly";
    REQUIRE(std::filesystem::exists(file));
    const PlcInput theirs_in = read_input(file);
    const PlcInput ours_in = gen::example(r.name);
    const Plc theirs = Plc::build(theirs_in);
    const Plc ours = Plc::build(ours_in);
    CHECK(plc_counts(ours) == plc_counts(theirs));
    if (std::string_view(r.name).starts_with("multiwheel")) continue;

    REQUIRE(ours.num_input_points() == theirs.num_input_points());
    double scale = 0;
    for (Index v = 0; v < theirs.num_input_points(); ++v) {
      scale = std::max(scale, theirs.point(v).cwiseAbs().maxCoeff());
    }
    bool identical = true;
    double worst = 0;
    for (Index v = 0; v < ours.num_input_points(); ++v) {
      identical = identical && same_bits(ours.point(v), theirs.point(v));
      worst = std::max(worst, (ours.point(v) - theirs.point(v)).cwiseAbs().maxCoeff());
    }
    CHECK(worst <= 1e-15 * scale);
    if (identical) {
      bitwise.emplace_back(r.name);
    } else {
      std::ostringstream item;
      item << r.name << " (" << std::scientific << worst << ")";
      close.push_back(item.str());
    }

    // The raw facets: polygons in order (up to rotation) and hole points.
    REQUIRE(ours_in.facets.size() == theirs_in.facets.size());
    for (std::size_t f = 0; f < ours_in.facets.size(); ++f) {
      CAPTURE(f);
      const auto& a = ours_in.facets[f];
      const auto& b = theirs_in.facets[f];
      REQUIRE(a.polygons.size() == b.polygons.size());
      for (std::size_t p = 0; p < a.polygons.size(); ++p) {
        CHECK(same_cycle(a.polygons[p], b.polygons[p]));
      }
      CHECK(a.holes == b.holes);
      CHECK(a.marker == b.marker);
    }
    // The built faces: loops, interior segments, isolated points, markers.
    REQUIRE(ours.num_faces() == theirs.num_faces());
    for (Index f = 0; f < ours.num_faces(); ++f) {
      CAPTURE(f);
      const PlcFace& a = ours.face(f);
      const PlcFace& b = theirs.face(f);
      REQUIRE(a.loops.size() == b.loops.size());
      for (std::size_t l = 0; l < a.loops.size(); ++l) CHECK(same_cycle(a.loops[l], b.loops[l]));
      CHECK(endpoints(ours, a.interior_segments) == endpoints(theirs, b.interior_segments));
      CHECK(a.isolated_points == b.isolated_points);
      CHECK(a.marker == b.marker);
      CHECK(a.facet == b.facet);
    }
  }
  std::string report = "bit-identical to the corpus:";
  for (const std::string& n : bitwise) report += " " + n;
  report += "; within 1e-15 (largest difference):";
  for (const std::string& n : close) report += " " + n;
  if (close.empty()) report += " none";
  MESSAGE(report);
}

TEST_CASE("sharpmesh gen NAME writes every named example; it reads back as the generator's") {
  using namespace sharpmesh::tool_test;
  SUBCASE("every name") {
    for (const ExampleRow& r : kExampleRows) {
      CAPTURE(r.name);
      const fs::path file = scratch() / (std::string("named-") + r.name + ".poly");
      const Result run_result = run("gen " + std::string(r.name) + " -o " + quote(file));
      CHECK(run_result.code == 0);
      CHECK(run_result.err == "");
      CHECK(contains(run_result.out, "wrote " + file.string() + ": " + r.name));
      REQUIRE(fs::exists(file));
      const PlcInput back = read_input(file.string());
      const Plc plc = Plc::build(back);
      CHECK(plc_counts(plc) == r.counts);
      // 17 significant digits round-trip: the file holds the generator's very points.
      const PlcInput in = gen::example(r.name);
      REQUIRE(back.points.size() == in.points.size());
      for (std::size_t v = 0; v < in.points.size(); ++v)
        CHECK(same_bits(back.points[v], in.points[v]));
    }
  }
  SUBCASE("parameters of the parametric examples") {
    const fs::path file = scratch() / "named-param.poly";
    REQUIRE(run("gen needle --angle 5 -o " + quote(file)).code == 0);
    CHECK(Plc::build(read_input(file.string())).angles().min_face_face == doctest::Approx(5));
    REQUIRE(run("gen fan --count 4 --angle 20 -o " + quote(file)).code == 0);
    CHECK(raw_counts(read_input(file.string())) == Counts{9, 12, 4});
    REQUIRE(run("gen fan --count 4 -o " + quote(file)).code == 0);
    CHECK(Plc::build(read_input(file.string())).angles().min_segment_face == doctest::Approx(3));
    REQUIRE(run("gen comb --count 3 -o " + quote(file)).code == 0);
    CHECK(raw_counts(read_input(file.string())) == Counts{16, 16, 4});
    REQUIRE(run("gen cube_slit2deg --angle 30 -o " + quote(file)).code == 0);
    CHECK(Plc::build(read_input(file.string())).angles().min_face_face == doctest::Approx(30));
    REQUIRE(run("gen cone --count 8 -o " + quote(file)).code == 0);
    CHECK(raw_counts(read_input(file.string())) == Counts{9, 16, 9});
    REQUIRE(run("gen multiwheel_base --seed 7 -o " + quote(file)).code == 0);
    CHECK(raw_counts(read_input(file.string())) == Counts{1956, 2534, 778});
  }
  SUBCASE("options of other examples and out-of-range parameters are usage errors") {
    const fs::path file = scratch() / "named-refused.poly";
    for (const std::string& args :
         {std::string("gen cube --angle 3"), std::string("gen cone --angle 3"),
          std::string("gen needle --count 3"), std::string("gen wheel12 --spokes 3"),
          std::string("gen multiwheel_base --bases"), std::string("gen fan --angle 40"),
          std::string("gen needle --angle 180"), std::string("gen cube_slit2deg --angle 0"),
          std::string("gen cone --count 2"), std::string("gen comb --count 0"),
          std::string("gen cylinder")}) {
      CAPTURE(args);
      const Result bad = run(args + " -o " + quote(file));
      CHECK(bad.code == 2);
      CHECK(bad.err.rfind("sharpmesh: error: ", 0) == 0);
    }
    CHECK_FALSE(fs::exists(file));
  }
  SUBCASE("the help lists every name") {
    const Result help = run("gen --help");
    CHECK(help.code == 0);
    for (const std::string& name : gen::example_names()) CHECK(contains(help.out, name));
    CHECK(contains(help.out, "wheel"));
  }
}
