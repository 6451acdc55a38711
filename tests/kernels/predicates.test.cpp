// Exact predicates (kernels/predicates.hpp) against exact rational arithmetic (GMP).
#include "sharpmesh/kernels/predicates.hpp"

#include <doctest/doctest.h>
#include <gmpxx.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <random>
#include <thread>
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

namespace {

// A double with a random mantissa and a random binary exponent in [lo, hi], random sign.
double wild(Rng& rng, int lo, int hi) {
  const double m = rng.uniform(1.0, 2.0);
  const double x = std::ldexp(m, rng.integer(lo, hi));
  return rng.integer(0, 1) ? x : -x;
}

}  // namespace

TEST_CASE("predicates: coordinates of wildly mixed magnitudes (long double and scaled paths)") {
  Rng rng(3);
  for (int it = 0; it < 3000; ++it) {
    // Exponent windows: everything tiny, everything huge, or a mixture of both.
    const int mode = it % 5;
    const int lo = mode == 0 ? -1074 : mode == 1 ? 900 : mode == 2 ? -1074 : mode == 3 ? -600 : -200;
    const int hi = mode == 0 ? -900 : mode == 1 ? 1020 : mode == 2 ? 1020 : mode == 3 ? 600 : 200;
    std::array<P3, 5> p;
    for (auto& x : p)
      for (auto& c : x) c = rng.integer(0, 5) == 0 ? 0.0 : wild(rng, lo, hi);
    // Make some inputs share coordinates so that differences cancel exactly.
    if (it % 3 == 0) p[3][2] = p[0][2], p[4][0] = p[1][0], p[2][1] = p[4][1];
    const double *a = p[0].data(), *b = p[1].data(), *c = p[2].data(), *d = p[3].data(),
                 *e = p[4].data();
    REQUIRE(si(sharpmesh::orient2d(a, b, c)) == ref_orient2d(a, b, c));
    REQUIRE(si(sharpmesh::orient3d(a, b, c, d)) == ref_orient3d(a, b, c, d));
    REQUIRE(si(sharpmesh::incircle(a, b, c, d)) == ref_incircle(a, b, c, d));
    REQUIRE(si(sharpmesh::insphere(a, b, c, d, e)) == ref_insphere(a, b, c, d, e));
  }
}

TEST_CASE("predicates: lopsided magnitudes where products underflow next to huge factors") {
  // A product of two tiny differences underflows (absolute error up to 2^-1075) and is
  // then multiplied by a huge difference: the filter's underflow guard must send these
  // to the exact path whenever the result could be wrong.
  Rng rng(4);
  for (int it = 0; it < 3000; ++it) {
    const int tiny = -rng.integer(500, 560), huge = rng.integer(300, 620);
    P3 a, b, c, d{0, 0, 0};
    for (P3* p : {&a, &b, &c}) {
      (*p)[0] = wild(rng, tiny - 3, tiny + 3);
      (*p)[1] = wild(rng, tiny - 3, tiny + 3);
      (*p)[2] = wild(rng, huge - 3, huge);
    }
    // Sometimes add a moderate term so the permanent is not tiny.
    if (it % 2) b[0] = wild(rng, -300, -250), c[1] = wild(rng, -300, -250);
    REQUIRE(si(sharpmesh::orient3d(a.data(), b.data(), c.data(), d.data())) ==
            ref_orient3d(a.data(), b.data(), c.data(), d.data()));
    P3 e{0, 0, 0};
    REQUIRE(si(sharpmesh::insphere(a.data(), b.data(), c.data(), d.data(), e.data())) ==
            ref_insphere(a.data(), b.data(), c.data(), d.data(), e.data()));
    REQUIRE(si(sharpmesh::incircle(a.data(), b.data(), c.data(), d.data())) ==
            ref_incircle(a.data(), b.data(), c.data(), d.data()));
  }
}

TEST_CASE("predicates: exactly degenerate configurations at every magnitude give zero") {
  Rng rng(5);
  for (int it = 0; it < 2000; ++it) {
    // Scaling by a power of two keeps exact degeneracies exact; 2^+-498 ~ 1e+-150.
    const int k = rng.integer(-1000, 1000) / (it % 2 ? 1 : 2);
    auto s = [&](double x) { return std::ldexp(x, k); };
    // Cross through the origin: (+-X, 0), (0, +-X) are cocircular, the six points
    // (+-X, 0, 0), ... cospherical, the four with z = 0 coplanar.
    const double X = s(rng.uniform(1, 2)), Y = s(rng.uniform(1, 2));
    const double p[6][3] = {{X, 0, 0}, {0, X, 0}, {-X, 0, 0}, {0, -X, 0}, {0, 0, X}, {0, 0, -X}};
    CHECK(sharpmesh::incircle(p[0], p[1], p[2], p[3]) == Sign::zero);
    CHECK(sharpmesh::insphere(p[0], p[1], p[4], p[2], p[5]) == Sign::zero);
    CHECK(sharpmesh::insphere(p[0], p[1], p[4], p[3], p[2]) == Sign::zero);
    CHECK(sharpmesh::orient3d(p[0], p[1], p[2], p[3]) == Sign::zero);
    // Collinear: a, a + v, a + 2v with exactly representable sums (integers * 2^k).
    const double a[3] = {s(rng.integer(-1000, 1000)), s(rng.integer(-1000, 1000)),
                         s(rng.integer(-1000, 1000))};
    const double v[3] = {s(rng.integer(-50, 50)), s(rng.integer(-50, 50)), s(rng.integer(-50, 50))};
    const double b[3] = {a[0] + v[0], a[1] + v[1], a[2] + v[2]};
    const double c[3] = {a[0] + 2 * v[0], a[1] + 2 * v[1], a[2] + 2 * v[2]};
    CHECK(sharpmesh::orient2d(a, b, c) == Sign::zero);
    CHECK(sharpmesh::orient3d(a, b, c, p[4]) == Sign::zero);
    const double q[3] = {X, Y, s(0.5)};
    CHECK(si(sharpmesh::orient3d(a, b, p[0], q)) == ref_orient3d(a, b, p[0], q));
    // Generic coordinates of mixed magnitudes (inexact differences) on the plane z = x
    // and the line y = x: exactly degenerate, so every stage but the last is undecided.
    double g[4][3];
    for (auto& r : g) {
      r[0] = s(rng.uniform(-1, 1) * std::pow(10.0, rng.integer(-8, 8)));
      r[1] = s(rng.uniform(-1, 1) * std::pow(10.0, rng.integer(-8, 8)));
      r[2] = r[0];
    }
    CHECK(sharpmesh::orient3d(g[0], g[1], g[2], g[3]) == Sign::zero);
    const double l0[2] = {g[0][0], g[0][0]}, l1[2] = {g[1][0], g[1][0]}, l2[2] = {g[2][0], g[2][0]};
    CHECK(sharpmesh::orient2d(l0, l1, l2) == Sign::zero);
    g[3][2] = std::nextafter(g[3][2], INFINITY);
    CHECK(si(sharpmesh::orient3d(g[0], g[1], g[2], g[3])) == ref_orient3d(g[0], g[1], g[2], g[3]));
    CHECK(si(sharpmesh::insphere(g[0], g[1], g[2], g[3], a)) == ref_insphere(g[0], g[1], g[2], g[3], a));
  }
}

namespace {

// All integer points with x^2 + y^2 + z^2 = r2 (or x^2 + y^2 = r2 in 2D, z = 0).
std::vector<P3> lattice_sphere(int r2, bool planar) {
  std::vector<P3> out;
  const int r = static_cast<int>(std::sqrt(static_cast<double>(r2))) + 1;
  for (int x = -r; x <= r; ++x)
    for (int y = -r; y <= r; ++y)
      for (int z = planar ? 0 : -r; z <= (planar ? 0 : r); ++z)
        if (x * x + y * y + z * z == r2) out.push_back({double(x), double(y), double(z)});
  return out;
}

// Sign of a permutation given as an index array.
int perm_sign(const int* p, int n) {
  int s = 1;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      if (p[i] > p[j]) s = -s;
  return s;
}

bool lex_less(const P3& p, const P3& q) { return p < q; }

// The perturbed determinant evaluated with a concrete tiny t instead of an infinitesimal:
// rows (coords, |p|^2 + t^w(p), 1), w(p) = 1 + #points lexicographically greater than p.
// For integer coordinates of moderate size, t = 2^-64 is small enough that the sign is
// the symbolic one.
int ref_perturbed(const std::vector<P3>& pts, int dim) {
  const mpq_class t = mpq_class(1, 1) / mpq_class(mpz_class(1) << 64);
  std::vector<std::vector<mpq_class>> m;
  for (const P3& p : pts) {
    int w = 1;
    for (const P3& o : pts)
      if (lex_less(p, o)) ++w;
    mpq_class tw = 1;
    for (int i = 0; i < w; ++i) tw *= t;
    std::vector<mpq_class> row;
    mpq_class lift = tw;
    for (int i = 0; i < dim; ++i) {
      row.push_back(q(p[i]));
      lift += q(p[i]) * q(p[i]);
    }
    row.push_back(lift);
    row.push_back(1);
    m.push_back(row);
  }
  return sgn_of(det(m));
}

int perturbed(const std::vector<P3>& p, int dim) {
  if (dim == 3)
    return si(sharpmesh::insphere_perturbed(p[0].data(), p[1].data(), p[2].data(), p[3].data(),
                                            p[4].data()));
  return si(sharpmesh::incircle_perturbed(p[0].data(), p[1].data(), p[2].data(), p[3].data()));
}

int orientation(const std::vector<const double*>& q, int dim) {
  if (dim == 3) return si(sharpmesh::orient3d(q[0], q[1], q[2], q[3]));
  return si(sharpmesh::orient2d(q[0], q[1], q[2]));
}

// For n = dim + 2 points in general position (every dim+1 of them affinely independent)
// the affine dependency lambda_i = (-1)^i orient(others) splits them into I+ and I-, and
// the point set has exactly two triangulations: the simplices P \ {i} for i in I+, or
// those for i in I- (Radon). The (perturbed) Delaunay triangulation must be one of them:
// the simplices P \ {i} whose (perturbed) circumsphere does not contain p_i.
// Returns false if some orientation is zero (not in general position).
bool check_delaunay_is_a_triangulation(const std::vector<P3>& p, int dim, bool use_perturbed) {
  const int n = dim + 2;
  std::vector<int> plus, minus, empty;
  for (int i = 0; i < n; ++i) {
    std::vector<const double*> others;
    for (int j = 0; j < n; ++j)
      if (j != i) others.push_back(p[j].data());
    const int o = orientation(others, dim);
    if (o == 0) return false;
    ((i % 2 == 0 ? o : -o) > 0 ? plus : minus).push_back(i);
    others.push_back(p[i].data());
    int in;
    if (dim == 3) {
      in = si(use_perturbed ? sharpmesh::insphere_perturbed(others[0], others[1], others[2],
                                                            others[3], others[4])
                            : sharpmesh::insphere(others[0], others[1], others[2], others[3],
                                                  others[4]));
    } else {
      in = si(use_perturbed
                  ? sharpmesh::incircle_perturbed(others[0], others[1], others[2], others[3])
                  : sharpmesh::incircle(others[0], others[1], others[2], others[3]));
    }
    if (in * o < 0) empty.push_back(i);  // p_i strictly outside
  }
  CHECK((empty == plus || empty == minus));
  return true;
}

}  // namespace

TEST_CASE("perturbed predicates: cospherical lattice points get consistent nonzero signs") {
  Rng rng(6);
  for (int dim : {2, 3}) {
    const std::vector<int> radii2 = dim == 3 ? std::vector<int>{25, 50, 75, 125, 225}
                                             : std::vector<int>{25, 65, 325, 1105};
    int checked_triangulations = 0;
    for (int r2 : radii2) {
      const std::vector<P3> sphere = lattice_sphere(r2, dim == 2);
      REQUIRE(sphere.size() >= 8);
      for (int it = 0; it < 150; ++it) {
        const int n = dim + 2;
        std::vector<int> idx(sphere.size());
        std::iota(idx.begin(), idx.end(), 0);
        std::shuffle(idx.begin(), idx.end(), rng.gen);
        const P3 shift = {double(rng.integer(-9, 9)), double(rng.integer(-9, 9)),
                          dim == 3 ? double(rng.integer(-9, 9)) : 0.0};
        std::vector<P3> p(n);
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < 3; ++j) p[i][j] = sphere[idx[i]][j] + shift[j];
        const sharpmesh::PredicateCounters before = sharpmesh::predicate_counters();
        const int base = perturbed(p, dim);
        // Exactly cocircular/cospherical: the plain predicate is zero, the tie is counted.
        if (dim == 3) {
          REQUIRE(ref_insphere(p[0].data(), p[1].data(), p[2].data(), p[3].data(), p[4].data()) == 0);
          REQUIRE(sharpmesh::insphere(p[0].data(), p[1].data(), p[2].data(), p[3].data(),
                                      p[4].data()) == Sign::zero);
        } else {
          REQUIRE(ref_incircle(p[0].data(), p[1].data(), p[2].data(), p[3].data()) == 0);
          REQUIRE(sharpmesh::incircle(p[0].data(), p[1].data(), p[2].data(), p[3].data()) ==
                  Sign::zero);
        }
        CHECK(sharpmesh::predicate_counters().perturbed_ties == before.perturbed_ties + 1);
        std::vector<const double*> first;
        for (int i = 0; i < n - 1; ++i) first.push_back(p[i].data());
        if (orientation(first, dim) != 0) REQUIRE(base != 0);
        // The symbolic sign is the sign of the determinant with a concrete tiny lift.
        REQUIRE(base == ref_perturbed(p, dim));
        // It is a determinant of the points: antisymmetric under every permutation.
        std::vector<int> perm(n);
        std::iota(perm.begin(), perm.end(), 0);
        do {
          std::vector<P3> pp(n);
          for (int i = 0; i < n; ++i) pp[i] = p[perm[i]];
          REQUIRE(perturbed(pp, dim) == perm_sign(perm.data(), n) * base);
        } while (std::next_permutation(perm.begin(), perm.end()));
        // Invariant under exact scaling by powers of two (far into both ranges) and
        // translation by integers.
        for (int k : {-900, -400, 300, 900}) {
          std::vector<P3> ps = p;
          for (P3& x : ps)
            for (double& c : x) c = std::ldexp(c, k);
          REQUIRE(perturbed(ps, dim) == base);
        }
        // The perturbed Delaunay triangulation of the n points is one of their two
        // triangulations (exactly one of the two diagonals / of the 2-3 configurations).
        if (check_delaunay_is_a_triangulation(p, dim, true)) ++checked_triangulations;
      }
    }
    CHECK(checked_triangulations > 100);
  }
}

TEST_CASE("perturbed predicates: equal to the plain ones away from ties") {
  Rng rng(7);
  int triangulations = 0;
  for (int it = 0; it < 3000; ++it) {
    std::vector<P3> p(5);
    for (P3& x : p) x = rng.point(10);
    if (it % 2) {
      // Integer points: frequent ties, not all of them cospherical.
      for (P3& x : p)
        for (double& c : x) c = std::round(c / 4);
    }
    const int plain = si(sharpmesh::insphere(p[0].data(), p[1].data(), p[2].data(), p[3].data(),
                                             p[4].data()));
    if (plain != 0) REQUIRE(perturbed(p, 3) == plain);
    const int plain2 = si(sharpmesh::incircle(p[0].data(), p[1].data(), p[2].data(), p[3].data()));
    if (plain2 != 0) REQUIRE(perturbed(p, 2) == plain2);
    if (it % 2 && (plain == 0 || plain2 == 0)) {
      bool distinct = true;
      for (int i = 0; i < 5; ++i)
        for (int j = i + 1; j < 5; ++j) distinct = distinct && p[i] != p[j];
      if (distinct) REQUIRE(perturbed(p, 3) == ref_perturbed(p, 3));
      std::vector<P3> p4(p.begin(), p.begin() + 4);
      for (P3& x : p4) x[2] = 0;  // the 2D predicates ignore z; so must the reference
      bool distinct2 = true;
      for (int i = 0; i < 4; ++i)
        for (int j = i + 1; j < 4; ++j) distinct2 = distinct2 && p4[i] != p4[j];
      if (distinct2) REQUIRE(perturbed(p4, 2) == ref_perturbed(p4, 2));
    }
    if (check_delaunay_is_a_triangulation(p, 3, it % 2 == 1)) ++triangulations;
    std::vector<P3> p4(p.begin(), p.begin() + 4);
    check_delaunay_is_a_triangulation(p4, 2, it % 2 == 1);
  }
  CHECK(triangulations > 1000);
}

TEST_CASE("perturbed predicates: coplanar and duplicate points") {
  // Five coplanar points: every cofactor vanishes, so the result is zero.
  const double a[3] = {0, 0, 1}, b[3] = {1, 0, 1}, c[3] = {0, 1, 1}, d[3] = {1, 1, 1},
               e[3] = {3, 7, 1};
  CHECK(sharpmesh::insphere_perturbed(a, b, c, d, e) == Sign::zero);
  const double a2[2] = {0, 0}, b2[2] = {1, 1}, c2[2] = {2, 2}, d2[2] = {5, 5};
  CHECK(sharpmesh::incircle_perturbed(a2, b2, c2, d2) == Sign::zero);
  // Four coplanar (on a circle), e off the plane: a..d is flat, yet e decides.
  const double f[3] = {0, 0, 0}, g[3] = {2, 0, 0}, h[3] = {0, 2, 0}, k[3] = {2, 2, 0},
               top[3] = {1, 1, 5};
  CHECK(sharpmesh::insphere(f, g, h, k, top) == Sign::zero);
  CHECK(sharpmesh::insphere_perturbed(f, g, h, k, top) != Sign::zero);
  // Duplicates: deterministic, no crash.
  CHECK(sharpmesh::insphere_perturbed(f, g, h, top, f) ==
        sharpmesh::insphere_perturbed(f, g, h, top, f));
  CHECK(sharpmesh::orient3d(f, f, g, h) == Sign::zero);
  CHECK(sharpmesh::insphere(f, g, h, top, g) == Sign::zero);
}

TEST_CASE("predicate counters move on the exact paths only") {
  const double o[3] = {0, 0, 0}, x[3] = {1, 0, 0}, y[3] = {0, 1, 0}, z[3] = {0, 0, 1},
               w[3] = {0.25, 0.25, 0.25}, xy[3] = {1, 1, 0};
  sharpmesh::reset_predicate_counters();
  for (int i = 0; i < 10; ++i) {
    (void)sharpmesh::orient2d(o, x, y);
    (void)sharpmesh::orient3d(o, x, y, z);
    (void)sharpmesh::incircle(o, x, y, w);
    (void)sharpmesh::insphere(o, y, x, z, w);
    (void)sharpmesh::insphere_perturbed(o, y, x, z, w);
  }
  sharpmesh::PredicateCounters n = sharpmesh::predicate_counters();
  CHECK(n.orient2d_exact == 0);
  CHECK(n.orient3d_exact == 0);
  CHECK(n.incircle_exact == 0);
  CHECK(n.insphere_exact == 0);
  CHECK(n.perturbed_ties == 0);
  const double half[3] = {0.5, 0.5, 0};
  CHECK(sharpmesh::orient2d(x, y, half) == Sign::zero);
  CHECK(sharpmesh::orient3d(o, x, y, xy) == Sign::zero);
  CHECK(sharpmesh::incircle(o, x, y, xy) == Sign::zero);
  const double xyz[3] = {1, 1, 1};
  CHECK(sharpmesh::insphere(o, y, x, z, xyz) == Sign::zero);
  n = sharpmesh::predicate_counters();
  CHECK(n.orient2d_exact == 1);
  CHECK(n.orient3d_exact == 1);
  CHECK(n.incircle_exact == 1);
  CHECK(n.insphere_exact == 1);
  CHECK(sharpmesh::insphere_perturbed(o, y, x, z, xyz) != Sign::zero);
  n = sharpmesh::predicate_counters();
  CHECK(n.insphere_exact == 2);
  CHECK(n.perturbed_ties == 1);
  sharpmesh::reset_predicate_counters();
  n = sharpmesh::predicate_counters();
  CHECK(n.orient3d_exact + n.insphere_exact + n.perturbed_ties == 0);
}

TEST_CASE("predicates: integer inputs with wide spans (exact translated expansions)") {
  // Integer points have exact differences; with many bits the floating-point formula is
  // no longer exact and the translated expansion stage decides. Rotating lattice points
  // of a sphere by an integer quaternion matrix M (M M^T = |q|^4 I) keeps them exactly
  // cospherical; rotating by a Gaussian integer keeps circle points cocircular.
  Rng rng(8);
  const std::vector<P3> sphere = lattice_sphere(125, false);
  const std::vector<P3> circle = lattice_sphere(1105, true);
  for (int it = 0; it < 400; ++it) {
    const double w = rng.integer(-40, 40), x = rng.integer(-40, 40), y = rng.integer(-40, 40),
                 z = rng.integer(1, 40);
    const double M[3][3] = {{w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y)},
                            {2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x)},
                            {2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z}};
    const P3 shift = {double(rng.integer(-1 << 20, 1 << 20)), double(rng.integer(-1 << 20, 1 << 20)),
                      double(rng.integer(-1 << 20, 1 << 20))};
    std::vector<P3> p(5);
    for (P3& r : p) {
      const P3& s = sphere[rng.integer(0, int(sphere.size()) - 1)];
      for (int i = 0; i < 3; ++i) r[i] = shift[i] + M[i][0] * s[0] + M[i][1] * s[1] + M[i][2] * s[2];
    }
    const double *a = p[0].data(), *b = p[1].data(), *c = p[2].data(), *d = p[3].data(),
                 *e = p[4].data();
    REQUIRE(ref_insphere(a, b, c, d, e) == 0);
    REQUIRE(sharpmesh::insphere(a, b, c, d, e) == Sign::zero);
    REQUIRE(si(sharpmesh::orient3d(a, b, c, d)) == ref_orient3d(a, b, c, d));
    // Move one point by one unit: no longer cospherical, and tiny relative to the data.
    P3 f = p[4];
    f[rng.integer(0, 2)] += rng.integer(0, 1) ? 1 : -1;
    REQUIRE(si(sharpmesh::insphere(a, b, c, d, f.data())) == ref_insphere(a, b, c, d, f.data()));
    // Coplanar: e' = a + (b - a) * i + (c - a) * j with integers i, j.
    const double i = rng.integer(-5, 5), j = rng.integer(-5, 5);
    const P3 g = {a[0] + (b[0] - a[0]) * i + (c[0] - a[0]) * j, a[1] + (b[1] - a[1]) * i + (c[1] - a[1]) * j,
                  a[2] + (b[2] - a[2]) * i + (c[2] - a[2]) * j};
    REQUIRE(sharpmesh::orient3d(a, b, c, g.data()) == Sign::zero);
    P3 h = g;
    h[2] += 1;
    REQUIRE(si(sharpmesh::orient3d(a, b, c, h.data())) == ref_orient3d(a, b, c, h.data()));
    // 2D: Gaussian-integer rotation (u + iv)^2 of circle lattice points.
    const double u = rng.integer(-60, 60), v = rng.integer(1, 60);
    const double re = u * u - v * v, im = 2 * u * v;
    std::vector<P3> cp(4);
    for (P3& r : cp) {
      const P3& s = circle[rng.integer(0, int(circle.size()) - 1)];
      r = {shift[0] + re * s[0] - im * s[1], shift[1] + im * s[0] + re * s[1], 0};
    }
    REQUIRE(sharpmesh::incircle(cp[0].data(), cp[1].data(), cp[2].data(), cp[3].data()) == Sign::zero);
    cp[3][0] += 1;
    REQUIRE(si(sharpmesh::incircle(cp[0].data(), cp[1].data(), cp[2].data(), cp[3].data())) ==
            ref_incircle(cp[0].data(), cp[1].data(), cp[2].data(), cp[3].data()));
    // orient2d needs more than 26 bits: collinear points far apart.
    const double ox = rng.integer(-1 << 30, 1 << 30), oy = rng.integer(-1 << 30, 1 << 30);
    const double dx = rng.integer(-1 << 28, 1 << 28), dy = rng.integer(-1 << 28, 1 << 28);
    const double q0[2] = {ox, oy}, q1[2] = {ox + dx, oy + dy}, q2[2] = {ox - 3 * dx, oy - 3 * dy};
    REQUIRE(sharpmesh::orient2d(q0, q1, q2) == Sign::zero);
    const double q3[2] = {ox - 3 * dx, oy - 3 * dy + 1};
    REQUIRE(si(sharpmesh::orient2d(q0, q1, q3)) == ref_orient2d(q0, q1, q3));
    // Perturbed ties on these wide integers: antisymmetry under a transposition (for
    // distinct points; the samples above may repeat a point).
    bool distinct = true;
    for (int k = 0; k < 4; ++k) distinct = distinct && p[k] != p[4];
    if (distinct && sharpmesh::orient3d(a, b, c, d) != Sign::zero) {
      const Sign s = sharpmesh::insphere_perturbed(a, b, c, d, e);
      REQUIRE(s != Sign::zero);
      REQUIRE(sharpmesh::insphere_perturbed(b, a, c, d, e) == -s);
      REQUIRE(sharpmesh::insphere_perturbed(a, b, c, e, d) == -s);
    }
  }
}

TEST_CASE("predicate counters sum the exact calls of all threads") {
  sharpmesh::reset_predicate_counters();
  const int kThreads = 4, kCalls = 2000;
  std::vector<std::thread> threads;
  std::vector<int> wrong(kThreads, 0);
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([t, &wrong] {
      Rng rng(100 + t);
      for (int i = 0; i < kCalls; ++i) {
        // Coplanar integer points: always the exact path, always zero.
        const double a[3] = {double(rng.integer(0, 9)), double(rng.integer(0, 9)), 3};
        const double b[3] = {double(rng.integer(0, 9)), double(rng.integer(0, 9)), 3};
        const double c[3] = {double(rng.integer(0, 9)), double(rng.integer(0, 9)), 3};
        const double d[3] = {double(rng.integer(0, 9)), double(rng.integer(0, 9)), 3};
        if (sharpmesh::orient3d(a, b, c, d) != Sign::zero) ++wrong[t];
      }
    });
  for (auto& th : threads) th.join();
  for (int w : wrong) CHECK(w == 0);
  CHECK(sharpmesh::predicate_counters().orient3d_exact == std::uint64_t(kThreads) * kCalls);
}

TEST_CASE("insphere: the compensated stage decides second-order tangential moves, with tails") {
  // Four integer points on the sphere |p| = 25 and its pole (0, 0, 25), moved along the
  // tangent plane by delta: the determinant is -orient3d(a,b,c,d) * delta^2 (up to the
  // constant), i.e. second order in delta, so for delta = 2^-20..2^-40 it lies far below
  // the filter's bound but above the compensated stage's ~200 u^2 P; from delta ~ 2^-46
  // on it is below that and the expansions must decide. A full-mantissa delta makes the
  // differences inexact (tails), a power of two keeps them exact. Scaled by 2^k and
  // moved by a dyadic translation; every sign is compared with GMP.
  Rng rng(31);
  const P3 base[4] = {{15, 20, 0}, {20, 0, 15}, {0, -15, 20}, {-12, 16, 15}};
  int compensated = 0, expansion = 0;
  for (int j = 20; j <= 64; ++j) {
    for (int variant = 0; variant < 16; ++variant) {
      const bool full = variant & 1, along_y = variant & 2, negative = variant & 4,
                 swapped = variant & 8;
      const double frac = full ? rng.uniform(1.0, 2.0) : 1.0;
      const double delta = std::ldexp(negative ? -frac : frac, -j);
      for (const int k : {0, 300, -300, 150}) {
        for (const bool translate : {false, true}) {
          const P3 offset = translate ? P3{0.125, -0.75, 0.3125} : P3{0, 0, 0};
          std::array<P3, 5> p;
          for (int i = 0; i < 4; ++i)
            for (int c = 0; c < 3; ++c) p[i][c] = std::ldexp(base[i][c] + offset[c], k);
          const P3 e = {along_y ? 0 : delta, along_y ? delta : 0, 25};
          for (int c = 0; c < 3; ++c) p[4][c] = std::ldexp(e[c] + offset[c], k);
          if (swapped) std::swap(p[0], p[1]);
          const double *a = p[0].data(), *b = p[1].data(), *c = p[2].data(), *d = p[3].data(),
                       *x = p[4].data();
          sharpmesh::reset_predicate_counters();
          const int got = si(sharpmesh::insphere(a, b, c, d, x));
          const sharpmesh::PredicateCounters n = sharpmesh::predicate_counters();
          const int want = ref_insphere(a, b, c, d, x);
          REQUIRE(got == want);
          // e moved off the sphere, outside it (the translation may round tiny deltas away)
          if (!translate || j <= 48) CHECK(want == (swapped ? 1 : -1));
          CHECK(n.insphere_exact == 1);
          if (!translate) {
            // The regimes, measured by the stage counters: compensated up to 2^-40
            // (the filter fails from ~2^-20), expansions from 2^-50.
            if (j <= 40) CHECK(n.insphere_expansion == 0);
            if (j >= 50) CHECK(n.insphere_expansion == 1);
          }
          (n.insphere_expansion == 0 ? compensated : expansion)++;
        }
      }
    }
  }
  CHECK(compensated > 1000);
  CHECK(expansion > 1000);
}

TEST_CASE("insphere: the compensated stage near its bound agrees with exact arithmetic") {
  // Random spheres with points rounded onto them, then one point replaced by a
  // combination that is cospherical up to a random second-order amount: the stage
  // decides or hands over, and either way the sign must be exact.
  Rng rng(32);
  int decided = 0, handed_over = 0;
  for (int it = 0; it < 4000; ++it) {
    const double s = kScales[it % std::size(kScales)];
    const P3 ctr = rng.point(s);
    const double r = s * rng.uniform(0.1, 1.0);
    std::array<P3, 5> sp;
    for (auto& p : sp) {
      const double th = rng.uniform(0, 6.283185307179586), ph = rng.uniform(-1.5, 1.5);
      p = {ctr[0] + r * std::cos(th) * std::cos(ph), ctr[1] + r * std::sin(th) * std::cos(ph),
           ctr[2] + r * std::sin(ph)};
    }
    // The fifth point: the first moved by t = 2^-(25..62) r along (the rounding of) a
    // tangent direction w = (p - ctr) x z / |..| of the sphere: the determinant is then
    // ~ (t/r)^2 P plus first-order terms of the roundings, ~ u (t/r) P.
    const double nx = sp[0][0] - ctr[0], ny = sp[0][1] - ctr[1];
    const double nl = std::hypot(nx, ny);
    if (nl < 1e-3 * r) continue;
    const double t = std::ldexp(r, -rng.integer(25, 62)) * rng.uniform(-1, 1);
    sp[4] = {sp[0][0] + t * (ny / nl), sp[0][1] - t * (nx / nl), sp[0][2]};
    sharpmesh::reset_predicate_counters();
    const int got = si(sharpmesh::insphere(sp[0].data(), sp[1].data(), sp[2].data(),
                                           sp[3].data(), sp[4].data()));
    REQUIRE(got == ref_insphere(sp[0].data(), sp[1].data(), sp[2].data(), sp[3].data(),
                                sp[4].data()));
    const auto n = sharpmesh::predicate_counters();
    if (n.insphere_exact == 1) (n.insphere_expansion == 0 ? decided : handed_over)++;
  }
  MESSAGE("compensated decided " << decided << ", handed over " << handed_over);
  CHECK(decided > 100);
  CHECK(handed_over > 100);
}
