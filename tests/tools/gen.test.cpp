// Generators of the paper's Section 5 inputs (tools/gen/generators.hpp): counts,
// geometry, disjointness of the multiwheel's wheels and determinism.
#include "tools/gen/generators.hpp"

#include "sharpmesh/modules/plc.hpp"

#include <doctest/doctest.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <numbers>
#include <numeric>
#include <set>
#include <utility>
#include <vector>

using namespace sharpmesh;
using sharpmesh::gen::MultiwheelOptions;
using sharpmesh::gen::WheelOptions;

namespace {

struct Counts {
  std::size_t vertices = 0, segments = 0, faces = 0;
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
