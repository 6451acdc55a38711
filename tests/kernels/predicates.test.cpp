// Exact predicates (kernels/predicates.hpp) against exact rational arithmetic (GMP).
#include "kernels/predicates.hpp"

#include <doctest/doctest.h>
#include <gmpxx.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <vector>

using sharpmesh::Sign;

namespace {

using P3 = std::array<double, 3>;
using P2 = std::array<double, 2>;

int sgn_of(const mpq_class& x) { const int s = mpq_sgn(x.get_mpq_t()); return s > 0 ? 1 : (s < 0 ? -1 : 0); }
int si(Sign s) { return sharpmesh::to_int(s); }

// Determinant by Gaussian elimination over the rationals.
mpq_class det(std::vector<std::vector<mpq_class>> m) {
  const std::size_t n = m.size();
  mpq_class d = 1;
  for (std::size_t col = 0; col < n; ++col) {
    std::size_t piv = col;
    while (piv < n && m[piv][col] == 0) ++piv;
    if (piv == n) return 0;
    if (piv != col) {
      std::swap(m[piv], m[col]);
      d = -d;
    }
    d *= m[col][col];
    for (std::size_t r = col + 1; r < n; ++r) {
      if (m[r][col] == 0) continue;
      const mpq_class f = m[r][col] / m[col][col];
      for (std::size_t c = col; c < n; ++c) m[r][c] -= f * m[col][c];
    }
  }
  return d;
}

mpq_class q(double x) { return mpq_class(x); }

// References in the translated forms of the header's conventions.
int ref_orient2d(const double* a, const double* b, const double* c) {
  return sgn_of((q(a[0]) - q(c[0])) * (q(b[1]) - q(c[1])) -
             (q(a[1]) - q(c[1])) * (q(b[0]) - q(c[0])));
}
int ref_orient3d(const double* a, const double* b, const double* c, const double* d) {
  std::vector<std::vector<mpq_class>> m;
  for (const double* p : {a, b, c})
    m.push_back({q(p[0]) - q(d[0]), q(p[1]) - q(d[1]), q(p[2]) - q(d[2])});
  return sgn_of(det(m));
}
int ref_incircle(const double* a, const double* b, const double* c, const double* d) {
  std::vector<std::vector<mpq_class>> m;
  for (const double* p : {a, b, c}) {
    const mpq_class x = q(p[0]) - q(d[0]), y = q(p[1]) - q(d[1]);
    m.push_back({x, y, x * x + y * y});
  }
  return sgn_of(det(m));
}
int ref_insphere(const double* a, const double* b, const double* c, const double* d,
                 const double* e) {
  std::vector<std::vector<mpq_class>> m;
  for (const double* p : {a, b, c, d}) {
    const mpq_class x = q(p[0]) - q(e[0]), y = q(p[1]) - q(e[1]), z = q(p[2]) - q(e[2]);
    m.push_back({x, y, z, x * x + y * y + z * z});
  }
  return sgn_of(det(m));
}

struct Rng {
  std::mt19937_64 gen;
  explicit Rng(std::uint64_t seed) : gen(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(gen); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(gen); }
  P3 point(double s) { return {uniform(-s, s), uniform(-s, s), uniform(-s, s)}; }
  // Moves x by up to k ulps.
  double nudge(double x, int k) {
    const int steps = integer(-k, k);
    for (int i = 0; i < std::abs(steps); ++i)
      x = std::nextafter(x, steps > 0 ? INFINITY : -INFINITY);
    return x;
  }
};

// Scales commonly used for the magnitude sweeps.
const double kScales[] = {1e-150, 1e-100, 1e-60, 1e-30, 1e-8, 1.0, 1e8, 1e30, 1e60, 1e100, 1e150};

}  // namespace

TEST_CASE("predicates: simple configurations follow the header's sign conventions") {
  const double o[3] = {0, 0, 0}, x[3] = {1, 0, 0}, y[3] = {0, 1, 0}, z[3] = {0, 0, 1};
  CHECK(sharpmesh::orient2d(o, x, y) == Sign::positive);  // counterclockwise
  CHECK(sharpmesh::orient2d(o, y, x) == Sign::negative);
  CHECK(sharpmesh::orient2d(o, x, x) == Sign::zero);
  // d = z lies above the plane of o, x, y (which appear counterclockwise from z).
  CHECK(sharpmesh::orient3d(o, x, y, z) == Sign::negative);
  CHECK(sharpmesh::orient3d(o, y, x, z) == Sign::positive);
  const double in2[2] = {0.2, 0.2}, out2[2] = {2, 2};
  CHECK(sharpmesh::incircle(o, x, y, in2) == Sign::positive);
  CHECK(sharpmesh::incircle(o, x, y, out2) == Sign::negative);
  const double xy[2] = {1, 1};
  CHECK(sharpmesh::incircle(o, x, y, xy) == Sign::zero);
  const double in3[3] = {0.2, 0.2, 0.2}, out3[3] = {2, 2, 2}, on3[3] = {1, 1, 1};
  CHECK(sharpmesh::insphere(o, y, x, z, in3) == Sign::positive);  // orient3d(o,y,x,z) > 0
  CHECK(sharpmesh::insphere(o, y, x, z, out3) == Sign::negative);
  CHECK(sharpmesh::insphere(o, y, x, z, on3) == Sign::zero);
  CHECK(sharpmesh::insphere(o, x, y, z, in3) == Sign::negative);
}

TEST_CASE("predicates: random inputs agree with exact rational arithmetic") {
  Rng rng(1);
  for (int it = 0; it < 4000; ++it) {
    const double s = kScales[it % std::size(kScales)];
    const P3 a = rng.point(s), b = rng.point(s), c = rng.point(s), d = rng.point(s),
             e = rng.point(s);
    REQUIRE(si(sharpmesh::orient2d(a.data(), b.data(), c.data())) ==
            ref_orient2d(a.data(), b.data(), c.data()));
    REQUIRE(si(sharpmesh::orient3d(a.data(), b.data(), c.data(), d.data())) ==
            ref_orient3d(a.data(), b.data(), c.data(), d.data()));
    REQUIRE(si(sharpmesh::incircle(a.data(), b.data(), c.data(), d.data())) ==
            ref_incircle(a.data(), b.data(), c.data(), d.data()));
    REQUIRE(si(sharpmesh::insphere(a.data(), b.data(), c.data(), d.data(), e.data())) ==
            ref_insphere(a.data(), b.data(), c.data(), d.data(), e.data()));
  }
}

TEST_CASE("predicates: near-degenerate inputs moved by a few ulps, all magnitudes") {
  Rng rng(2);
  sharpmesh::reset_predicate_counters();
  int zeros = 0, nonzeros = 0;
  for (int it = 0; it < 6000; ++it) {
    const double s = kScales[it % std::size(kScales)];
    const int k = it % 4;  // ulps
    // Nearly collinear / coplanar: d is an affine combination of a, b, c, rounded.
    const P3 a = rng.point(s), b = rng.point(s), c = rng.point(s);
    const double u = rng.uniform(-2, 3), v = rng.uniform(-2, 3);
    P3 d, c2;
    for (int i = 0; i < 3; ++i) {
      d[i] = rng.nudge(a[i] + u * (b[i] - a[i]) + v * (c[i] - a[i]), k);
      c2[i] = rng.nudge(a[i] + u * (b[i] - a[i]), k);
    }
    const int o2 = ref_orient2d(a.data(), b.data(), c2.data());
    REQUIRE(si(sharpmesh::orient2d(a.data(), b.data(), c2.data())) == o2);
    const int o3 = ref_orient3d(a.data(), b.data(), c.data(), d.data());
    REQUIRE(si(sharpmesh::orient3d(a.data(), b.data(), c.data(), d.data())) == o3);
    (o3 == 0 ? zeros : nonzeros)++;

    // Nearly cocircular / cospherical: points on a sphere around a random center.
    const P3 ctr = rng.point(s);
    const double r = s * rng.uniform(0.1, 1.0);
    std::array<P3, 5> sp;
    for (auto& p : sp) {
      const double th = rng.uniform(0, 6.283185307179586), ph = rng.uniform(-1.5, 1.5);
      p = {rng.nudge(ctr[0] + r * std::cos(th) * std::cos(ph), k),
           rng.nudge(ctr[1] + r * std::sin(th) * std::cos(ph), k),
           rng.nudge(ctr[2] + r * std::sin(ph), k)};
    }
    REQUIRE(si(sharpmesh::insphere(sp[0].data(), sp[1].data(), sp[2].data(), sp[3].data(),
                                   sp[4].data())) ==
            ref_insphere(sp[0].data(), sp[1].data(), sp[2].data(), sp[3].data(), sp[4].data()));
    std::array<P2, 4> cp;
    for (auto& p : cp) {
      const double th = rng.uniform(0, 6.283185307179586);
      p = {rng.nudge(ctr[0] + r * std::cos(th), k), rng.nudge(ctr[1] + r * std::sin(th), k)};
    }
    REQUIRE(si(sharpmesh::incircle(cp[0].data(), cp[1].data(), cp[2].data(), cp[3].data())) ==
            ref_incircle(cp[0].data(), cp[1].data(), cp[2].data(), cp[3].data()));
  }
  CHECK(nonzeros > 0);
  // These inputs are hard enough that every exact path ran, and often.
  const auto n = sharpmesh::predicate_counters();
  MESSAGE("exact paths: orient2d " << n.orient2d_exact << ", orient3d " << n.orient3d_exact
                                    << ", incircle " << n.incircle_exact << ", insphere "
                                    << n.insphere_exact);
  CHECK(n.orient2d_exact > 100);
  CHECK(n.orient3d_exact > 100);
  CHECK(n.incircle_exact > 100);
  CHECK(n.insphere_exact > 100);
}
