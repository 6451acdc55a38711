#include "sharpmesh/io/detail/hole_point.hpp"

#include "sharpmesh/kernels/predicates.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

namespace sharpmesh::detail {

int orient(const Vec2& a, const Vec2& b, const Vec2& c) {
  return to_int(orient2d(a.data(), b.data(), c.data()));
}

// q on the closed segment [a, b], exactly.
bool on_segment(const Vec2& a, const Vec2& b, const Vec2& q) {
  if (orient(a, b, q) != 0) return false;
  return std::min(a.x(), b.x()) <= q.x() && q.x() <= std::max(a.x(), b.x()) &&
         std::min(a.y(), b.y()) <= q.y() && q.y() <= std::max(a.y(), b.y());
}

// The closed segments [a, b] and [c, d] share a point, exactly.
bool segments_meet(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const int o1 = orient(a, b, c), o2 = orient(a, b, d);
  const int o3 = orient(c, d, a), o4 = orient(c, d, b);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == 0 && on_segment(a, b, c)) || (o2 == 0 && on_segment(a, b, d)) ||
         (o3 == 0 && on_segment(c, d, a)) || (o4 == 0 && on_segment(c, d, b));
}

int polygon_orientation(std::span<const Vec2> loop) {
  const std::size_t n = loop.size();
  if (n < 3) return 0;
  std::size_t m = 0;
  for (std::size_t i = 1; i < n; ++i) {
    if (loop[i].x() < loop[m].x() || (loop[i].x() == loop[m].x() && loop[i].y() < loop[m].y())) {
      m = i;
    }
  }
  return orient(loop[(m + n - 1) % n], loop[m], loop[(m + 1) % n]);
}

namespace {

bool same(const Vec2& a, const Vec2& b) { return a.x() == b.x() && a.y() == b.y(); }

double distance_to_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squaredNorm();
  double t = len2 > 0 ? (p - a).dot(ab) / len2 : 0;
  t = std::clamp(t, 0.0, 1.0);
  return (a + t * ab - p).norm();
}

struct Edge {
  Vec2 a, b;
};

// Exact check that p is in the cell bounded by loop edge (a, b) on the side `side`
// (+1 left, -1 right): the closed triangle (a, b, p) meets no other point and no other
// edge except at a and b.
bool verify(const Vec2& a, const Vec2& b, const Vec2& p, int side,
            const std::vector<Edge>& edges, const std::vector<Vec2>& points) {
  if (orient(a, b, p) != side) return false;
  for (const Vec2& q : points) {
    if (same(q, a) || same(q, b)) continue;
    const int s1 = orient(a, b, q), s2 = orient(b, p, q), s3 = orient(p, a, q);
    if (s1 != -side && s2 != -side && s3 != -side) return false;  // in the closed triangle
  }
  for (const Edge& f : edges) {
    const bool at_a = same(f.a, a) || same(f.b, a);
    const bool at_b = same(f.a, b) || same(f.b, b);
    if (at_a && at_b) continue;  // the edge (a, b) itself
    if (on_segment(f.a, f.b, p)) return false;
    // An edge at a meets [a, p] at a. It could only go further along [a, p] if it
    // overlapped it, and then p would be on it or its other end in the triangle, both
    // refused above; so edges at a are checked against [b, p] only, and vice versa.
    if (!at_a && segments_meet(f.a, f.b, a, p)) return false;
    if (!at_b && segments_meet(f.a, f.b, b, p)) return false;
  }
  return true;
}

}  // namespace

std::optional<Vec2> point_inside_loop(std::span<const Vec2> loop,
                                      std::span<const std::array<Vec2, 2>> other_edges,
                                      std::span<const Vec2> other_points) {
  const std::size_t n = loop.size();
  if (n < 3) return std::nullopt;
  const int side = polygon_orientation(loop);
  if (side == 0) return std::nullopt;

  std::vector<Edge> edges;
  edges.reserve(n + other_edges.size());
  for (std::size_t i = 0; i < n; ++i) edges.push_back({loop[i], loop[(i + 1) % n]});
  for (const auto& e : other_edges) edges.push_back({e[0], e[1]});
  std::vector<Vec2> points(loop.begin(), loop.end());
  for (const auto& e : other_edges) {
    points.push_back(e[0]);
    points.push_back(e[1]);
  }
  points.insert(points.end(), other_points.begin(), other_points.end());

  // Candidate edges: the longest ones first.
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  auto length = [&](std::size_t i) { return (loop[(i + 1) % n] - loop[i]).norm(); };
  std::sort(order.begin(), order.end(),
            [&](std::size_t i, std::size_t j) { return length(i) > length(j); });
  constexpr std::size_t kMaxCandidates = 48;
  if (order.size() > kMaxCandidates) order.resize(kMaxCandidates);

  std::optional<Vec2> best;
  double best_clearance = -1;
  for (const std::size_t i : order) {
    const Vec2& a = loop[i];
    const Vec2& b = loop[(i + 1) % n];
    const double len = length(i);
    if (!(len > 0)) continue;
    const Vec2 ab = (b - a) / len;
    const Vec2 inward = side > 0 ? Vec2(-ab.y(), ab.x()) : Vec2(ab.y(), -ab.x());
    const Vec2 mid = 0.5 * (a + b);
    // Distance along the inward ray to the first other edge (floating point; only a
    // guess that the exact verification below confirms or halves).
    double reach = len;
    for (const Edge& f : edges) {
      const Vec2 fd = f.b - f.a;
      const double denom = inward.x() * fd.y() - inward.y() * fd.x();
      if (denom == 0) continue;
      const Vec2 w = f.a - mid;
      const double t = (w.x() * fd.y() - w.y() * fd.x()) / denom;
      const double s = (w.x() * inward.y() - w.y() * inward.x()) / denom;
      if (t > 0 && s >= 0 && s <= 1) reach = std::min(reach, t);
    }
    double t = 0.5 * reach;
    for (int attempt = 0; attempt < 40; ++attempt, t *= 0.5) {
      const Vec2 p = mid + t * inward;
      if (same(p, mid)) break;
      if (!verify(a, b, p, side, edges, points)) continue;
      double clearance = std::numeric_limits<double>::infinity();
      for (const Edge& f : edges) clearance = std::min(clearance, distance_to_segment(p, f.a, f.b));
      if (clearance > best_clearance) {
        best_clearance = clearance;
        best = p;
      }
      break;
    }
  }
  return best;
}

int projection_axis(const Vec3d& normal) {
  int k = 0;
  for (int i = 1; i < 3; ++i) {
    if (std::abs(normal[i]) > std::abs(normal[k])) k = i;
  }
  return k;
}

Vec2 project(const Vec3d& p, int drop) { return Vec2(p[(drop + 1) % 3], p[(drop + 2) % 3]); }

Vec3d lift(const Vec2& q, int drop, const Vec3d& origin, const Vec3d& normal) {
  const int i = (drop + 1) % 3, j = (drop + 2) % 3;
  Vec3d p;
  p[i] = q.x();
  p[j] = q.y();
  p[drop] = origin[drop] -
            (normal[i] * (q.x() - origin[i]) + normal[j] * (q.y() - origin[j])) / normal[drop];
  return p;
}

}  // namespace sharpmesh::detail
