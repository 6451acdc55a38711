// Tests of FaceTriangulation (kernels/face_triangulation.hpp): validity after random and
// degenerate insertions, uniqueness of the perturbed CDT across insertion orders, the
// constrained Delaunay property by brute force with exact rationals (no vertex visible
// from a triangle lies strictly inside its circumcircle), constraints as edges, inside
// classification against exact shoelace areas, repeated constraint splits, conflict
// regions against the actual cavities, the exact diametral test, handles.
#include "sharpmesh/kernels/face_triangulation.hpp"

#include <doctest/doctest.h>
#include <gmpxx.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <ctime>
#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "sharpmesh/kernels/predicates.hpp"

using sharpmesh::FaceTriangulation;
using sharpmesh::Sign;
using sharpmesh::Vec2;
using sharpmesh::Vec3;
using FT = FaceTriangulation;
using VertexId = FT::VertexId;
using TriangleId = FT::TriangleId;
using Status = FT::Status;
using Kind = FT::ConstraintKind;

namespace {

// ------------------------------------------------------------------ exact references
struct Q2 {
  mpq_class x, y;
};
Q2 q2(const Vec2& p) { return {mpq_class(p[0]), mpq_class(p[1])}; }
Q2 q2(const FT& ft, VertexId v) { return q2(ft.point(v)); }

int orient(const Q2& a, const Q2& b, const Q2& c) {
  return sgn((a.x - c.x) * (b.y - c.y) - (a.y - c.y) * (b.x - c.x));
}
// Closed segments [p, q] and [r, s] intersect.
bool segments_meet(const Q2& p, const Q2& q, const Q2& r, const Q2& s) {
  const int o1 = orient(p, q, r), o2 = orient(p, q, s), o3 = orient(r, s, p), o4 = orient(r, s, q);
  if (o1 * o2 > 0 || o3 * o4 > 0) return false;
  if (o1 == 0 && o2 == 0) {  // collinear: overlap of the projections
    const bool use_x = p.x != q.x || r.x != s.x;
    const mpq_class a0 = use_x ? p.x : p.y, a1 = use_x ? q.x : q.y, b0 = use_x ? r.x : r.y,
                    b1 = use_x ? s.x : s.y;
    return std::max(std::min(a0, a1), std::min(b0, b1)) <= std::min(std::max(a0, a1), std::max(b0, b1));
  }
  return true;
}

// Triangles as global-id triples rotated to start at the smallest id (orientation kept).
using Tri3 = std::array<std::uint32_t, 3>;
std::vector<Tri3> triangle_set(const FT& ft) {
  std::vector<Tri3> out;
  ft.for_each_triangle([&](TriangleId t) {
    Tri3 g{ft.global_id(ft.vertex(t, 0)), ft.global_id(ft.vertex(t, 1)), ft.global_id(ft.vertex(t, 2))};
    while (g[0] > g[1] || g[0] > g[2]) g = {g[1], g[2], g[0]};
    out.push_back(g);
  });
  std::sort(out.begin(), out.end());
  return out;
}

void require_valid(const FT& ft) {
  std::string why;
  const bool ok = ft.is_valid(&why);
  INFO(why);
  REQUIRE(ok);
}

// Exact tests on doubles (kernels/predicates.hpp is tested against GMP on its own).
int orient_d(const double* a, const double* b, const double* c) {
  return sharpmesh::to_int(sharpmesh::orient2d(a, b, c));
}
bool segments_meet_d(const double* p, const double* q, const double* r, const double* s) {
  if (std::max(p[0], q[0]) < std::min(r[0], s[0]) || std::max(r[0], s[0]) < std::min(p[0], q[0]) ||
      std::max(p[1], q[1]) < std::min(r[1], s[1]) || std::max(r[1], s[1]) < std::min(p[1], q[1]))
    return false;  // disjoint bounding boxes
  Vec2 P(p[0], p[1]), Q(q[0], q[1]), R(r[0], r[1]), S(s[0], s[1]);
  const int o1 = orient_d(p, q, r), o2 = orient_d(p, q, s), o3 = orient_d(r, s, p), o4 = orient_d(r, s, q);
  if (o1 * o2 > 0 || o3 * o4 > 0) return false;
  if (o1 == 0 && o2 == 0) return segments_meet(q2(P), q2(Q), q2(R), q2(S));  // collinear
  return true;
}

// The constrained Delaunay property by brute force: for every finite triangle t and every
// vertex v strictly inside its circumcircle (exact), the segment from a point g strictly
// inside t (its rounded centroid when that is strictly inside, checked exactly; else the
// exact rational centroid) to v meets some constraint (other than at v itself). Returns
// a description of the first violation, or "". With honour_constraints false every vertex
// counts as visible (the plain Delaunay property).
std::string cdt_violation(const FT& ft, bool honour_constraints = true) {
  std::vector<std::array<VertexId, 2>> cons;
  std::string bad;
  ft.for_each_constraint([&](VertexId a, VertexId b, const FT::ConstraintInfo&) {
    if (honour_constraints) cons.push_back({a, b});
    if (!ft.is_edge(a, b) && bad.empty())
      bad = "constraint " + std::to_string(a) + "-" + std::to_string(b) + " is not an edge";
  });
  if (!bad.empty()) return bad;
  const std::size_t n = ft.num_vertices();
  ft.for_each_triangle([&](TriangleId t) {
    if (!bad.empty()) return;
    const VertexId a = ft.vertex(t, 0), b = ft.vertex(t, 1), c = ft.vertex(t, 2);
    const double *pa = ft.point_data(a), *pb = ft.point_data(b), *pc = ft.point_data(c);
    if (orient_d(pa, pb, pc) <= 0) {
      bad = "triangle " + std::to_string(t) + " is not counterclockwise";
      return;
    }
    const double g[2] = {(pa[0] + pb[0] + pc[0]) / 3, (pa[1] + pb[1] + pc[1]) / 3};
    const bool g_inside = orient_d(pa, pb, g) > 0 && orient_d(pb, pc, g) > 0 && orient_d(pc, pa, g) > 0;
    const Q2 A = q2(ft, a), B = q2(ft, b), C = q2(ft, c);
    const Q2 G = g_inside ? Q2{g[0], g[1]} : Q2{(A.x + B.x + C.x) / 3, (A.y + B.y + C.y) / 3};
    for (VertexId v = 0; v < n; ++v) {
      if (v == a || v == b || v == c) continue;
      const double* pv = ft.point_data(v);
      if (sharpmesh::incircle(pa, pb, pc, pv) != Sign::positive) continue;
      bool hidden = false;
      for (const auto& [p, q] : cons) {
        if (p == v || q == v) {
          // A constraint at v blocks only if the segment g-v runs along it.
          const Q2 V = q2(ft, v), W = q2(ft, p == v ? q : p);
          hidden = orient(G, V, W) == 0 && (G.x - V.x) * (W.x - V.x) + (G.y - V.y) * (W.y - V.y) > 0;
        } else if (g_inside) {
          hidden = segments_meet_d(g, pv, ft.point_data(p), ft.point_data(q));
        } else {
          hidden = segments_meet(G, q2(ft, v), q2(ft, p), q2(ft, q));
        }
        if (hidden) break;
      }
      if (!hidden) {
        bad = "triangle " + std::to_string(a) + " " + std::to_string(b) + " " + std::to_string(c) +
              " sees vertex " + std::to_string(v) + " inside its circumcircle";
        return;
      }
    }
  });
  return bad;
}

void check_cdt_brute_force(const FT& ft) {
  const std::string bad = cdt_violation(ft);
  INFO(bad);
  REQUIRE(bad.empty());
}

// The same vertices (shuffled) and constraints inserted into a fresh triangulation: the
// constrained Delaunay triangulation is unique, so it must equal ft whatever the history.
FT rebuild(const FT& ft, std::uint64_t seed) {
  FT out(ft.origin(), ft.u(), ft.v());
  std::vector<VertexId> order(ft.num_vertices());
  for (VertexId v = 0; v < order.size(); ++v) order[v] = v;
  std::mt19937_64 rng(seed);
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng() % i]);
  for (const VertexId v : order) REQUIRE(out.insert_2d(ft.point(v), ft.global_id(v)).inserted());
  ft.for_each_constraint([&](VertexId a, VertexId b, const FT::ConstraintInfo& info) {
    const auto r = out.insert_constraint(out.find_vertex(ft.global_id(a)),
                                         out.find_vertex(ft.global_id(b)), info.kind, info.tag);
    REQUIRE(r.status == Status::ok);
    REQUIRE(r.chain.size() == 2);
  });
  out.classify();
  return out;
}

std::vector<Vec2> random_points(std::size_t n, std::uint64_t seed, double scale = 1.0) {
  std::mt19937_64 rng(seed);
  std::vector<Vec2> p(n);
  for (auto& x : p) {
    x[0] = scale * static_cast<double>(rng() >> 11) * 0x1p-53;
    x[1] = scale * static_cast<double>(rng() >> 11) * 0x1p-53;
  }
  return p;
}

template <class T>
void shuffle(std::vector<T>& v, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng() % i]);
}

FT make_xy() { return FT(Vec3::Zero(), Vec3::UnitX(), Vec3::UnitY()); }

// Inserts points (global id = index) in the given order.
void insert_all(FT& ft, const std::vector<Vec2>& pts, const std::vector<std::size_t>& order) {
  for (const std::size_t k : order) {
    const auto r = ft.insert_2d(pts[k], static_cast<std::uint32_t>(k));
    REQUIRE(r.status == Status::ok);
  }
}

std::vector<std::size_t> iota(std::size_t n) {
  std::vector<std::size_t> o(n);
  for (std::size_t i = 0; i < n; ++i) o[i] = i;
  return o;
}

// Random pairwise non-crossing segments between points (exact test on the doubles).
std::vector<std::array<std::size_t, 2>> random_segments(const std::vector<Vec2>& pts,
                                                        std::size_t count, double max_len,
                                                        std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::array<std::size_t, 2>> segs;
  std::vector<Q2> P;
  for (const Vec2& p : pts) P.push_back(q2(p));
  for (std::size_t tries = 0; segs.size() < count && tries < 50 * count; ++tries) {
    const std::size_t a = rng() % pts.size(), b = rng() % pts.size();
    if (a == b || (pts[a] - pts[b]).norm() > max_len) continue;
    bool ok = true;
    for (const auto& s : segs) {
      const bool shares = s[0] == a || s[0] == b || s[1] == a || s[1] == b;
      if (shares) {
        const std::size_t c = s[0] == a || s[0] == b ? s[0] : s[1];
        const std::size_t o1 = c == a ? b : a, o2 = s[0] == c ? s[1] : s[0];
        if (orient(P[c], P[o1], P[o2]) == 0) ok = false;  // overlapping collinear
      } else if (segments_meet(P[a], P[b], P[s[0]], P[s[1]])) {
        ok = false;
      }
      if (!ok) break;
    }
    if (ok) segs.push_back({a, b});
  }
  return segs;
}

// Exact area of the inside triangles (twice the area, as a rational).
mpq_class inside_area2(const FT& ft) {
  mpq_class area = 0;
  ft.for_each_inside_triangle([&](TriangleId t) {
    const Q2 a = q2(ft, ft.vertex(t, 0)), b = q2(ft, ft.vertex(t, 1)), c = q2(ft, ft.vertex(t, 2));
    area += (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  });
  return area;
}

// Twice the signed shoelace area of a loop.
mpq_class shoelace2(const std::vector<Vec2>& loop) {
  mpq_class s = 0;
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const Q2 a = q2(loop[i]), b = q2(loop[(i + 1) % loop.size()]);
    s += a.x * b.y - a.y * b.x;
  }
  return s;
}

}  // namespace

// ===================================================================================

TEST_CASE("in_diametral_circle is exact") {
  using sharpmesh::in_diametral_circle;
  using sharpmesh::in_diametral_sphere;
  const double a[2] = {0, 0}, b[2] = {2, 0};
  const double on[2] = {1, 1}, in[2] = {1, std::nextafter(1.0, 0.0)},
               out[2] = {1, std::nextafter(1.0, 2.0)};
  CHECK(in_diametral_circle(a, b, on) == Sign::zero);
  CHECK(in_diametral_circle(a, b, in) == Sign::positive);
  CHECK(in_diametral_circle(a, b, out) == Sign::negative);
  CHECK(in_diametral_circle(a, b, a) == Sign::zero);
  // Against rationals on random near-degenerate inputs of mixed magnitudes.
  std::mt19937_64 rng(7);
  for (int it = 0; it < 20000; ++it) {
    const int e = static_cast<int>(rng() % 1200) - 600;
    double A[3], B[3], P[3];
    for (int k = 0; k < 3; ++k) {
      A[k] = std::ldexp(static_cast<double>(rng() % 2001) - 1000.0, e);
      B[k] = std::ldexp(static_cast<double>(rng() % 2001) - 1000.0, e);
      // p near the sphere: the midpoint plus a rounded offset of half the length
      P[k] = std::ldexp(static_cast<double>(rng() % 2001) - 1000.0, e) * (1 + 0x1p-50 * (rng() % 5));
    }
    for (int dim = 2; dim <= 3; ++dim) {
      mpq_class dot = 0;
      for (int k = 0; k < dim; ++k) dot += (mpq_class(A[k]) - P[k]) * (mpq_class(B[k]) - P[k]);
      const Sign want = dot < 0 ? Sign::positive : dot > 0 ? Sign::negative : Sign::zero;
      const Sign got = dim == 2 ? in_diametral_circle(A, B, P) : in_diametral_sphere(A, B, P);
      REQUIRE(got == want);
    }
  }
  // Exactly on the circle with huge and tiny coordinates (integer Pythagorean points
  // scaled by powers of two).
  for (const int e : {-1070, -600, 0, 600, 960}) {
    const double A2[2] = {std::ldexp(-5.0, e), 0}, B2[2] = {std::ldexp(5.0, e), 0};
    const double P2[2] = {std::ldexp(3.0, e), std::ldexp(4.0, e)};
    CHECK(in_diametral_circle(A2, B2, P2) == Sign::zero);
  }
}

TEST_CASE("random points: valid, and the same triangulation in every insertion order") {
  const auto pts = random_points(300, 11);
  std::vector<Tri3> first;
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    FT ft = make_xy();
    auto order = iota(pts.size());
    shuffle(order, seed);
    insert_all(ft, pts, order);
    require_valid(ft);
    CHECK(ft.num_vertices() == pts.size());
    CHECK(ft.num_triangles() + ft.num_ghosts() == 2 * pts.size() - 2);
    const auto set = triangle_set(ft);
    if (seed == 0) {
      first = set;
      check_cdt_brute_force(ft);
    } else {
      CHECK(set == first);
    }
  }
  // Batch insertion gives the same triangulation.
  FT ft = make_xy();
  std::vector<Vec3> p3;
  std::vector<std::uint32_t> ids;
  for (std::size_t k = 0; k < pts.size(); ++k) {
    p3.emplace_back(pts[k][0], pts[k][1], 0.0);
    ids.push_back(static_cast<std::uint32_t>(k));
  }
  std::vector<VertexId> vertex_of;
  CHECK(ft.insert_points(p3, ids, &vertex_of) == pts.size());
  require_valid(ft);
  CHECK(triangle_set(ft) == first);
  for (std::size_t k = 0; k < pts.size(); ++k) CHECK(ft.global_id(vertex_of[k]) == k);
}

TEST_CASE("degenerate sets: grid, cocircular lattice points, collinear runs, duplicates") {
  SUBCASE("integer grid (every cell cocircular)") {
    std::vector<Vec2> pts;
    for (int i = 0; i < 25; ++i)
      for (int j = 0; j < 25; ++j) pts.emplace_back(i, j);
    std::vector<Tri3> first;
    for (std::uint64_t seed = 0; seed < 3; ++seed) {
      FT ft = make_xy();
      auto order = iota(pts.size());
      if (seed > 0) shuffle(order, seed);  // seed 0: row by row (collinear first row)
      insert_all(ft, pts, order);
      require_valid(ft);
      if (seed == 0) {
        first = triangle_set(ft);
        check_cdt_brute_force(ft);
      } else {
        CHECK(triangle_set(ft) == first);
      }
    }
  }
  SUBCASE("lattice points on one circle, plus its center") {
    std::vector<Vec2> pts{Vec2(0, 0)};
    const int r2 = 5525;  // 5^2 * 13 * 17: many lattice points
    for (int x = -75; x <= 75; ++x)
      for (int y = -75; y <= 75; ++y)
        if (x * x + y * y == r2) pts.emplace_back(x, y);
    REQUIRE(pts.size() > 40);
    std::vector<Tri3> first;
    for (std::uint64_t seed = 0; seed < 3; ++seed) {
      FT ft = make_xy();
      auto order = iota(pts.size());
      shuffle(order, seed);
      insert_all(ft, pts, order);
      require_valid(ft);
      if (seed == 0) first = triangle_set(ft);
      else CHECK(triangle_set(ft) == first);
    }
  }
  SUBCASE("collinear points first, then the rest; duplicates refused") {
    FT ft = make_xy();
    for (int i = 0; i < 40; ++i) {
      REQUIRE(ft.insert_2d(Vec2(0.5 * ((i * 17) % 40), 0.25 * ((i * 17) % 40)), i).inserted());
      CHECK(ft.dimension() == (i == 0 ? 0 : 1));
    }
    CHECK(ft.num_triangles() == 0);
    const auto dup = ft.insert_2d(Vec2(0.5 * 3, 0.25 * 3), 999);
    CHECK(dup.status == Status::duplicate);
    CHECK(ft.global_id(dup.vertex) == 19);  // 19 * 17 % 40 == 3
    CHECK(ft.find_vertex(999) == FT::kNoVertex);
    std::vector<VertexId> nb;
    ft.neighbors(19, nb);  // the points k = 2 and k = 4 along the line
    CHECK(nb == std::vector<VertexId>{12, 26});
    FT::ConflictRegion region;
    ft.conflict_region(Vec2(1, 5), FT::kNoVertex, region);
    CHECK(region.vertices.size() == 40);
    CHECK(ft.insert_constraint(0, 1, Kind::interior).status == Status::degenerate);
    REQUIRE(ft.insert_2d(Vec2(1, 5), 100).inserted());
    CHECK(ft.dimension() == 2);
    require_valid(ft);
    CHECK(ft.num_triangles() == 39);
    const auto pts = random_points(100, 5, 20.0);
    for (std::size_t k = 0; k < pts.size(); ++k) REQUIRE(ft.insert_2d(pts[k], 200 + k).inserted());
    require_valid(ft);
    CHECK(ft.insert_2d(pts[7], 5000).status == Status::duplicate);
    CHECK(ft.insert_2d(pts[7], 5000).vertex == ft.find_vertex(207));
    check_cdt_brute_force(ft);
  }
  SUBCASE("points on the hull lines and outside it") {
    FT ft = make_xy();
    std::vector<Vec2> pts{Vec2(0, 0), Vec2(4, 0), Vec2(0, 4)};
    for (int i = 1; i < 4; ++i) pts.emplace_back(i, 0), pts.emplace_back(0, i), pts.emplace_back(i, 4 - i);
    for (int i = 5; i < 9; ++i) pts.emplace_back(i, 0), pts.emplace_back(-i + 4, i);  // beyond
    for (std::size_t k = 0; k < pts.size(); ++k) REQUIRE(ft.insert_2d(pts[k], k).inserted());
    require_valid(ft);
    check_cdt_brute_force(ft);
  }
}

TEST_CASE("constraints become edges; constrained Delaunay by brute force") {
  const auto pts = random_points(160, 21);
  const auto segs = random_segments(pts, 50, 0.5, 22);
  REQUIRE(segs.size() >= 30);
  std::vector<Tri3> first;
  for (std::uint64_t seed = 0; seed < 3; ++seed) {
    FT ft = make_xy();
    auto order = iota(pts.size());
    shuffle(order, seed);
    // Half of the points, then the constraints among them, then the rest: the rest are
    // inserted into a constrained triangulation.
    std::vector<std::size_t> first_half(order.begin(), order.begin() + 80),
        second_half(order.begin() + 80, order.end());
    insert_all(ft, pts, first_half);
    auto seg_order = iota(segs.size());
    shuffle(seg_order, seed + 100);
    std::vector<char> done(segs.size(), 0);
    auto try_segments = [&]() {
      for (const std::size_t s : seg_order) {
        if (done[s]) continue;
        const VertexId a = ft.find_vertex(segs[s][0]), b = ft.find_vertex(segs[s][1]);
        if (a == FT::kNoVertex || b == FT::kNoVertex) continue;
        const auto r = ft.insert_constraint(a, b, Kind::interior, static_cast<std::uint32_t>(s));
        REQUIRE(r.status == Status::ok);
        REQUIRE(r.chain.front() == a);
        REQUIRE(r.chain.back() == b);
        for (std::size_t j = 0; j + 1 < r.chain.size(); ++j) {
          REQUIRE(ft.is_constraint(r.chain[j], r.chain[j + 1]));
          REQUIRE(ft.is_edge(r.chain[j], r.chain[j + 1]));
        }
        done[s] = 1;
      }
    };
    try_segments();
    require_valid(ft);
    for (const std::size_t k : second_half) {
      const auto r = ft.insert_2d(pts[k], static_cast<std::uint32_t>(k));
      REQUIRE(r.status == Status::ok);  // random points never land on a constraint
    }
    try_segments();
    require_valid(ft);
    for (std::size_t s = 0; s < segs.size(); ++s) {
      CHECK(done[s]);
      FT::ConstraintInfo info;
      REQUIRE(ft.constraint_info(ft.find_vertex(segs[s][0]), ft.find_vertex(segs[s][1]), info));
      CHECK(info.tag == s);
      CHECK(info.kind == Kind::interior);
    }
    if (seed == 0) {
      first = triangle_set(ft);
      check_cdt_brute_force(ft);
    } else {
      CHECK(triangle_set(ft) == first);  // the CDT is unique
    }
  }
}

TEST_CASE("a constraint crossing many edges, through collinear vertices; crossings refused") {
  FT ft = make_xy();
  auto pts = random_points(3000, 31);
  for (std::size_t k = 0; k < pts.size(); ++k) REQUIRE(ft.insert_2d(pts[k], k).inserted());
  // Endpoints outside the cloud and collinear vertices on the segment y = 0.5.
  const VertexId a = ft.insert_2d(Vec2(-0.1, 0.5), 10000).vertex;
  const VertexId b = ft.insert_2d(Vec2(1.1, 0.5), 10001).vertex;
  const VertexId m1 = ft.insert_2d(Vec2(0.25, 0.5), 10002).vertex;
  const VertexId m2 = ft.insert_2d(Vec2(0.75, 0.5), 10003).vertex;
  const auto r = ft.insert_constraint(a, b, Kind::interior, 7);
  REQUIRE(r.status == Status::ok);
  CHECK(r.chain == std::vector<VertexId>{a, m1, m2, b});
  require_valid(ft);
  CHECK(ft.num_constraints() == 3);
  // A zigzag of steep constraints crossing many edges each.
  std::vector<VertexId> zig;
  for (int i = 0; i <= 8; ++i)
    zig.push_back(ft.insert_2d(Vec2(0.05 + 0.1 * i, i % 2 ? 1.05 : 0.55), 20000 + i).vertex);
  for (std::size_t i = 0; i + 1 < zig.size(); ++i)
    REQUIRE(ft.insert_constraint(zig[i], zig[i + 1], Kind::interior).status == Status::ok);
  require_valid(ft);
  // A segment crossing the first constraint is refused and nothing changes.
  const VertexId c = ft.insert_2d(Vec2(0.5, -0.1), 30000).vertex;
  const VertexId d = ft.insert_2d(Vec2(0.52, 0.9), 30001).vertex;
  const auto before = triangle_set(ft);
  const std::size_t cons_before = ft.num_constraints();
  FT::Changes ch;
  const auto x = ft.insert_constraint(c, d, Kind::interior, FT::kNoTag, &ch);
  CHECK(x.status == Status::crossing);
  CHECK(ft.is_constraint(x.a, x.b));
  CHECK(ch.created.empty());
  CHECK(ch.removed.empty());
  CHECK(triangle_set(ft) == before);
  CHECK(ft.num_constraints() == cons_before);
  require_valid(ft);
  // A point on a constraint is refused too (use split_constraint).
  const auto on = ft.insert_2d(Vec2(0.5, 0.5), 30002);
  CHECK(on.status == Status::on_constraint);
  CHECK(((on.a == m1 && on.b == m2) || (on.a == m2 && on.b == m1)));
  CHECK(triangle_set(ft) == before);
}

TEST_CASE("L-shaped face with a square hole, an interior segment and isolated points") {
  // A tilted frame, to exercise the projection as well.
  const Vec3 origin(1.0, -2.0, 0.5);
  const Vec3 u = Vec3(1, 2, 2).normalized();
  const Vec3 v = Vec3(2, 1, -2).normalized();
  FT ft(origin, u, v);
  const std::vector<Vec2> outer{Vec2(0, 0), Vec2(6, 0), Vec2(6, 2), Vec2(2, 2), Vec2(2, 6), Vec2(0, 6)};
  const std::vector<Vec2> hole{Vec2(0.5, 0.5), Vec2(0.5, 1.5), Vec2(1.5, 1.5), Vec2(1.5, 0.5)};  // CW
  const std::vector<Vec2> box{Vec2(-3, -3), Vec2(9, -3), Vec2(9, 9), Vec2(-3, 9)};
  std::uint32_t next_id = 0;
  auto add = [&](const Vec2& q) {
    const auto r = ft.insert_2d(q, next_id++);
    REQUIRE(r.inserted());
    return r.vertex;
  };
  std::vector<VertexId> outer_v, hole_v;
  for (const Vec2& q : box) add(q);  // points outside the face, in the same triangulation
  for (const Vec2& q : outer) outer_v.push_back(add(q));
  for (const Vec2& q : hole) hole_v.push_back(add(q));
  // Interior segment and isolated points.
  const VertexId s0 = add(Vec2(3, 0.5)), s1 = add(Vec2(5, 1.5));
  for (const Vec2& q : {Vec2(1, 4), Vec2(0.3, 5.5), Vec2(4, 1)}) add(q);
  for (const Vec2& q : random_points(200, 41, 6.0)) add(q);
  for (std::size_t i = 0; i < outer_v.size(); ++i)
    REQUIRE(ft.insert_constraint(outer_v[i], outer_v[(i + 1) % outer_v.size()], Kind::boundary, i)
                .status == Status::ok);
  CHECK(!ft.is_classified());
  for (std::size_t i = 0; i < hole_v.size(); ++i)
    REQUIRE(ft.insert_constraint(hole_v[i], hole_v[(i + 1) % hole_v.size()], Kind::boundary)
                .status == Status::ok);
  REQUIRE(ft.insert_constraint(s0, s1, Kind::interior).status == Status::ok);
  REQUIRE(ft.classify());
  CHECK(ft.is_classified());
  require_valid(ft);
  const mpq_class want = shoelace2(outer) + shoelace2(hole);
  CHECK(want == 38);  // twice the area: L = 6*2 + 2*4 = 20, hole = 1
  CHECK(inside_area2(ft) == want);
  using FP = FT::FacePosition;
  CHECK(ft.face_position(Vec2(1, 3)) == FP::inside);
  CHECK(ft.face_position(Vec2(1, 1)) == FP::outside);  // in the hole
  CHECK(ft.face_position(Vec2(4, 4)) == FP::outside);  // in the L's notch
  CHECK(ft.face_position(Vec2(20, 4)) == FP::outside);  // outside the hull
  CHECK(ft.face_position(Vec2(3, 0)) == FP::boundary);
  CHECK(ft.face_position(Vec2(2, 2)) == FP::boundary);   // a loop vertex
  CHECK(ft.face_position(Vec2(0.5, 1)) == FP::boundary);  // on the hole
  CHECK(ft.face_position(Vec2(4, 1)) == FP::inside);      // isolated point
  CHECK(ft.face_position(Vec2(4, 1.0)) == FP::inside);
  CHECK(ft.face_position(Vec2(3, 0.5)) == FP::inside);    // end of the interior segment
  CHECK(ft.face_position(Vec2(4, 1.0 + 0.0)) == FP::inside);
  // The 3D overload projects.
  CHECK(ft.face_position(ft.to_world(Vec2(1, 3))) == FP::inside);
  // Diametral circles of the loop edge (0,0)-(6,0): (3, 2.9) inside, (3, 3) on it.
  CHECK(ft.in_diametral_circle(outer_v[0], outer_v[1], Vec2(3, 2.9)) == Sign::positive);
  CHECK(ft.in_diametral_circle(outer_v[0], outer_v[1], Vec2(3, 3)) == Sign::zero);
  CHECK(ft.in_diametral_circle(outer_v[0], outer_v[1], outer_v[3]) == Sign::positive);  // (2,2)
  CHECK(ft.in_diametral_circle(outer_v[0], outer_v[1], outer_v[4]) == Sign::negative);  // (2,6)
  CHECK(ft.face_position(ft.to_world(Vec2(1, 1))) == FP::outside);
  check_cdt_brute_force(ft);

  // Points inserted later keep the classification up to date.
  for (const Vec2& q : random_points(300, 42, 9.0)) ft.insert_2d(q - Vec2(1.5, 1.5), next_id++);
  CHECK(ft.is_classified());
  require_valid(ft);
  CHECK(inside_area2(ft) == want);
  // Split every boundary edge of the L a few times at rounded 3D midpoints; the face is
  // then the polygon through the split points (exact shoelace of the refined loops).
  std::vector<VertexId> loop = outer_v;
  for (int round = 0; round < 4; ++round) {
    std::vector<VertexId> refined;
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const VertexId a = loop[i], b = loop[(i + 1) % loop.size()];
      refined.push_back(a);
      const Vec3 mid = 0.5 * (ft.world_point(a) + ft.world_point(b));
      const auto r = ft.split_constraint(a, b, mid, next_id++);
      REQUIRE(r.status == Status::ok);
      CHECK(ft.is_constraint(a, r.vertex));
      CHECK(ft.is_constraint(r.vertex, b));
      CHECK(!ft.is_constraint(a, b));
      refined.push_back(r.vertex);
    }
    loop = refined;
    CHECK(ft.is_classified());
    require_valid(ft);
  }
  std::vector<Vec2> loop_pts;
  for (const VertexId w : loop) loop_pts.push_back(ft.point(w));
  const mpq_class refined_area = shoelace2(loop_pts) + shoelace2(hole);
  CHECK(inside_area2(ft) == refined_area);
  // A fresh classification agrees with the maintained one.
  std::vector<TriangleId> inside_before;
  ft.for_each_inside_triangle([&](TriangleId t) { inside_before.push_back(t); });
  REQUIRE(ft.classify());
  std::vector<TriangleId> inside_after;
  ft.for_each_inside_triangle([&](TriangleId t) { inside_after.push_back(t); });
  CHECK(inside_before == inside_after);
  check_cdt_brute_force(ft);
}

TEST_CASE("two loops sharing an edge: boundary edges count modulo 2") {
  FT ft = make_xy();
  // Squares [0,1]^2 and [1,2]x[0,1] as two outer loops (a facet of two parts sharing an
  // edge): together the rectangle; the shared edge becomes interior.
  std::vector<VertexId> v;
  for (const Vec2& q : {Vec2(0, 0), Vec2(1, 0), Vec2(2, 0), Vec2(2, 1), Vec2(1, 1), Vec2(0, 1)})
    v.push_back(ft.insert_2d(q, static_cast<std::uint32_t>(v.size())).vertex);
  for (const auto& loop : {std::vector<int>{0, 1, 4, 5}, std::vector<int>{1, 2, 3, 4}})
    for (std::size_t i = 0; i < loop.size(); ++i)
      REQUIRE(ft.insert_constraint(v[loop[i]], v[loop[(i + 1) % loop.size()]], Kind::boundary)
                  .status == Status::ok);
  REQUIRE(ft.classify());
  require_valid(ft);
  CHECK(inside_area2(ft) == 4);
  FT::ConstraintInfo info;
  REQUIRE(ft.constraint_info(v[1], v[4], info));
  CHECK(info.kind == Kind::interior);
  CHECK(ft.face_position(Vec2(1, 0.5)) == FT::FacePosition::inside);
  // An open loop is reported as inconsistent.
  FT open = make_xy();
  std::vector<VertexId> w;
  for (const Vec2& q : {Vec2(0, 0), Vec2(1, 0), Vec2(1, 1), Vec2(0, 1)})
    w.push_back(open.insert_2d(q, static_cast<std::uint32_t>(w.size())).vertex);
  for (int i = 0; i < 3; ++i) open.insert_constraint(w[i], w[i + 1], Kind::boundary);
  CHECK(!open.classify());
  CHECK(!open.classification_consistent());
}

TEST_CASE("splitting a constraint many times") {
  // A constraint at an awkward angle in a tilted 3D frame, split 1500 times at rounded
  // midpoints of its pieces (never exactly on the segment in the frame), with points
  // around it, and hull constraints split too.
  const Vec3 origin(0.3, 0.1, -0.7);
  const Vec3 u = Vec3(0.6, 0.8, 0).normalized();
  const Vec3 v = Vec3(-0.48, 0.36, 0.8).normalized();
  FT ft(origin, u, v);
  std::uint32_t id = 0;
  auto add3 = [&](const Vec3& p) {
    const auto r = ft.insert(p, id++);
    REQUIRE(r.inserted());
    return r.vertex;
  };
  auto world = [&](double s, double t) { return Vec3(origin + s * u + t * v); };
  const VertexId c0 = add3(world(0, 0)), c1 = add3(world(3, 0)), c2 = add3(world(3, 3)),
                 c3 = add3(world(0, 3));
  const std::vector<VertexId> square{c0, c1, c2, c3};
  const VertexId a = add3(world(0.1, 0.2)), b = add3(world(2.9, 2.3));
  for (const Vec2& q : random_points(400, 51, 3.0)) add3(world(q[0], q[1]));
  for (std::size_t i = 0; i < 4; ++i)
    REQUIRE(ft.insert_constraint(square[i], square[(i + 1) % 4], Kind::boundary).status == Status::ok);
  REQUIRE(ft.insert_constraint(a, b, Kind::interior, 42).status == Status::ok);
  REQUIRE(ft.classify());
  // pieces: ordered chain along a -> b
  std::vector<VertexId> chain{a, b};
  std::mt19937_64 rng(52);
  std::size_t splits = 0, refused = 0;
  while (splits < 1500) {
    const std::size_t i = rng() % (chain.size() - 1);
    const VertexId x = chain[i], y = chain[i + 1];
    const Vec3 mid = 0.5 * (ft.world_point(x) + ft.world_point(y));
    FT::Changes ch;
    const auto r = ft.split_constraint(x, y, mid, id++, &ch);
    if (r.status != Status::ok) {
      // Only possible when the rounded midpoint hits a vertex or another constraint.
      ++refused;
      CHECK(ch.created.empty());
      continue;
    }
    ++splits;
    chain.insert(chain.begin() + static_cast<std::ptrdiff_t>(i) + 1, r.vertex);
    for (const auto& h : ch.created) CHECK(ft.is_alive(h));
    for (const auto& h : ch.removed) CHECK(!ft.is_alive(h));
    if (splits % 250 == 0) require_valid(ft);
  }
  CHECK(refused == 0);
  require_valid(ft);
  for (std::size_t i = 0; i + 1 < chain.size(); ++i) {
    FT::ConstraintInfo info;
    REQUIRE(ft.constraint_info(chain[i], chain[i + 1], info));
    CHECK(info.tag == 42);
    REQUIRE(ft.is_edge(chain[i], chain[i + 1]));
  }
  CHECK(ft.num_constraints() == 4 + chain.size() - 1);
  std::vector<Vec2> corners;
  for (const VertexId c : square) corners.push_back(ft.point(c));
  CHECK(inside_area2(ft) == shoelace2(corners));  // about 18 (corners rounded by the frame)
  CHECK(ft.is_classified());
  check_cdt_brute_force(ft);
  CHECK(triangle_set(rebuild(ft, 3)) == triangle_set(ft));
  // Split the hull (boundary) constraints too: the face grows or shrinks by slivers of
  // rounding width, the classification follows.
  for (int k = 0; k < 200; ++k) {
    const VertexId x = square[k % 4], y = square[(k + 1) % 4];
    // find the piece starting at x along the side: split the piece (x, next)
    std::vector<VertexId> nb;
    ft.neighbors(x, nb);
    for (const VertexId w : nb) {
      if (!ft.is_constraint(x, w)) continue;
      FT::ConstraintInfo info;
      ft.constraint_info(x, w, info);
      if (info.kind != Kind::boundary) continue;
      // the piece from x towards y
      const Vec2 d = ft.point(w) - ft.point(x), e = ft.point(y) - ft.point(x);
      if (d.dot(e) <= 0) continue;
      const auto r = ft.split_constraint(x, w, 0.5 * (ft.world_point(x) + ft.world_point(w)), id++);
      CHECK(r.status == Status::ok);
      break;
    }
  }
  require_valid(ft);
  std::vector<TriangleId> before;
  ft.for_each_inside_triangle([&](TriangleId t) { before.push_back(t); });
  REQUIRE(ft.classify());
  std::vector<TriangleId> after;
  ft.for_each_inside_triangle([&](TriangleId t) { after.push_back(t); });
  CHECK(before == after);
  const FT fresh = rebuild(ft, 4);
  CHECK(triangle_set(fresh) == triangle_set(ft));
  CHECK(inside_area2(fresh) == inside_area2(ft));
}

TEST_CASE("splits at points well off the segment") {
  // The split point far from the segment (the caller's business): the fast path's cavity
  // is not star-shaped, the general path (unmark, Lawson, insert, re-insert halves) runs.
  FT ft = make_xy();
  const auto pts = random_points(300, 97, 10.0);
  for (std::size_t k = 0; k < pts.size(); ++k) ft.insert_2d(pts[k], k);
  const VertexId a = ft.insert_2d(Vec2(1, 5), 1000).vertex, b = ft.insert_2d(Vec2(9, 5), 1001).vertex;
  REQUIRE(ft.insert_constraint(a, b, Kind::interior, 5).status == Status::ok);
  std::uint32_t id = 2000;
  std::vector<VertexId> chain{a, b};
  std::mt19937_64 rng(98);
  int done = 0;
  for (int it = 0; it < 60; ++it) {
    const std::size_t i = rng() % (chain.size() - 1);
    const Vec2 m = 0.5 * (ft.point(chain[i]) + ft.point(chain[i + 1])) +
                   Vec2(0, (static_cast<double>(rng() % 1000) - 500) * 6e-4 * (ft.point(chain[i]) - ft.point(chain[i + 1])).norm());
    const auto before = triangle_set(ft);
    const auto r = ft.split_constraint_2d(chain[i], chain[i + 1], m, id++);
    if (r.status == Status::ok) {
      chain.insert(chain.begin() + static_cast<std::ptrdiff_t>(i) + 1, r.vertex);
      ++done;
    } else {
      CHECK((r.status == Status::crossing || r.status == Status::vertex_on_segment));
      CHECK(triangle_set(ft) == before);
    }
    require_valid(ft);
  }
  CHECK(done > 30);
  check_cdt_brute_force(ft);
  CHECK(triangle_set(rebuild(ft, 5)) == triangle_set(ft));
}

TEST_CASE("split_constraint refuses what it cannot do, modifying nothing") {
  FT ft = make_xy();
  const VertexId a = ft.insert_2d(Vec2(0, 0), 0).vertex, b = ft.insert_2d(Vec2(4, 0), 1).vertex;
  const VertexId c = ft.insert_2d(Vec2(2, 3), 2).vertex, d = ft.insert_2d(Vec2(2, -3), 3).vertex;
  const VertexId e = ft.insert_2d(Vec2(1, 1), 4).vertex;
  REQUIRE(ft.insert_constraint(a, b, Kind::boundary).status == Status::ok);
  REQUIRE(ft.insert_constraint(c, e, Kind::interior).status == Status::ok);
  const auto before = triangle_set(ft);
  CHECK(ft.split_constraint_2d(a, c, Vec2(1, 1.5), 10).status == Status::not_a_constraint);
  CHECK(ft.split_constraint_2d(a, b, Vec2(1, 1), 10).status == Status::duplicate);
  CHECK(ft.split_constraint_2d(a, b, Vec2(0, 0), 10).status == Status::duplicate);
  CHECK(ft.split_constraint_2d(a, b, Vec2(4, 0), 10).vertex == b);
  // p on the other constraint (c, e): c + 0.5 (e - c) = (1.5, 2)
  const auto on = ft.split_constraint_2d(a, b, Vec2(1.5, 2), 10);
  CHECK(on.status == Status::on_constraint);
  // a-p would cross (c, e)
  CHECK(ft.split_constraint_2d(a, b, Vec2(2, 2.5), 10).status == Status::crossing);
  // a vertex on a-p: p = (2, 2) puts e = (1, 1) on segment a-p
  const auto vs = ft.split_constraint_2d(a, b, Vec2(2, 2), 10);
  CHECK(vs.status == Status::vertex_on_segment);
  CHECK(vs.vertex == e);
  CHECK(triangle_set(ft) == before);
  CHECK(ft.is_constraint(a, b));
  CHECK(ft.find_vertex(10) == FT::kNoVertex);
  require_valid(ft);
  // Exactly on the segment, and off it on either side: all fine.
  REQUIRE(ft.split_constraint_2d(a, b, Vec2(2, 0), 10).status == Status::ok);
  const VertexId m = ft.find_vertex(10);
  REQUIRE(ft.split_constraint_2d(a, m, Vec2(1, 1e-17), 11).status == Status::ok);
  REQUIRE(ft.split_constraint_2d(m, b, Vec2(3, -1e-17), 12).status == Status::ok);
  require_valid(ft);
  CHECK(ft.num_constraints() == 5);
  (void)d;
}

TEST_CASE("conflict region: equals the cavity of the following insertion, modifies nothing") {
  FT ft = make_xy();
  const auto pts = random_points(400, 61);
  for (std::size_t k = 0; k < pts.size(); ++k) ft.insert_2d(pts[k], k);
  const auto segs = random_segments(pts, 60, 0.3, 62);
  for (const auto& s : segs)
    REQUIRE(ft.insert_constraint(ft.find_vertex(s[0]), ft.find_vertex(s[1]), Kind::interior).status ==
            Status::ok);
  std::mt19937_64 rng(63);
  std::uint32_t id = 1000;
  for (int it = 0; it < 400; ++it) {
    // Inside and outside the hull, and sometimes exactly on a hull edge line.
    Vec2 q(-0.2 + 1.4 * static_cast<double>(rng() >> 11) * 0x1p-53,
           -0.2 + 1.4 * static_cast<double>(rng() >> 11) * 0x1p-53);
    FT::ConflictRegion region;
    const auto snapshot = triangle_set(ft);
    const std::size_t slots = ft.num_triangle_slots();
    ft.conflict_region(q, FT::kNoVertex, region);
    CHECK(triangle_set(ft) == snapshot);
    CHECK(ft.num_triangle_slots() == slots);
    if (region.status != Status::ok) continue;
    for (const auto& h : region.triangles) CHECK(ft.is_alive(h));
    for (const auto& c : region.constraints) CHECK(ft.is_constraint(c[0], c[1]));
    FT::Changes ch;
    const auto r = ft.insert_2d(q, id++, FT::kNoVertex, &ch);
    REQUIRE(r.status == Status::ok);
    auto removed = ch.removed;
    auto expect = region.triangles;
    std::sort(removed.begin(), removed.end());
    std::sort(expect.begin(), expect.end());
    CHECK(removed == expect);
    std::vector<VertexId> nb;
    ft.neighbors(r.vertex, nb);
    CHECK(nb == region.vertices);
    for (const auto& h : ch.created) {
      CHECK(ft.is_alive(h));
      CHECK(ft.index_of(h.id, r.vertex) >= 0);
    }
    for (const auto& h : ch.removed) CHECK(!ft.is_alive(h));
  }
  require_valid(ft);
  // Duplicates and points on constraints are reported, not searched.
  FT::ConflictRegion region;
  ft.conflict_region(pts[3], FT::kNoVertex, region);
  CHECK(region.status == Status::duplicate);
  CHECK(region.vertex == ft.find_vertex(3));
  const Vec2 mid = 0.5 * (pts[segs[0][0]] + pts[segs[0][1]]);
  ft.conflict_region(mid, FT::kNoVertex, region);
  if (region.status == Status::on_constraint) CHECK(ft.is_constraint(region.a, region.b));
}

TEST_CASE("handles, incident triangles, circumcenters, locate") {
  FT ft = make_xy();
  const auto pts = random_points(200, 71);
  for (std::size_t k = 0; k < pts.size(); ++k) ft.insert_2d(pts[k], k);
  std::vector<FT::TriangleHandle> handles;
  ft.for_each_triangle([&](TriangleId t) { handles.push_back(ft.handle(t)); });
  // A far-away insertion outside the hull keeps triangles away from the hull alive; the
  // destroyed ones are exactly the ones whose handles died.
  FT::Changes ch;
  ft.insert_2d(Vec2(5, 5), 9999, FT::kNoVertex, &ch);
  std::set<FT::TriangleHandle> removed(ch.removed.begin(), ch.removed.end());
  for (const auto& h : handles) CHECK(ft.is_alive(h) == (removed.count(h) == 0));
  // Slot reuse changes the generation.
  for (const auto& h : ch.removed)
    if (ft.is_alive(h.id)) CHECK(ft.handle(h.id).generation != h.generation);
  std::vector<TriangleId> inc;
  for (VertexId v = 0; v < ft.num_vertices(); ++v) {
    ft.incident_triangles(v, inc);
    for (const TriangleId t : inc) CHECK(ft.index_of(t, v) >= 0);
    std::vector<TriangleId> all;
    ft.incident_triangles(v, all, true);
    std::vector<VertexId> nb;
    ft.neighbors(v, nb);
    CHECK(all.size() == nb.size() + (all.size() - inc.size() > 0 ? 1 : 0));
  }
  ft.for_each_triangle([&](TriangleId t) {
    const Vec2 c = ft.circumcenter_2d(t);
    const double r = ft.circumradius(t);
    for (int i = 0; i < 3; ++i) CHECK(std::abs((ft.point(ft.vertex(t, i)) - c).norm() - r) <= 1e-9 * (1 + r));
    CHECK((ft.circumcenter(t) - Vec3(c[0], c[1], 0)).norm() <= 1e-15 * (1 + c.norm()));
    // The centroid locates in t.
    const Vec2 g = (ft.point(ft.vertex(t, 0)) + ft.point(ft.vertex(t, 1)) + ft.point(ft.vertex(t, 2))) / 3;
    const auto loc = ft.locate(g);
    if (loc.type == FT::LocateType::in_triangle) CHECK(loc.triangle == t);
  });
  const auto loc = ft.locate(pts[10]);
  CHECK(loc.type == FT::LocateType::on_vertex);
  CHECK(ft.vertex(loc.triangle, loc.i) == ft.find_vertex(10));
  CHECK(ft.locate(Vec2(-3, 0.5)).type == FT::LocateType::outside_hull);
  // Frame round trip.
  const FT tilted(Vec3(1, 2, 3), Vec3(0, 0, 1), Vec3(1, 0, 0));
  const Vec3 p(4, 2, 7);
  const Vec2 q = tilted.to_local(p);
  CHECK(q[0] == 4);
  CHECK(q[1] == 3);
  CHECK((tilted.to_world(q) - p).norm() == 0);
}

TEST_CASE("unhinted walks start near the point: same locations, any insertion pattern") {
  // Without a hint the walk starts from the vertex the location grid keeps for the
  // point's cell (rebuilt as the vertex count doubles). Points in random order (far from
  // the last inserted vertex), on a line, on a vertical line, and clustered in a corner
  // of a wide hull: every located position agrees with an exhaustive search, and the
  // global id map finds every vertex, and no id that was never given.
  auto exhaustive = [](const FT& ft, const Vec2& q) {
    // Finite triangles containing q in their closure, and the closure type.
    int best = 3;  // 0 in triangle, 1 on edge, 2 on vertex, 3 outside every triangle
    ft.for_each_triangle([&](TriangleId t) {
      int o[3], zeros = 0;
      for (int i = 0; i < 3; ++i) {
        const Vec2 a = ft.point(ft.vertex(t, (i + 1) % 3)), b = ft.point(ft.vertex(t, (i + 2) % 3));
        o[i] = static_cast<int>(sharpmesh::orient2d(a.data(), b.data(), q.data()));
        zeros += o[i] == 0;
      }
      if (o[0] < 0 || o[1] < 0 || o[2] < 0) return;
      best = std::min(best, zeros == 0 ? 0 : zeros == 1 ? 1 : 2);
    });
    return best;
  };
  auto type_of = [](FT::LocateType t) {
    switch (t) {
      case FT::LocateType::in_triangle: return 0;
      case FT::LocateType::on_edge: return 1;
      case FT::LocateType::on_vertex: return 2;
      default: return 3;
    }
  };
  std::mt19937_64 rng(2026);
  std::uniform_real_distribution<double> u(0, 1);
  for (int pattern = 0; pattern < 4; ++pattern) {
    CAPTURE(pattern);
    FT ft = make_xy();
    std::vector<Vec2> pts;
    for (int k = 0; k < 3000; ++k) {
      if (pattern == 0) pts.push_back(Vec2(u(rng), u(rng)));
      if (pattern == 1) pts.push_back(Vec2(k == 2999 ? 0.5 : u(rng), k == 2999 ? 0.5 : 0.0));
      if (pattern == 2) pts.push_back(Vec2(k == 2999 ? 0.5 : 0.0, k == 2999 ? 0.5 : u(rng)));
      if (pattern == 3)
        pts.push_back(k < 4 ? Vec2(1000.0 * (k & 1), 1000.0 * (k >> 1))
                            : Vec2(1e-3 * u(rng), 1e-3 * u(rng)));
    }
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const auto r = ft.insert_2d(pts[k], static_cast<FT::GlobalId>(7 * k + 3));
      CHECK(r.inserted());
    }
    std::string why;
    CHECK(ft.is_valid(&why));
    CAPTURE(why);
    for (std::size_t k = 0; k < pts.size(); ++k)
      CHECK(ft.find_vertex(static_cast<FT::GlobalId>(7 * k + 3)) != FT::kNoVertex);
    CHECK(ft.find_vertex(1) == FT::kNoVertex);
    CHECK(ft.find_vertex(FT::kNoGlobalId) == FT::kNoVertex);
    int checked = 0;
    for (int k = 0; k < 300; ++k) {
      // Queries: random points (in the unit square, or around the corner cluster), and
      // vertices and edge midpoints of existing triangles.
      Vec2 q = pattern == 3 ? Vec2(2e-3 * u(rng), 2e-3 * u(rng)) : Vec2(u(rng), u(rng));
      if (k % 3 == 1) q = ft.point(static_cast<VertexId>(rng() % ft.num_vertices()));
      const auto loc = ft.locate(q);
      const int want = exhaustive(ft, q);
      CHECK(type_of(loc.type) == want);
      if (loc.type == FT::LocateType::on_vertex) CHECK(ft.point(ft.vertex(loc.triangle, loc.i)) == q);
      ++checked;
    }
    CHECK(checked == 300);
  }
}

// Wall time and this process's CPU time of a step (the machine may be shared).
struct StepClock {
  std::chrono::steady_clock::time_point wall = std::chrono::steady_clock::now();
  std::clock_t cpu = std::clock();
  void report(const std::string& what) {
    const auto w = std::chrono::steady_clock::now();
    const std::clock_t c = std::clock();
    MESSAGE(what << ": " << std::chrono::duration<double>(w - wall).count() << " s wall, "
                 << static_cast<double>(c - cpu) / CLOCKS_PER_SEC << " s cpu");
    wall = w;
    cpu = c;
  }
};

TEST_CASE("performance: 1e5 random points and 1e4 constraints") {
  // The figures of docs/face_triangulation.md ("Measured"); run with
  // test_kernels_face_triangulation -tc="performance*" to see them.
  const std::size_t n = 100000;
  const auto pts = random_points(n, 81);
  std::vector<Vec3> p3;
  std::vector<std::uint32_t> ids;
  for (std::size_t k = 0; k < n; ++k) {
    p3.emplace_back(pts[k][0], pts[k][1], 0.0);
    ids.push_back(static_cast<std::uint32_t>(k));
  }
  // 100 wavy polylines of 101 vertices each (10^4 short constraints).
  for (int line = 0; line < 100; ++line)
    for (int i = 0; i <= 100; ++i) {
      p3.emplace_back(0.005 + 0.0099 * i, 0.005 + 0.01 * line + 0.002 * std::sin(i), 0.0);
      ids.push_back(static_cast<std::uint32_t>(p3.size() - 1));
    }
  FT ft = make_xy();
  StepClock clock;
  std::vector<VertexId> vertex_of;
  ft.insert_points(p3, ids, &vertex_of);
  clock.report("insert_points, " + std::to_string(p3.size()) + " random points");
  for (int line = 0; line < 100; ++line)
    for (int i = 0; i < 100; ++i) {
      const std::size_t k = n + static_cast<std::size_t>(line) * 101 + static_cast<std::size_t>(i);
      REQUIRE(ft.insert_constraint(vertex_of[k], vertex_of[k + 1], Kind::interior).status == Status::ok);
    }
  clock.report("10^4 short constraints (a few crossings each)");
  // 20 long constraints across the square, crossing several hundred edges each, between
  // the polylines; then split 500 times each, breadth first at rounded midpoints.
  std::vector<std::array<VertexId, 2>> longs;
  for (int i = 0; i < 20; ++i) {
    const double y = 0.0095 + 0.05 * i;
    longs.push_back({ft.insert_2d(Vec2(-0.01, y), 500000 + 2 * i).vertex,
                     ft.insert_2d(Vec2(1.01, y + 0.0005), 500001 + 2 * i).vertex});
  }
  clock = StepClock();
  for (const auto& l : longs) REQUIRE(ft.insert_constraint(l[0], l[1], Kind::interior).status == Status::ok);
  clock.report("20 long constraints (hundreds of crossings each)");
  std::uint32_t id = 600000;
  for (const auto& l : longs) {
    std::vector<std::array<VertexId, 2>> queue{l};
    for (std::size_t k = 0; k < 500; ++k) {
      const auto [a, b] = queue[k];
      const auto r = ft.split_constraint_2d(a, b, 0.5 * (ft.point(a) + ft.point(b)), id++);
      REQUIRE(r.status == Status::ok);
      queue.push_back({a, r.vertex});
      queue.push_back({r.vertex, b});
    }
  }
  clock.report("10^4 constraint splits");
  // Conflict regions of triangle circumcenters, the walk starting at a vertex of the
  // triangle (Step 2b's rejection test).
  std::vector<TriangleId> tris;
  ft.for_each_triangle([&](TriangleId t) { tris.push_back(t); });
  std::mt19937_64 rng(82);
  FT::ConflictRegion region;
  std::size_t total = 0;
  clock = StepClock();
  for (int k = 0; k < 100000; ++k) {
    const TriangleId t = tris[rng() % tris.size()];
    ft.conflict_region(ft.circumcenter_2d(t), ft.vertex(t, 0), region);
    total += region.vertices.size();
  }
  clock.report("10^5 conflict regions of circumcenters (hint: a vertex of the triangle)");
  MESSAGE("mean prospective neighbours: " << static_cast<double>(total) / 1e5);
  REQUIRE(ft.classify());
  clock.report("classify()");
  require_valid(ft);
  clock.report("is_valid()");
}

TEST_CASE("the brute-force checker sees through missing constraints") {
  // A long constraint through random points forces non-Delaunay triangles: visible to the
  // checker once constraints are ignored, hidden when they are honoured.
  FT ft = make_xy();
  const auto pts = random_points(300, 91);
  for (std::size_t k = 0; k < pts.size(); ++k) ft.insert_2d(pts[k], k);
  const VertexId a = ft.insert_2d(Vec2(-0.05, 0.3), 1000).vertex;
  const VertexId b = ft.insert_2d(Vec2(1.05, 0.7), 1001).vertex;
  REQUIRE(ft.insert_constraint(a, b, Kind::interior).status == Status::ok);
  require_valid(ft);
  CHECK(cdt_violation(ft, true).empty());
  CHECK(!cdt_violation(ft, false).empty());
  // Removing the constraint restores the plain Delaunay triangulation.
  FT plain = make_xy();
  for (std::size_t k = 0; k < pts.size(); ++k) plain.insert_2d(pts[k], k);
  plain.insert_2d(Vec2(-0.05, 0.3), 1000);
  plain.insert_2d(Vec2(1.05, 0.7), 1001);
  CHECK(triangle_set(ft) != triangle_set(plain));
  std::vector<VertexId> chain;
  for (std::uint32_t g = 0; g < 1002; ++g) chain.push_back(g);
  ft.for_each_constraint([&](VertexId x, VertexId y, const FT::ConstraintInfo&) { chain = {x, y}; });
  FT::Changes ch;
  REQUIRE(ft.remove_constraint(chain[0], chain[1], &ch));
  CHECK(!ft.remove_constraint(chain[0], chain[1]));
  for (const auto& h : ch.created) CHECK(ft.is_alive(h));
  require_valid(ft);
  CHECK(ft.num_constraints() == 0);
  CHECK(triangle_set(ft) == triangle_set(plain));
  CHECK(cdt_violation(ft, false).empty());
}

TEST_CASE("integer grid in a square face: sides through collinear vertices") {
  FT ft = make_xy();
  const int m = 20;
  for (int i = 0; i <= m; ++i)
    for (int j = 0; j <= m; ++j) REQUIRE(ft.insert_2d(Vec2(i, j), static_cast<std::uint32_t>(i * 100 + j)).inserted());
  const VertexId c00 = ft.find_vertex(0), cm0 = ft.find_vertex(m * 100), cmm = ft.find_vertex(m * 100 + m),
                 c0m = ft.find_vertex(m);
  const std::vector<VertexId> corners{c00, cm0, cmm, c0m};
  for (int i = 0; i < 4; ++i) {
    const auto r = ft.insert_constraint(corners[i], corners[(i + 1) % 4], Kind::boundary, i);
    REQUIRE(r.status == Status::ok);
    CHECK(r.chain.size() == m + 1);  // split at every grid point on the side
  }
  // A diagonal interior constraint through grid points too, and an off-grid one.
  const auto d = ft.insert_constraint(ft.find_vertex(101), ft.find_vertex(1919), Kind::interior);
  REQUIRE(d.status == Status::ok);
  CHECK(d.chain.size() == 19);
  REQUIRE(ft.insert_constraint(ft.find_vertex(302), ft.find_vertex(1512), Kind::interior).status == Status::ok);
  REQUIRE(ft.classify());
  require_valid(ft);
  CHECK(ft.num_constraints() == 4 * m + 18 + 2);  // (3,2)-(15,12) passes (9,7)
  CHECK(inside_area2(ft) == 2 * m * m);
  check_cdt_brute_force(ft);
  std::size_t inside = 0;
  ft.for_each_inside_triangle([&](TriangleId) { ++inside; });
  CHECK(inside == ft.num_triangles());  // the square is the hull
  CHECK(ft.face_position(Vec2(0, 7)) == FT::FacePosition::boundary);
  CHECK(ft.face_position(Vec2(7, 7)) == FT::FacePosition::inside);
  CHECK(ft.face_position(Vec2(7.5, 21)) == FT::FacePosition::outside);
}

TEST_CASE("regular polygons: nearly cocircular loops with a hole") {
  FT ft(Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1));  // a face in the yz plane
  std::vector<VertexId> outer, hole;
  std::vector<Vec2> outer_pts, hole_pts;
  const double pi = std::acos(-1.0);
  for (int i = 0; i < 64; ++i) {
    const Vec2 q(std::cos(2 * pi * i / 64), std::sin(2 * pi * i / 64));
    outer_pts.push_back(q);
    outer.push_back(ft.insert(Vec3(5.0, q[0], q[1]), i).vertex);
  }
  for (int i = 0; i < 32; ++i) {
    const Vec2 q(0.3 * std::cos(-2 * pi * i / 32), 0.3 * std::sin(-2 * pi * i / 32));  // clockwise
    hole_pts.push_back(q);
    hole.push_back(ft.insert(Vec3(5.0, q[0], q[1]), 100 + i).vertex);
  }
  ft.insert_2d(Vec2(0, 0), 1000);  // the center, inside the hole
  for (const auto* loop : {&outer, &hole})
    for (std::size_t i = 0; i < loop->size(); ++i)
      REQUIRE(ft.insert_constraint((*loop)[i], (*loop)[(i + 1) % loop->size()], Kind::boundary).status ==
              Status::ok);
  REQUIRE(ft.classify());
  require_valid(ft);
  for (std::size_t i = 0; i < outer_pts.size(); ++i) outer_pts[i] = ft.point(outer[i]);
  for (std::size_t i = 0; i < hole_pts.size(); ++i) hole_pts[i] = ft.point(hole[i]);
  CHECK(inside_area2(ft) == shoelace2(outer_pts) + shoelace2(hole_pts));
  CHECK(ft.face_position(Vec2(0, 0)) == FT::FacePosition::outside);
  CHECK(ft.face_position(Vec2(0.6, 0)) == FT::FacePosition::inside);
  check_cdt_brute_force(ft);
}

TEST_CASE("conflict regions from several threads agree with the serial ones") {
  FT ft = make_xy();
  const auto pts = random_points(2000, 95);
  for (std::size_t k = 0; k < pts.size(); ++k) ft.insert_2d(pts[k], k);
  const auto queries = random_points(2000, 96);
  std::vector<std::vector<VertexId>> serial(queries.size());
  FT::ConflictRegion region;
  for (std::size_t i = 0; i < queries.size(); ++i) {
    ft.conflict_region(queries[i], FT::kNoVertex, region);
    serial[i] = region.vertices;
  }
  const FT& cft = ft;
  std::vector<int> ok(4, 1);
  std::vector<std::thread> threads;
  for (int w = 0; w < 4; ++w)
    threads.emplace_back([&, w]() {
      FT::ConflictRegion r;
      for (std::size_t i = static_cast<std::size_t>(w); i < queries.size(); i += 4) {
        cft.conflict_region(queries[i], FT::kNoVertex, r);
        if (r.vertices != serial[i]) ok[w] = 0;
        if (cft.face_position(queries[i]) != FT::FacePosition::outside) ok[w] = 0;
      }
    });
  for (auto& t : threads) t.join();
  for (int w = 0; w < 4; ++w) CHECK(ok[w] == 1);
  // Batch insertion maps duplicates to the existing vertex.
  std::vector<Vec3> p3{Vec3(pts[0][0], pts[0][1], 0), Vec3(2, 2, 0), Vec3(2, 2, 0)};
  std::vector<VertexId> vertex_of;
  CHECK(ft.insert_points(p3, {}, &vertex_of) == 1);
  CHECK(vertex_of[0] == ft.find_vertex(0));
  CHECK(vertex_of[1] == vertex_of[2]);
  require_valid(ft);
}

#ifndef FT_STRESS_ROUNDS
#define FT_STRESS_ROUNDS 6
#endif

TEST_CASE("random operation sequences keep the triangulation valid") {
  // Interleaved point insertions (random, on a coarse grid, or within rounding of a
  // constraint), constraint insertions (some crossing and refused), splits at perturbed
  // midpoints and removals, on random and grid data; validity after every few operations,
  // conflict regions against cavities, and the brute-force CDT check at the end.
  for (std::uint64_t round = 0; round < FT_STRESS_ROUNDS; ++round) {
    std::mt19937_64 rng(1000 + round);
    auto uni = [&]() { return static_cast<double>(rng() >> 11) * 0x1p-53; };
    const bool grid = round % 2 == 1;
    FT ft = make_xy();
    std::uint32_t id = 0;
    std::vector<std::array<VertexId, 2>> cons;
    auto random_point = [&]() {
      if (grid) return Vec2(static_cast<double>(rng() % 12), static_cast<double>(rng() % 12));
      return Vec2(12 * uni(), 12 * uni());
    };
    for (int k = 0; k < 30; ++k) ft.insert_2d(random_point(), id++);
    for (int op = 0; op < 600; ++op) {
      const int kind = static_cast<int>(rng() % 10);
      if (kind < 4) {
        Vec2 q = random_point();
        if (kind == 3 && !cons.empty()) {  // near (or exactly on) a constraint
          const auto& c = cons[rng() % cons.size()];
          const double t = uni();
          q = (1 - t) * ft.point(c[0]) + t * ft.point(c[1]);
          if (rng() % 2) q[rng() % 2] = std::nextafter(q[rng() % 2], rng() % 2 ? 1e9 : -1e9);
        }
        FT::ConflictRegion region;
        ft.conflict_region(q, FT::kNoVertex, region);
        FT::Changes ch;
        const auto r = ft.insert_2d(q, id++, FT::kNoVertex, &ch);
        REQUIRE(r.status == region.status);
        if (r.status == Status::ok) {
          auto removed = ch.removed;
          auto expect = region.triangles;
          std::sort(removed.begin(), removed.end());
          std::sort(expect.begin(), expect.end());
          REQUIRE(removed == expect);
        }
      } else if (kind < 7) {
        if (ft.num_vertices() < 2) continue;
        const auto a = static_cast<VertexId>(rng() % ft.num_vertices());
        const auto b = static_cast<VertexId>(rng() % ft.num_vertices());
        if (a == b) continue;
        const auto r = ft.insert_constraint(a, b, rng() % 3 ? Kind::interior : Kind::boundary);
        if (r.status == Status::ok)
          for (std::size_t j = 0; j + 1 < r.chain.size(); ++j) cons.push_back({r.chain[j], r.chain[j + 1]});
        else
          REQUIRE(r.status == Status::crossing);
      } else if (kind < 9) {
        if (cons.empty()) continue;
        const std::size_t ci = rng() % cons.size();
        const auto c = cons[ci];
        if (!ft.is_constraint(c[0], c[1])) continue;
        Vec2 m = 0.5 * (ft.point(c[0]) + ft.point(c[1]));
        if (rng() % 2) m[rng() % 2] += (uni() - 0.5) * 1e-9;
        const auto r = ft.split_constraint_2d(c[0], c[1], m, id++);
        if (r.status == Status::ok) {
          cons[ci] = {c[0], r.vertex};
          cons.push_back({r.vertex, c[1]});
        }
      } else {
        if (cons.empty()) continue;
        const std::size_t ci = rng() % cons.size();
        ft.remove_constraint(cons[ci][0], cons[ci][1]);
        cons.erase(cons.begin() + static_cast<std::ptrdiff_t>(ci));
      }
      if (op % 50 == 0) require_valid(ft);
    }
    require_valid(ft);
    for (const auto& c : cons)
      if (ft.is_constraint(c[0], c[1])) REQUIRE(ft.is_edge(c[0], c[1]));
    check_cdt_brute_force(ft);
    ft.classify();
    require_valid(ft);
  }
}

TEST_CASE("extreme magnitudes: tiny, huge and mixed coordinates") {
  for (const int e : {-1000, -500, 500, 960}) {
    FT ft = make_xy();
    const auto pts = random_points(200, 99);
    for (std::size_t k = 0; k < pts.size(); ++k)
      REQUIRE(ft.insert_2d(Vec2(std::ldexp(pts[k][0], e), std::ldexp(pts[k][1], e)), k).inserted());
    // Grid points at the same scale (cocircular after scaling by a power of two).
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j) ft.insert_2d(Vec2(std::ldexp(i / 5.0, e), std::ldexp(j / 5.0, e)), 1000 + 10 * i + j);
    const VertexId a = ft.find_vertex(1000), b = ft.find_vertex(1055);
    const auto c = ft.insert_constraint(a, b, Kind::interior);  // the diagonal y = x
    REQUIRE(c.status == Status::ok);
    CHECK(c.chain.size() == 6);
    const VertexId x = c.chain[0], y = c.chain[1];
    const auto r = ft.split_constraint_2d(x, y, 0.5 * (ft.point(x) + ft.point(y)), 5000);
    CHECK(r.status == Status::ok);
    require_valid(ft);
    check_cdt_brute_force(ft);
  }
  // Mixed: a unit cloud, and points 2^-900 apart near the origin.
  FT ft = make_xy();
  const auto pts = random_points(100, 100);
  for (std::size_t k = 0; k < pts.size(); ++k) ft.insert_2d(pts[k], k);
  for (int i = 0; i < 20; ++i)
    ft.insert_2d(Vec2(std::ldexp(static_cast<double>(i % 5), -900), std::ldexp(static_cast<double>(i / 5), -900)), 500 + i);
  require_valid(ft);
  check_cdt_brute_force(ft);
}
