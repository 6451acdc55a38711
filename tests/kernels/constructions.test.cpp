// Constructions (kernels/constructions.hpp) against exact rational answers and
// configurations with obvious answers.
#include "sharpmesh/kernels/constructions.hpp"

#include <doctest/doctest.h>
#include <gmpxx.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

using sharpmesh::Vec2;
using sharpmesh::Vec3;

namespace {

struct Rng {
  std::mt19937_64 gen;
  explicit Rng(std::uint64_t seed) : gen(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen); }
  Vec3 point(double s) { return {uniform(-s, s), uniform(-s, s), uniform(-s, s)}; }
};

using Q3 = std::array<mpq_class, 3>;
Q3 qv(const Vec3& p) { return {mpq_class(p.x()), mpq_class(p.y()), mpq_class(p.z())}; }
Q3 sub(const Q3& a, const Q3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
mpq_class dot(const Q3& a, const Q3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 to_vec(const Q3& a) { return {a[0].get_d(), a[1].get_d(), a[2].get_d()}; }

// Exact circumcenter of a tetrahedron of doubles: solve 2 (p - a) . y = |p - a|^2 for
// p = b, c, d by Cramer's rule, x = a + y, rounded to the nearest doubles at the end.
Vec3 exact_circumcenter(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Q3 A = qv(a);
  const Q3 r[3] = {sub(qv(b), A), sub(qv(c), A), sub(qv(d), A)};
  mpq_class m[3][3], rhs[3];
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m[i][j] = 2 * r[i][j];
    rhs[i] = dot(r[i], r[i]);
  }
  auto det3 = [](mpq_class (&x)[3][3]) -> mpq_class {
    return x[0][0] * (x[1][1] * x[2][2] - x[1][2] * x[2][1]) -
           x[0][1] * (x[1][0] * x[2][2] - x[1][2] * x[2][0]) +
           x[0][2] * (x[1][0] * x[2][1] - x[1][1] * x[2][0]);
  };
  const mpq_class D = det3(m);
  Q3 y;
  for (int k = 0; k < 3; ++k) {
    mpq_class mk[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) mk[i][j] = j == k ? rhs[i] : m[i][j];
    y[k] = det3(mk) / D;
  }
  return to_vec({A[0] + y[0], A[1] + y[1], A[2] + y[2]});
}

// Exact circumcenter of a triangle of doubles: x = a + s ba + t ca with
// 2 ba . (x - a) = |ba|^2 and 2 ca . (x - a) = |ca|^2.
Vec3 exact_circumcenter(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Q3 A = qv(a), ba = sub(qv(b), A), ca = sub(qv(c), A);
  const mpq_class bb = dot(ba, ba), bc = dot(ba, ca), cc = dot(ca, ca);
  // [bb bc; bc cc] [s; t] = [bb/2; cc/2]
  const mpq_class D = bb * cc - bc * bc;
  const mpq_class s = (bb * cc / 2 - bc * cc / 2) / D;
  const mpq_class t = (bb * cc / 2 - bc * bb / 2) / D;
  return to_vec({A[0] + s * ba[0] + t * ca[0], A[1] + s * ba[1] + t * ca[1],
                 A[2] + s * ba[2] + t * ca[2]});
}

}  // namespace

TEST_CASE("constructions: circumcenters of obvious configurations") {
  const Vec3 o(0, 0, 0), x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  // Right triangle: the midpoint of the hypotenuse.
  CHECK((sharpmesh::circumcenter(o, x, y) - Vec3(0.5, 0.5, 0)).norm() == 0.0);
  CHECK(sharpmesh::circumradius(o, x, y) == doctest::Approx(std::sqrt(0.5)).epsilon(1e-15));
  // Corner tetrahedron: the center of the unit cube's diagonal half.
  CHECK((sharpmesh::circumcenter(o, x, y, z) - Vec3(0.5, 0.5, 0.5)).norm() == 0.0);
  CHECK(sharpmesh::circumradius(o, x, y, z) == doctest::Approx(std::sqrt(0.75)).epsilon(1e-15));
  // Regular tetrahedron: center at the centroid, R / edge = sqrt(6) / 4 (the minimum).
  const Vec3 a(1, 1, 1), b(1, -1, -1), c(-1, 1, -1), d(-1, -1, 1);
  CHECK(sharpmesh::circumcenter(a, b, c, d).norm() < 1e-15);
  CHECK(sharpmesh::radius_edge_ratio(a, b, c, d) == doctest::Approx(std::sqrt(6.0) / 4).epsilon(1e-14));
  CHECK(sharpmesh::shortest_edge(a, b, c, d) == doctest::Approx(std::sqrt(8.0)).epsilon(1e-15));
  // Far from the origin the formulas relative to a vertex keep full relative accuracy.
  const Vec3 far(1e8, -3e8, 7e7);
  CHECK((sharpmesh::circumcenter(far + o, far + x, far + y, far + z) - (far + Vec3(0.5, 0.5, 0.5)))
            .norm() < 1e-7);
  // Degenerate input gives non-finite centers and infinite radii.
  CHECK_FALSE(sharpmesh::circumcenter(o, x, Vec3(2, 0, 0)).allFinite());
  CHECK_FALSE(sharpmesh::circumcenter(o, x, y, Vec3(1, 1, 0)).allFinite());
  CHECK(std::isinf(sharpmesh::circumradius(o, x, Vec3(2, 0, 0))));
  CHECK(std::isinf(sharpmesh::circumradius(o, x, y, Vec3(1, 1, 0))));
  CHECK(std::isinf(sharpmesh::radius_edge_ratio(o, x, y, Vec3(1, 1, 0))));
  CHECK(std::isinf(sharpmesh::radius_edge_ratio(o, o, y, z)));
}

TEST_CASE("constructions: circumcenters agree with exact rational solutions") {
  Rng rng(11);
  int tested = 0;
  for (int it = 0; it < 2000; ++it) {
    const double s = std::pow(10.0, rng.uniform(-6, 6));
    const Vec3 shift = rng.point(s * std::pow(10.0, rng.uniform(0, 4)));
    const Vec3 a = shift + rng.point(s), b = shift + rng.point(s), c = shift + rng.point(s),
               d = shift + rng.point(s);
    const double ratio = sharpmesh::radius_edge_ratio(a, b, c, d);
    if (!(ratio < 5)) continue;  // tolerances below are for reasonable shapes
    ++tested;
    const Vec3 x = sharpmesh::circumcenter(a, b, c, d);
    const Vec3 xe = exact_circumcenter(a, b, c, d);
    const double r = (xe - a).norm();
    // Error relative to the tet's size (plus the rounding of the far-away coordinates).
    CHECK((x - xe).norm() <= 1e-12 * r * ratio * ratio + 4e-16 * xe.norm());
    CHECK(sharpmesh::circumradius(a, b, c, d) == doctest::Approx(r).epsilon(1e-11));
    for (const Vec3& p : {b, c, d}) CHECK((p - x).norm() == doctest::Approx(r).epsilon(1e-9));
    const Vec3 t = sharpmesh::circumcenter(a, b, c);
    const Vec3 te = exact_circumcenter(a, b, c);
    const double rt = (te - a).norm();
    CHECK((t - te).norm() <= 1e-10 * rt + 4e-16 * te.norm());
    CHECK(sharpmesh::circumradius(a, b, c) == doctest::Approx(rt).epsilon(1e-10));
    // The triangle's circumcenter lies in its plane.
    CHECK(std::abs((t - a).dot(sharpmesh::triangle_normal(a, b, c))) <= 1e-10 * rt + 4e-16 * te.norm());
  }
  CHECK(tested > 500);
}

TEST_CASE("constructions: dihedral angles") {
  const double pi = std::numbers::pi;
  const Vec3 a(1, 1, 1), b(1, -1, -1), c(-1, 1, -1), d(-1, -1, 1);
  for (double t : sharpmesh::dihedral_angles(a, b, c, d))
    CHECK(t == doctest::Approx(std::acos(1.0 / 3.0)).epsilon(1e-14));
  // Corner tetrahedron: right angles at the three axis edges, acos(1/sqrt(3)) at the
  // edges of the slanted face.
  const Vec3 o(0, 0, 0), x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  const auto t = sharpmesh::dihedral_angles(o, x, y, z);  // ox, oy, oz, xy, xz, yz
  for (int i = 0; i < 3; ++i) CHECK(t[i] == doctest::Approx(pi / 2).epsilon(1e-15));
  for (int i = 3; i < 6; ++i) CHECK(t[i] == doctest::Approx(std::acos(1 / std::sqrt(3.0))).epsilon(1e-14));
  // A sliver: all four points near a square, angles near 0 and pi, measured accurately.
  const double h = 1e-9;
  const auto s = sharpmesh::dihedral_angles(Vec3(0, 0, 0), Vec3(1, 1, 0), Vec3(1, 0, h),
                                            Vec3(0, 1, h));
  const double lo = *std::min_element(s.begin(), s.end());
  const double hi = *std::max_element(s.begin(), s.end());
  CHECK(lo > 0);
  CHECK(lo < 1e-8);
  CHECK(hi > pi - 1e-8);
  CHECK(hi < pi);
  // Angles are invariant under vertex order.
  Rng rng(12);
  for (int it = 0; it < 100; ++it) {
    const Vec3 p = rng.point(1), q = rng.point(1), r = rng.point(1), w = rng.point(1);
    const auto t1 = sharpmesh::dihedral_angles(p, q, r, w);
    const auto t2 = sharpmesh::dihedral_angles(q, p, w, r);  // edges qp, qw, qr, pw, pr, wr
    CHECK(t1[0] == doctest::Approx(t2[0]).epsilon(1e-12));  // pq
    CHECK(t1[5] == doctest::Approx(t2[5]).epsilon(1e-12));  // rw
    CHECK(t1[1] == doctest::Approx(t2[4]).epsilon(1e-12));  // pr
    CHECK(t1[2] == doctest::Approx(t2[3]).epsilon(1e-12));  // pw
    CHECK(t1[3] == doctest::Approx(t2[2]).epsilon(1e-12));  // qr
    CHECK(t1[4] == doctest::Approx(t2[1]).epsilon(1e-12));  // qw
  }
}

TEST_CASE("constructions: point-segment and point-plane distances") {
  const Vec3 a(1, 2, 3), b(4, 6, 3);  // length 5
  CHECK(sharpmesh::distance_point_segment(Vec3(1, 2, 3), a, b) == 0.0);
  CHECK(sharpmesh::distance_point_segment(Vec3(-2, -2, 3), a, b) == doctest::Approx(5.0));  // beyond a
  CHECK(sharpmesh::distance_point_segment(Vec3(7, 10, 3), a, b) == doctest::Approx(5.0));   // beyond b
  // Above the middle: (2.5, 4, 3) + 2 * unit normal in the xy plane (-0.8, 0.6, 0).
  const Vec3 mid(2.5, 4, 3);
  const Vec3 p = mid + 2.0 * Vec3(-0.8, 0.6, 0);
  CHECK(sharpmesh::distance_point_segment(p, a, b) == doctest::Approx(2.0).epsilon(1e-15));
  CHECK((sharpmesh::closest_point_on_segment(p, a, b) - mid).norm() < 1e-15);
  CHECK(sharpmesh::distance_point_segment(Vec3(0, 0, 0), a, a) == doctest::Approx(a.norm()));
  CHECK(sharpmesh::signed_distance_point_plane(Vec3(3, -7, 5), Vec3(0, 0, 2), Vec3(0, 0, 1)) == 3.0);
  CHECK(sharpmesh::signed_distance_point_plane(Vec3(3, -7, -5), Vec3(0, 0, 2), Vec3(0, 0, 1)) == -7.0);
}

TEST_CASE("constructions: point-triangle distance against a brute-force reference") {
  Rng rng(13);
  const Vec3 a(0, 0, 0), b(4, 0, 0), c(0, 3, 0);
  CHECK(sharpmesh::distance_point_triangle(Vec3(1, 1, 5), a, b, c) == 5.0);      // above the inside
  CHECK(sharpmesh::distance_point_triangle(Vec3(-3, -4, 0), a, b, c) == 5.0);    // vertex region
  CHECK(sharpmesh::distance_point_triangle(Vec3(2, -1, 0), a, b, c) == 1.0);     // edge region
  CHECK(sharpmesh::distance_point_triangle(Vec3(4, 3, 0), a, b, c) ==
        doctest::Approx(2.4).epsilon(1e-15));  // hypotenuse 3x + 4y = 12
  for (int it = 0; it < 2000; ++it) {
    const Vec3 p = rng.point(2), q = rng.point(1), r = rng.point(1), s = rng.point(1);
    const double dist = sharpmesh::distance_point_triangle(p, q, r, s);
    const Vec3 cp = sharpmesh::closest_point_on_triangle(p, q, r, s);
    CHECK((p - cp).norm() == doctest::Approx(dist));
    // Reference: minimise over a fine barycentric grid, then compare (the grid value
    // is an upper bound within the grid spacing's reach).
    double best = INFINITY;
    const int n = 60;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const Vec3 g = q + (r - q) * (double(i) / n) + (s - q) * (double(j) / n);
        best = std::min(best, (p - g).norm());
      }
    const double spacing = std::max({(r - q).norm(), (s - q).norm(), (s - r).norm()}) / n;
    CHECK(dist <= best + 1e-12);
    CHECK(dist >= best - spacing);
    // The closest point is on the triangle: its barycentric coordinates are >= 0.
    const Vec3 nrm = (r - q).cross(s - q);
    CHECK(std::abs((cp - q).dot(nrm)) <= 1e-12 * nrm.norm());
  }
  // Degenerate triangle: the union of its edges.
  CHECK(sharpmesh::distance_point_triangle(Vec3(1, 1, 0), a, b, Vec3(2, 0, 0)) == 1.0);
}

TEST_CASE("constructions: plane frames are orthonormal and right-handed") {
  Rng rng(14);
  std::vector<Vec3> normals = {Vec3::UnitX(), Vec3::UnitY(), Vec3::UnitZ(), -Vec3::UnitZ(),
                               Vec3(0, 0, -0.0) + Vec3::UnitX(), Vec3(1e-300, 0, -1),
                               Vec3(3, 4, 0), Vec3(1, 1, -1e-17)};
  for (int i = 0; i < 1000; ++i) normals.push_back(rng.point(1));
  for (const Vec3& nrm : normals) {
    const Vec3 origin = rng.point(10);
    const sharpmesh::PlaneFrame f = sharpmesh::plane_frame(nrm * 7.5, origin);
    CHECK((f.normal - nrm.normalized()).norm() < 1e-15);
    CHECK(std::abs(f.u.norm() - 1) < 1e-15);
    CHECK(std::abs(f.v.norm() - 1) < 1e-15);
    CHECK(std::abs(f.u.dot(f.v)) < 1e-15);
    CHECK(std::abs(f.u.dot(f.normal)) < 1e-15);
    CHECK(std::abs(f.v.dot(f.normal)) < 1e-15);
    CHECK((f.u.cross(f.v) - f.normal).norm() < 1e-15);
    // Round trip and heights.
    const Vec2 q(rng.uniform(-5, 5), rng.uniform(-5, 5));
    const double h = rng.uniform(-3, 3);
    const Vec3 p = f.to_world(q) + h * f.normal;
    CHECK((f.to_local(p) - q).norm() < 1e-13);
    CHECK(f.height(p) == doctest::Approx(h).epsilon(1e-12));
  }
  CHECK_FALSE(sharpmesh::plane_frame(Vec3::Zero()).normal.allFinite());
}

TEST_CASE("constructions: the cosine of the smallest dihedral angle") {
  const Vec3 a(1, 1, 1), b(1, -1, -1), c(-1, 1, -1), d(-1, -1, 1);
  CHECK(sharpmesh::smallest_dihedral_cosine(a, b, c, d) == doctest::Approx(1.0 / 3.0).epsilon(1e-14));
  const Vec3 o(0, 0, 0), x(1, 0, 0), y(0, 1, 0), z(0, 0, 1);
  CHECK(sharpmesh::smallest_dihedral_cosine(o, x, y, z) ==
        doctest::Approx(1 / std::sqrt(3.0)).epsilon(1e-14));
  CHECK(sharpmesh::smallest_dihedral_cosine(o, x, y, Vec3(1, 1, 0)) == 1);  // flat
  CHECK(sharpmesh::smallest_dihedral_cosine(o, x, x, z) == 1);              // degenerate
  // The cosine of the smallest of dihedral_angles, in any vertex order.
  Rng rng(13);
  for (int it = 0; it < 200; ++it) {
    const Vec3 p = rng.point(1), q = rng.point(1), r = rng.point(1), w = rng.point(1);
    const auto t = sharpmesh::dihedral_angles(p, q, r, w);
    const double expect = std::cos(*std::min_element(t.begin(), t.end()));
    CHECK(sharpmesh::smallest_dihedral_cosine(p, q, r, w) == doctest::Approx(expect).epsilon(1e-9));
    CHECK(sharpmesh::smallest_dihedral_cosine(q, p, w, r) == doctest::Approx(expect).epsilon(1e-9));
  }
}
