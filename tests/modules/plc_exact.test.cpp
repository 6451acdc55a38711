// The exact simplex incidence tests behind Plc validation agree with an independent
// rational-arithmetic reference (GMP) on random inputs full of degeneracies: points on a
// coarse grid (many exactly coplanar, collinear or touching configurations) and the same
// configurations nudged by one ulp or placed on inexact decimal coordinates.
#include "sharpmesh/modules/detail/plc_exact.hpp"

#include <doctest/doctest.h>
#include <gmpxx.h>

#include <Eigen/Geometry>

#include <cmath>
#include <random>

using namespace sharpmesh;
using namespace sharpmesh::detail;

namespace {

using Q = mpq_class;
struct Q3 {
  Q c[3];
};
Q3 q(const P3& p) { return {{Q(p[0]), Q(p[1]), Q(p[2])}}; }
Q3 operator-(const Q3& a, const Q3& b) { return {{a.c[0] - b.c[0], a.c[1] - b.c[1], a.c[2] - b.c[2]}}; }
Q3 operator+(const Q3& a, const Q3& b) { return {{a.c[0] + b.c[0], a.c[1] + b.c[1], a.c[2] + b.c[2]}}; }
Q3 operator*(const Q& s, const Q3& a) { return {{s * a.c[0], s * a.c[1], s * a.c[2]}}; }
Q3 cross(const Q3& a, const Q3& b) {
  return {{a.c[1] * b.c[2] - a.c[2] * b.c[1], a.c[2] * b.c[0] - a.c[0] * b.c[2],
           a.c[0] * b.c[1] - a.c[1] * b.c[0]}};
}
Q dot(const Q3& a, const Q3& b) { return a.c[0] * b.c[0] + a.c[1] * b.c[1] + a.c[2] * b.c[2]; }
bool zero(const Q3& a) { return a.c[0] == 0 && a.c[1] == 0 && a.c[2] == 0; }

bool ref_on_segment(const Q3& p, const Q3& a, const Q3& b) {
  return zero(cross(b - a, p - a)) && dot(p - a, b - a) >= 0 && dot(p - b, a - b) >= 0;
}
bool ref_in_triangle(const Q3& p, const Q3& a, const Q3& b, const Q3& c) {
  const Q3 n = cross(b - a, c - a);
  if (dot(p - a, n) != 0) return false;
  return dot(cross(b - a, p - a), n) >= 0 && dot(cross(c - b, p - b), n) >= 0 &&
         dot(cross(a - c, p - c), n) >= 0;
}
bool ref_segments(const Q3& a, const Q3& b, const Q3& c, const Q3& d) {
  const Q3 u = b - a, v = d - c, w = c - a, n = cross(u, v);
  if (dot(w, n) != 0) return false;
  if (zero(n)) {
    if (!zero(cross(u, w))) return false;
    const Q uu = dot(u, u), tc = dot(c - a, u) / uu, td = dot(d - a, u) / uu;
    return std::max(tc, td) >= 0 && std::min(tc, td) <= 1;
  }
  const Q nn = dot(n, n), s = dot(cross(w, v), n) / nn, t = dot(cross(w, u), n) / nn;
  return s >= 0 && s <= 1 && t >= 0 && t <= 1;
}
bool ref_segment_triangle(const Q3& p, const Q3& r, const Q3& a, const Q3& b, const Q3& c) {
  const Q3 n = cross(b - a, c - a);
  const Q dp = dot(n, p - a), dr = dot(n, r - a);
  if (dp == 0 && dr == 0)
    return ref_in_triangle(p, a, b, c) || ref_in_triangle(r, a, b, c) || ref_segments(p, r, a, b) ||
           ref_segments(p, r, b, c) || ref_segments(p, r, c, a);
  if ((dp > 0 && dr > 0) || (dp < 0 && dr < 0)) return false;
  const Q t = dp / (dp - dr);
  return ref_in_triangle(p + t * (r - p), a, b, c);
}
// Direction d in the closed convex wedge spanned by e1, e2 (d, e1, e2 coplanar).
bool ref_in_wedge(const Q3& d, const Q3& e1, const Q3& e2) {
  const Q3 n = cross(e1, e2);
  if (dot(d, n) != 0 || zero(d)) return false;
  return dot(cross(d, e2), n) >= 0 && dot(cross(e1, d), n) >= 0;
}
bool ref_triangles_at(const Q3& v, const Q3& a1, const Q3& a2, const Q3& b1, const Q3& b2) {
  const Q3 e1 = a1 - v, e2 = a2 - v, f1 = b1 - v, f2 = b2 - v;
  const Q3 n1 = cross(e1, e2), n2 = cross(f1, f2), l = cross(n1, n2);
  if (!zero(l)) {  // planes meet in a line through v: does it run into both wedges?
    const Q3 m = Q(-1) * l;
    return (ref_in_wedge(l, e1, e2) && ref_in_wedge(l, f1, f2)) ||
           (ref_in_wedge(m, e1, e2) && ref_in_wedge(m, f1, f2));
  }
  return ref_in_wedge(e1, f1, f2) || ref_in_wedge(e2, f1, f2) || ref_in_wedge(f1, e1, e2) ||
         ref_in_wedge(f2, e1, e2);
}

struct Gen {
  std::mt19937_64 rng{12345};
  int mode = 0;
  double coord() {
    const int k = std::uniform_int_distribution<int>(0, 3)(rng);
    switch (mode) {
      case 0:
        return k;  // exact grid
      case 1:
        return 0.1 * k;  // inexact decimals: near-degenerate, rarely exactly
      default: {  // grid, sometimes one ulp off
        double x = k;
        if (std::uniform_int_distribution<int>(0, 5)(rng) == 0)
          x = std::nextafter(x, std::uniform_int_distribution<int>(0, 1)(rng) ? 10.0 : -10.0);
        return x;
      }
    }
  }
  P3 point() { return {coord(), coord(), coord()}; }
  // A point in the plane of a, b, c with grid barycentric-like coordinates (often exactly
  // coplanar in mode 0).
  P3 coplanar(const P3& a, const P3& b, const P3& c) {
    const double s = std::uniform_int_distribution<int>(-2, 3)(rng) * 0.5;
    const double t = std::uniform_int_distribution<int>(-2, 3)(rng) * 0.5;
    return a + s * (b - a) + t * (c - a);
  }
};

bool degenerate_triangle(const P3& a, const P3& b, const P3& c) {
  return zero(cross(q(b) - q(a), q(c) - q(a)));
}

}  // namespace

TEST_CASE("point, segment and triangle incidences agree with exact rationals") {
  Gen g;
  long counts[6] = {};
  for (g.mode = 0; g.mode < 3; ++g.mode) {
    for (int it = 0; it < 12000; ++it) {
      const P3 a = g.point(), b = g.point(), c = g.point();
      if (degenerate_triangle(a, b, c)) continue;
      const bool flat = it % 2 == 0;
      const P3 p = flat ? g.coplanar(a, b, c) : g.point();
      const P3 r = flat && it % 4 == 0 ? g.coplanar(a, b, c) : g.point();
      const Q3 qa = q(a), qb = q(b), qc = q(c), qp = q(p), qr = q(r);
      CAPTURE(g.mode);
      CAPTURE(it);
      const bool on = ref_on_segment(qp, qa, qb);
      CHECK(point_on_segment(p, a, b) == on);
      const bool in = ref_in_triangle(qp, qa, qb, qc);
      CHECK(point_in_triangle(p, a, b, c) == in);
      if (p != r) {
        const bool ss = ref_segments(qp, qr, qa, qb);
        CHECK(segments_intersect(p, r, a, b) == ss);
        const bool st = ref_segment_triangle(qp, qr, qa, qb, qc);
        CHECK(segment_triangle_intersect(p, r, a, b, c) == st);
        counts[2] += ss;
        counts[3] += st;
      }
      counts[0] += on;
      counts[1] += in;
      CHECK(collinear(a, b, p) == zero(cross(qb - qa, qp - qa)));
    }
  }
  MESSAGE("true cases: on segment " << counts[0] << ", in triangle " << counts[1]
                                    << ", segments meet " << counts[2] << ", segment meets triangle "
                                    << counts[3]);
  CHECK(counts[0] > 100);
  CHECK(counts[1] > 100);
  CHECK(counts[2] > 100);
  CHECK(counts[3] > 100);
}

TEST_CASE("intersections beyond a shared vertex or edge agree with exact rationals") {
  Gen g;
  long hits[3] = {};
  for (g.mode = 0; g.mode < 3; ++g.mode) {
    for (int it = 0; it < 12000; ++it) {
      const P3 v = g.point(), a1 = g.point(), a2 = g.point();
      if (degenerate_triangle(v, a1, a2)) continue;
      const bool flat = it % 3 != 0;
      const P3 b1 = flat ? g.coplanar(v, a1, a2) : g.point();
      const P3 b2 = it % 3 == 1 ? g.coplanar(v, a1, a2) : g.point();
      const Q3 qv = q(v), qa1 = q(a1), qa2 = q(a2), qb1 = q(b1), qb2 = q(b2);
      CAPTURE(g.mode);
      CAPTURE(it);
      if (b1 != v) {
        const bool ov = zero(cross(qa1 - qv, qb1 - qv)) && dot(qa1 - qv, qb1 - qv) > 0;
        CHECK(segments_overlap_at(v, a1, b1) == ov);
        const bool en = ref_in_wedge(qb1 - qv, qa1 - qv, qa2 - qv);
        CHECK(segment_enters_triangle_at(v, b1, a1, a2) == en);
        hits[0] += en;
      }
      if (!degenerate_triangle(v, b1, b2)) {
        const bool tt = ref_triangles_at(qv, qa1, qa2, qb1, qb2);
        CHECK(triangles_intersect_at(v, a1, a2, b1, b2) == tt);
        hits[1] += tt;
      }
      // Triangles (v, a1, a2) and (v, a1, b2) share the edge v-a1.
      if (!degenerate_triangle(v, a1, b2)) {
        const Q3 e = qa1 - qv;
        const bool same = dot(cross(e, qa2 - qv), qb2 - qv) == 0 &&
                          dot(cross(e, qa2 - qv), cross(e, qb2 - qv)) > 0;
        CHECK(triangles_overlap_at_edge(v, a1, a2, b2) == same);
        hits[2] += same;
      }
    }
  }
  MESSAGE("true cases: enters " << hits[0] << ", triangles meet " << hits[1] << ", overlap "
                                << hits[2]);
  CHECK(hits[0] > 100);
  CHECK(hits[1] > 100);
  CHECK(hits[2] > 100);
}

TEST_CASE("triangles without shared vertices: closed intersection") {
  Gen g;
  long hits = 0;
  for (g.mode = 0; g.mode < 3; ++g.mode) {
    for (int it = 0; it < 6000; ++it) {
      const P3 a0 = g.point(), a1 = g.point(), a2 = g.point();
      if (degenerate_triangle(a0, a1, a2)) continue;
      const P3 b0 = it % 2 ? g.coplanar(a0, a1, a2) : g.point();
      const P3 b1 = it % 4 == 1 ? g.coplanar(a0, a1, a2) : g.point(), b2 = g.point();
      if (degenerate_triangle(b0, b1, b2)) continue;
      const Q3 A0 = q(a0), A1 = q(a1), A2 = q(a2), B0 = q(b0), B1 = q(b1), B2 = q(b2);
      const bool ref = ref_segment_triangle(A0, A1, B0, B1, B2) ||
                       ref_segment_triangle(A1, A2, B0, B1, B2) ||
                       ref_segment_triangle(A2, A0, B0, B1, B2) ||
                       ref_segment_triangle(B0, B1, A0, A1, A2) ||
                       ref_segment_triangle(B1, B2, A0, A1, A2) ||
                       ref_segment_triangle(B2, B0, A0, A1, A2);
      CAPTURE(it);
      CHECK(triangles_intersect(a0, a1, a2, b0, b1, b2) == ref);
      hits += ref;
    }
  }
  CHECK(hits > 100);
}

TEST_CASE("orient2d_drop is the sign of a cross product component") {
  Gen g;
  g.mode = 1;
  for (int it = 0; it < 5000; ++it) {
    const P3 a = g.point(), b = g.point(), c = g.point();
    const Q3 n = cross(q(b) - q(a), q(c) - q(a));
    for (int k = 0; k < 3; ++k) CHECK(to_int(orient2d_drop(a, b, c, k)) == sgn(n.c[k]));
  }
}
