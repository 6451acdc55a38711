// Constructions; formulas relative to the first vertex (see the header).
#include "sharpmesh/kernels/constructions.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace sharpmesh {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

// With ba = b - a, ca = c - a and n = ba x ca, the circumcenter is
//   a + (|ba|^2 ca - |ca|^2 ba) x n / (2 |n|^2):
// it lies in the plane (the cross product with n is orthogonal to n) and one checks
// |x - a|^2 = |x - b|^2 = |x - c|^2 by expanding with Lagrange's identity.
Vec3 circumcenter(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ba = b - a, ca = c - a;
  const Vec3 n = ba.cross(ca);
  const Vec3 offset = (ba.squaredNorm() * ca - ca.squaredNorm() * ba).cross(n) /
                      (2.0 * n.squaredNorm());
  return a + offset;
}

double circumradius(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ba = b - a, ca = c - a;
  const Vec3 n = ba.cross(ca);
  const double n2 = n.squaredNorm();
  if (!(n2 > 0)) return kInf;
  // |offset| = |ba| |ca| |ba - ca| / (2 |n|), the classical abc / (4 area).
  return ba.norm() * ca.norm() * (ba - ca).norm() / (2.0 * std::sqrt(n2));
}

// With ba, ca, da the edge vectors from a and D = det[ba; ca; da] = ba . (ca x da):
//   x = a + (|ba|^2 (ca x da) + |ca|^2 (da x ba) + |da|^2 (ba x ca)) / (2 D),
// the solution of the linear system 2 (p - a) . (x - a) = |p - a|^2, p = b, c, d
// (Cramer's rule with the cross products as the adjugate's columns).
Vec3 circumcenter(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 ba = b - a, ca = c - a, da = d - a;
  const Vec3 cxd = ca.cross(da), dxb = da.cross(ba), bxc = ba.cross(ca);
  const double det = ba.dot(cxd);
  return a + (ba.squaredNorm() * cxd + ca.squaredNorm() * dxb + da.squaredNorm() * bxc) /
                 (2.0 * det);
}

double circumradius(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 x = circumcenter(a, b, c, d);
  if (!x.allFinite()) return kInf;
  return (x - a).norm();  // the offset computed directly by the formula
}

double shortest_edge(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double m = std::min({(b - a).squaredNorm(), (c - a).squaredNorm(),
                             (d - a).squaredNorm(), (c - b).squaredNorm(),
                             (d - b).squaredNorm(), (d - c).squaredNorm()});
  return std::sqrt(m);
}

double radius_edge_ratio(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double r = circumradius(a, b, c, d);
  const double e = shortest_edge(a, b, c, d);
  if (!(e > 0) || !std::isfinite(r)) return kInf;
  return r / e;
}

// The dihedral angle at edge pq between the faces towards r and s: project r - p and
// s - p onto the plane orthogonal to the edge and take the angle between the projections
// with atan2 (accurate for angles near 0 and pi, unlike acos of a dot product).
static double dihedral(const Vec3& p, const Vec3& q, const Vec3& r, const Vec3& s) {
  const Vec3 e = q - p;
  const double e2 = e.squaredNorm();
  const Vec3 ur = (r - p) - e * ((r - p).dot(e) / e2);
  const Vec3 us = (s - p) - e * ((s - p).dot(e) / e2);
  return std::atan2(ur.cross(us).norm(), ur.dot(us));
}

std::array<double, 6> dihedral_angles(const Vec3& a, const Vec3& b, const Vec3& c,
                                      const Vec3& d) {
  return {dihedral(a, b, c, d), dihedral(a, c, b, d), dihedral(a, d, b, c),
          dihedral(b, c, a, d), dihedral(b, d, a, c), dihedral(c, d, a, b)};
}

double smallest_dihedral_cosine(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3* p[4] = {&a, &b, &c, &d};
  Vec3 n[4];
  for (int i = 0; i < 4; ++i) {
    const Vec3& q0 = *p[(i + 1) % 4];
    const Vec3& q1 = *p[(i + 2) % 4];
    const Vec3& q2 = *p[(i + 3) % 4];
    Vec3 m = (q1 - q0).cross(q2 - q0);
    const double len = m.norm();
    if (!(len > 0)) return 1;
    m /= len;
    const double side = (*p[i] - q0).dot(m);
    if (!(side != 0)) return 1;
    n[i] = side > 0 ? Vec3(-m) : m;  // away from vertex i
  }
  double worst = -1;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) worst = std::max(worst, -n[i].dot(n[j]));
  return std::min(worst, 1.0);
}

Vec3 closest_point_on_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  if (!(len2 > 0)) return a;
  const double t = std::clamp((p - a).dot(ab) / len2, 0.0, 1.0);
  return a + t * ab;
}

double distance_point_segment(const Vec3& p, const Vec3& a, const Vec3& b) {
  return (p - closest_point_on_segment(p, a, b)).norm();
}

double signed_distance_point_plane(const Vec3& p, const Vec3& origin, const Vec3& normal) {
  return (p - origin).dot(normal);
}

// The closest point of a convex polygon is the orthogonal projection when that lies
// inside, otherwise it lies on the boundary. Inside-ness of the projection q of p is read
// off the signs of the (unnormalised) barycentric coordinates ((b-a) x (p-a)) . n etc.,
// which do not change when p moves along n.
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a);
  const double n2 = n.squaredNorm();
  if (n2 > 0) {
    const double wc = (b - a).cross(p - a).dot(n);
    const double wa = (c - b).cross(p - b).dot(n);
    const double wb = (a - c).cross(p - c).dot(n);
    if (wa >= 0 && wb >= 0 && wc >= 0) return p - n * ((p - a).dot(n) / n2);
  }
  const Vec3 qs[3] = {closest_point_on_segment(p, a, b), closest_point_on_segment(p, b, c),
                      closest_point_on_segment(p, c, a)};
  int best = 0;
  double best_d2 = (p - qs[0]).squaredNorm();
  for (int i = 1; i < 3; ++i) {
    const double d2 = (p - qs[i]).squaredNorm();
    if (d2 < best_d2) best = i, best_d2 = d2;
  }
  return qs[best];
}

double distance_point_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return (p - closest_point_on_triangle(p, a, b, c)).norm();
}

Vec3 triangle_normal(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a);
  return n / n.norm();
}

Vec2 PlaneFrame::to_local(const Vec3& p) const {
  const Vec3 r = p - origin;
  return {r.dot(u), r.dot(v)};
}

Vec3 PlaneFrame::to_world(const Vec2& q) const { return origin + q.x() * u + q.y() * v; }

double PlaneFrame::height(const Vec3& p) const { return (p - origin).dot(normal); }

// Duff et al. 2017: with s = copysign(1, n_z), k = -1 / (s + n_z) and
// m = n_x n_y k, the vectors u = (1 + s n_x^2 k, s m, -s n_x), v = (m, s + n_y^2 k, -n_y)
// complete a unit n to a right-handed orthonormal basis; |s + n_z| >= 1, so nothing
// cancels or divides by a small number.
PlaneFrame plane_frame(const Vec3& normal, const Vec3& origin) {
  const Vec3 n = normal / normal.norm();
  const double s = std::copysign(1.0, n.z());
  const double k = -1.0 / (s + n.z());
  const double m = n.x() * n.y() * k;
  PlaneFrame f;
  f.origin = origin;
  f.normal = n;
  f.u = Vec3(1.0 + s * n.x() * n.x() * k, s * m, -s * n.x());
  f.v = Vec3(m, s + n.y() * n.y() * k, -n.y());
  return f;
}

}  // namespace sharpmesh
