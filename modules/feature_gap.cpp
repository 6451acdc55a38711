#include "sharpmesh/modules/feature_gap.hpp"

#include "sharpmesh/kernels/constructions.hpp"
#include "sharpmesh/modules/detail/spatial_index.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <mutex>
#include <vector>

namespace sharpmesh {
namespace {

// Distance between the segments [a, b] and [c, d] (Lumelsky's clamped parameters; the
// endpoint distances guard the degenerate and parallel cases).
double segment_segment(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 u = b - a, v = d - c, w = a - c;
  const double uu = u.dot(u), uv = u.dot(v), vv = v.dot(v), uw = u.dot(w), vw = v.dot(w);
  double best = std::min({distance_point_segment(a, c, d), distance_point_segment(b, c, d),
                          distance_point_segment(c, a, b), distance_point_segment(d, a, b)});
  const double den = uu * vv - uv * uv;
  if (den > 0) {
    const double s = (uv * vw - vv * uw) / den, t = (uu * vw - uv * uw) / den;
    if (s > 0 && s < 1 && t > 0 && t < 1) best = std::min(best, (w + s * u - t * v).norm());
  }
  return best;
}

struct Item {
  FeatureRef ref;
  Aabb box;
};

// Distance between two disjoint features, not both faces: a pair of disjoint faces has
// its closest points on the boundary of one of them (planar regions that do not meet), so
// the pairs of a boundary segment of one and the other face already cover it.
double distance(const Plc& plc, const FeatureRef& x, const FeatureRef& y) {
  auto seg = [&](Index s) { return std::pair{plc.point(plc.segment(s).a), plc.point(plc.segment(s).b)}; };
  auto to_face = [&](const Vec3& p, Index f) {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& t : plc.face_triangles(f))
      d = std::min(d, distance_point_triangle(p, plc.point(t[0]), plc.point(t[1]), plc.point(t[2])));
    return d;
  };
  const FeatureRef& a = x.dim <= y.dim ? x : y;
  const FeatureRef& b = x.dim <= y.dim ? y : x;
  if (a.dim == FeatureDim::vertex) {
    const Vec3 p = plc.point(a.id);
    if (b.dim == FeatureDim::vertex) return (p - plc.point(b.id)).norm();
    if (b.dim == FeatureDim::segment) return distance_point_segment(p, seg(b.id).first, seg(b.id).second);
    return to_face(p, b.id);
  }
  const auto [p, q] = seg(a.id);
  if (b.dim == FeatureDim::segment) return segment_segment(p, q, seg(b.id).first, seg(b.id).second);
  // Segment and face that do not meet: an endpoint to the face, or the segment to an edge
  // of one of its triangles.
  double d = std::min(to_face(p, b.id), to_face(q, b.id));
  for (const auto& t : plc.face_triangles(b.id))
    for (int i = 0; i < 3; ++i)
      d = std::min(d, segment_segment(p, q, plc.point(t[i]), plc.point(t[(i + 1) % 3])));
  return d;
}

}  // namespace

double feature_gap(const Plc& plc) {
  std::vector<Item> items;
  for (Index v = 0; v < plc.num_input_points(); ++v)
    items.push_back({{FeatureDim::vertex, v}, Aabb::of_point(plc.point(v))});
  for (Index s = 0; s < plc.num_segments(); ++s) {
    if (plc.segment(s).box) continue;
    Aabb b = Aabb::of_point(plc.point(plc.segment(s).a));
    b.extend(plc.point(plc.segment(s).b));
    items.push_back({{FeatureDim::segment, s}, b});
  }
  for (Index f = 0; f < plc.num_faces(); ++f) {
    if (plc.face(f).box) continue;
    Aabb b;
    for (const Index v : plc.face(f).vertices) b.extend(plc.point(v));
    items.push_back({{FeatureDim::face, f}, b});
  }
  const double diagonal = (plc.input_hi() - plc.input_lo()).norm();
  if (items.size() < 2 || !(diagonal > 0)) return diagonal;

  // Boxes grown by delta / 2 overlap for every pair closer than delta: grow delta until
  // some disjoint pair is that close; the closest of those is the gap.
  for (double delta = diagonal / 4096;; delta *= 4) {
    std::vector<Aabb> boxes;
    boxes.reserve(items.size());
    const Vec3 grow = Vec3::Constant(delta / 2);
    for (const Item& it : items) boxes.push_back({it.box.lo - grow, it.box.hi + grow});
    const AabbTree tree(boxes);
    std::mutex mutex;
    double best = std::numeric_limits<double>::infinity();
    tree.for_each_overlapping_pair([&](std::uint32_t i, std::uint32_t j) {
      if (items[i].ref.dim == FeatureDim::face && items[j].ref.dim == FeatureDim::face) return;
      if (!plc.disjoint(items[i].ref, items[j].ref)) return;
      const double d = distance(plc, items[i].ref, items[j].ref);
      const std::lock_guard lock(mutex);
      best = std::min(best, d);
    });
    if (best <= delta || delta >= diagonal) return std::min(best, diagonal);
  }
}

}  // namespace sharpmesh
