// The smallest distance between disjoint input features (modules/feature_gap.hpp): known
// values on the generated inputs, and agreement with a brute-force minimum over all pairs
// of points sampled densely on the features.
#include "sharpmesh/modules/feature_gap.hpp"

#include "tools/gen/generators.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

using namespace sharpmesh;

TEST_CASE("the gap of the generated inputs") {
  struct Row {
    const char* name;
    double gap;
  };
  const double deg = std::numbers::pi / 180;
  for (const Row& r : {Row{"cube", 1.0}, Row{"nested_cubes", 0.5}, Row{"tjunction", 0.25},
                       Row{"comb", 0.01}, Row{"coplanar_squares_1e-3", 0.001},
                       Row{"coplanar_squares_1e-2", 0.01},
                       // The slit's far edge, 0.5 from the hinge, rises 2 degrees.
                       Row{"cube_slit2deg", 0.5 * std::sin(2 * deg)}}) {
    CAPTURE(std::string(r.name));
    CHECK(feature_gap(Plc::build(gen::example(r.name))) == doctest::Approx(r.gap).epsilon(1e-9));
  }
  // The needle: C = (0.5, 1, 0) lies sin(1 deg) from the plane of ABD, and a little nearer
  // to the segments AD and BD, which end at D, 2 sin(0.5 deg) from C.
  const double g = feature_gap(Plc::build(gen::needle()));
  CHECK(g < std::sin(1 * deg));
  CHECK(g > 0.999 * std::sin(1 * deg));
}

TEST_CASE("a lone face or segment has no disjoint pair: the gap is the diagonal") {
  PlcInput in;
  in.points = {{0, 0, 0}, {3, 0, 0}, {3, 4, 0}};
  PlcInput::Facet f;
  f.polygons = {{0, 1, 2}};
  in.facets.push_back(f);
  const Plc plc = Plc::build(in);
  // Vertices are disjoint from each other, and from the opposite segment: 3 -> 2.4.
  CHECK(feature_gap(plc) == doctest::Approx(2.4));
}

namespace {

// Points sampled on the input features (vertices, segments, face triangles), each with its
// feature, and the largest distance from a point of a feature to its nearest sample.
struct Samples {
  std::vector<std::pair<FeatureRef, Vec3>> points;
  double spacing = 0;
};

Samples sample(const Plc& plc, int n) {
  Samples out;
  for (Index v = 0; v < plc.num_input_points(); ++v)
    out.points.push_back({{FeatureDim::vertex, v}, plc.point(v)});
  for (Index s = 0; s < plc.num_segments(); ++s) {
    if (plc.segment(s).box) continue;
    const Vec3 a = plc.point(plc.segment(s).a), b = plc.point(plc.segment(s).b);
    for (int i = 0; i <= n; ++i) out.points.push_back({{FeatureDim::segment, s}, a + (b - a) * i / n});
    out.spacing = std::max(out.spacing, (b - a).norm() / n);
  }
  for (Index f = 0; f < plc.num_faces(); ++f) {
    if (plc.face(f).box) continue;
    for (const auto& t : plc.face_triangles(f)) {
      const Vec3 a = plc.point(t[0]), b = plc.point(t[1]), c = plc.point(t[2]);
      for (int i = 0; i <= n; ++i)
        for (int j = 0; i + j <= n; ++j)
          out.points.push_back({{FeatureDim::face, f}, a + (b - a) * i / n + (c - a) * j / n});
      out.spacing = std::max({out.spacing, (b - a).norm() / n, (c - a).norm() / n, (c - b).norm() / n});
    }
  }
  return out;
}

}  // namespace

TEST_CASE("the gap is the minimum over the disjoint pairs (dense samples, brute force)") {
  for (const std::string name : {"wheel12", "fan", "comb", "tjunction", "cube_slit2deg"}) {
    CAPTURE(name);
    const Plc plc = Plc::build(gen::example(name));
    const double gap = feature_gap(plc);
    const Samples s = sample(plc, 24);
    double brute = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < s.points.size(); ++i)
      for (std::size_t j = i + 1; j < s.points.size(); ++j)
        if (plc.disjoint(s.points[i].first, s.points[j].first))
          brute = std::min(brute, (s.points[i].second - s.points[j].second).norm());
    CAPTURE(gap);
    CAPTURE(brute);
    CHECK(gap <= brute * (1 + 1e-12));   // no closer pair than the gap
    CHECK(brute <= gap + s.spacing);     // and the gap is attained, up to the sampling
  }
}
