#include "sharpmesh/modules/detail/plc_exact.hpp"

#include <Eigen/Geometry>
#include <algorithm>

namespace sharpmesh::detail {
namespace {

struct P2 {
  double c[2];
};

P2 drop(const P3& p, int k) { return {{p[(k + 1) % 3], p[(k + 2) % 3]}}; }

int o2(const P2& a, const P2& b, const P2& c) { return to_int(orient2d(a.c, b.c, c.c)); }

// q on the closed segment [a, b], given that a, b, q are collinear (2D).
bool between(const P2& a, const P2& b, const P2& q) {
  for (int i = 0; i < 2; ++i) {
    if (q.c[i] < std::min(a.c[i], b.c[i]) || q.c[i] > std::max(a.c[i], b.c[i])) return false;
  }
  return true;
}

bool segments_intersect_2d(const P2& a, const P2& b, const P2& c, const P2& d) {
  const int o1 = o2(a, b, c), o2_ = o2(a, b, d), o3 = o2(c, d, a), o4 = o2(c, d, b);
  if (o1 * o2_ < 0 && o3 * o4 < 0) return true;
  if (o1 == 0 && between(a, b, c)) return true;
  if (o2_ == 0 && between(a, b, d)) return true;
  if (o3 == 0 && between(c, d, a)) return true;
  if (o4 == 0 && between(c, d, b)) return true;
  return false;
}

// p in the closed triangle abc of orientation o (nonzero).
bool point_in_triangle_2d(const P2& p, const P2& a, const P2& b, const P2& c, int o) {
  return o2(a, b, p) * o >= 0 && o2(b, c, p) * o >= 0 && o2(c, a, p) * o >= 0;
}

// The sign relation of two collinear vectors a - v and b - v: same direction?
bool same_direction(const P3& v, const P3& a, const P3& b) {
  for (int i = 0; i < 3; ++i) {
    if (a[i] != v[i]) return (a[i] > v[i]) == (b[i] > v[i]) && b[i] != v[i];
  }
  return false;  // a == v: not a segment
}

}  // namespace

Sign orient2d_drop(const P3& a, const P3& b, const P3& c, int k) {
  const P2 pa = drop(a, k), pb = drop(b, k), pc = drop(c, k);
  return orient2d(pa.c, pb.c, pc.c);
}

bool collinear(const P3& a, const P3& b, const P3& c) { return plane_axis(a, b, c) < 0; }

int plane_axis(const P3& a, const P3& b, const P3& c) {
  // Prefer the axis of the largest normal component (best conditioned); any axis with a
  // nonzero exact orientation is correct.
  const P3 n = (b - a).cross(c - a);
  int order[3] = {0, 1, 2};
  std::sort(order, order + 3, [&](int i, int j) { return std::abs(n[i]) > std::abs(n[j]); });
  for (int k : order) {
    if (orient2d_drop(a, b, c, k) != Sign::zero) return k;
  }
  return -1;
}

bool point_on_segment(const P3& p, const P3& a, const P3& b) {
  for (int i = 0; i < 3; ++i) {
    if (p[i] < std::min(a[i], b[i]) || p[i] > std::max(a[i], b[i])) return false;
  }
  return collinear(a, b, p);
}

bool point_in_triangle(const P3& p, const P3& a, const P3& b, const P3& c) {
  if (orient3d(a, b, c, p) != Sign::zero) return false;
  const int k = plane_axis(a, b, c);
  if (k < 0) return false;
  const P2 pa = drop(a, k), pb = drop(b, k), pc = drop(c, k), pp = drop(p, k);
  return point_in_triangle_2d(pp, pa, pb, pc, o2(pa, pb, pc));
}

bool segments_intersect(const P3& a, const P3& b, const P3& c, const P3& d) {
  for (int i = 0; i < 3; ++i) {  // bounding boxes (cheap reject, exact)
    if (std::max(a[i], b[i]) < std::min(c[i], d[i]) ||
        std::max(c[i], d[i]) < std::min(a[i], b[i]))
      return false;
  }
  if (orient3d(a, b, c, d) != Sign::zero) return false;
  // Coplanar: project along an axis that is injective on their common plane (or line).
  int k = -1;
  for (int i = 0; i < 3 && k < 0; ++i) {
    if (orient2d_drop(a, b, c, i) != Sign::zero || orient2d_drop(a, b, d, i) != Sign::zero) k = i;
  }
  if (k < 0) {  // all four collinear: any axis along which a and b stay apart
    for (int i = 0; i < 3 && k < 0; ++i) {
      const P2 pa = drop(a, i), pb = drop(b, i);
      if (pa.c[0] != pb.c[0] || pa.c[1] != pb.c[1]) k = i;
    }
  }
  if (k < 0) return false;
  return segments_intersect_2d(drop(a, k), drop(b, k), drop(c, k), drop(d, k));
}

bool segment_triangle_intersect(const P3& p, const P3& q, const P3& a, const P3& b,
                                const P3& c) {
  for (int i = 0; i < 3; ++i) {
    const double tlo = std::min({a[i], b[i], c[i]}), thi = std::max({a[i], b[i], c[i]});
    if (std::max(p[i], q[i]) < tlo || std::min(p[i], q[i]) > thi) return false;
  }
  const int op = to_int(orient3d(a, b, c, p)), oq = to_int(orient3d(a, b, c, q));
  if (op * oq > 0) return false;
  if (op == 0 && oq == 0) {
    const int k = plane_axis(a, b, c);
    if (k < 0) return false;
    const P2 pa = drop(a, k), pb = drop(b, k), pc = drop(c, k), pp = drop(p, k), pq = drop(q, k);
    const int o = o2(pa, pb, pc);
    return point_in_triangle_2d(pp, pa, pb, pc, o) || point_in_triangle_2d(pq, pa, pb, pc, o) ||
           segments_intersect_2d(pp, pq, pa, pb) || segments_intersect_2d(pp, pq, pb, pc) ||
           segments_intersect_2d(pp, pq, pc, pa);
  }
  // The segment meets the plane in exactly one point; does line pq pierce the triangle?
  const int s1 = to_int(orient3d(p, q, a, b));
  const int s2 = to_int(orient3d(p, q, b, c));
  const int s3 = to_int(orient3d(p, q, c, a));
  const bool pos = s1 > 0 || s2 > 0 || s3 > 0, neg = s1 < 0 || s2 < 0 || s3 < 0;
  return !(pos && neg);
}

bool triangles_intersect(const P3& a0, const P3& a1, const P3& a2, const P3& b0,
                         const P3& b1, const P3& b2) {
  for (int i = 0; i < 3; ++i) {
    if (std::max({a0[i], a1[i], a2[i]}) < std::min({b0[i], b1[i], b2[i]}) ||
        std::max({b0[i], b1[i], b2[i]}) < std::min({a0[i], a1[i], a2[i]}))
      return false;
  }
  // Two closed triangles meet iff an edge of one meets the other: the intersection is
  // convex, and its extreme points lie on the boundary of one of them.
  return segment_triangle_intersect(a0, a1, b0, b1, b2) ||
         segment_triangle_intersect(a1, a2, b0, b1, b2) ||
         segment_triangle_intersect(a2, a0, b0, b1, b2) ||
         segment_triangle_intersect(b0, b1, a0, a1, a2) ||
         segment_triangle_intersect(b1, b2, a0, a1, a2) ||
         segment_triangle_intersect(b2, b0, a0, a1, a2);
}

bool segments_overlap_at(const P3& v, const P3& a, const P3& b) {
  return collinear(v, a, b) && same_direction(v, a, b);
}

bool segment_enters_triangle_at(const P3& v, const P3& a, const P3& b1, const P3& b2) {
  if (orient3d(v, b1, b2, a) != Sign::zero) return false;
  const int k = plane_axis(v, b1, b2);
  if (k < 0) return false;
  const P2 pv = drop(v, k), p1 = drop(b1, k), p2 = drop(b2, k), pa = drop(a, k);
  const int o = o2(pv, p1, p2);
  // Direction a - v in the closed (convex) wedge of the triangle at v.
  return o2(pv, p1, pa) * o >= 0 && o2(pv, pa, p2) * o >= 0;
}

bool triangles_intersect_at(const P3& v, const P3& a1, const P3& a2, const P3& b1,
                            const P3& b2) {
  // If the intersection contains x != v it contains [v, x] (convexity); an end point of
  // the intersection other than v lies on the boundary of one triangle: on its edge
  // opposite v, or on one of its edges at v (which then enters the other triangle).
  return segment_triangle_intersect(a1, a2, v, b1, b2) ||
         segment_triangle_intersect(b1, b2, v, a1, a2) ||
         segment_enters_triangle_at(v, a1, b1, b2) || segment_enters_triangle_at(v, a2, b1, b2) ||
         segment_enters_triangle_at(v, b1, a1, a2) || segment_enters_triangle_at(v, b2, a1, a2);
}

bool triangles_overlap_at_edge(const P3& u, const P3& w, const P3& a, const P3& b) {
  if (orient3d(u, w, a, b) != Sign::zero) return false;
  const int k = plane_axis(u, w, a);
  if (k < 0) return false;
  return orient2d_drop(u, w, a, k) == orient2d_drop(u, w, b, k);
}

}  // namespace sharpmesh::detail
