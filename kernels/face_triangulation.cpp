// FaceTriangulation: storage, point insertion (constrained Bowyer-Watson), location,
// classification, queries, the exact diametral test and the validity check. Constraint
// insertion, splitting and flips: face_triangulation_constraints.cpp. Design notes and
// measurements: docs/face_triangulation.md.
#include "sharpmesh/kernels/face_triangulation.hpp"

#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

#include "sharpmesh/kernels/detail/expansion.hpp"
#include "sharpmesh/kernels/detail/face_triangulation.hpp"
#include "sharpmesh/kernels/spatial_sort.hpp"

namespace sharpmesh {

static_assert(sizeof(FaceTriangulation::Tri) == 32, "a triangle is 32 bytes");

using detail::ft::kInf;
using detail::ft::kNone;
using detail::ft::orient;
using detail::ft::scratch;
using TriangleId = FaceTriangulation::TriangleId;
using VertexId = FaceTriangulation::VertexId;

// ---------------------------------------------------------------------------------------
// Exact diametral test.
namespace {

// top / low: exponents of the highest and lowest set bits over the nonzero inputs.
struct BitRange {
  int top = INT_MIN;
  int low = INT_MAX;
};

void include(BitRange& r, double x) {
  if (x == 0) return;
  const auto bits = std::bit_cast<std::uint64_t>(x);
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  std::uint64_t mant = bits & ((std::uint64_t{1} << 52) - 1);
  int e0 = -1074;
  if (biased != 0) {
    mant |= std::uint64_t{1} << 52;
    e0 = biased - 1075;
  }
  r.low = std::min(r.low, e0 + std::countr_zero(mant));
  r.top = std::max(r.top, e0 + static_cast<int>(std::bit_width(mant)) - 1);
}

// The degree-2 polynomial sum_i a_i b_i - a_i p_i - b_i p_i + p_i p_i = (a-p).(b-p) from
// exact two-products of the raw (scaled) coordinates. In double this is exact when every
// coordinate is below 2^489 and has its lowest set bit at or above 2^-537 (products then
// neither overflow nor lose bits to underflow; the same range as the degree-2 predicates,
// docs/predicates.md); long double (15-bit exponent) holds every such product unscaled.
template <class T, int D>
int dot_sign_exact(const double* a, const double* b, const double* p, int k) {
  detail::Exp<T, 8 * D> acc, tmp;
  acc.n = 0;
  auto add = [&](T x, T y) {
    detail::Exp<T, 2> pr;
    detail::product(x, y, pr);
    tmp.n = detail::expansion_sum(acc.v, acc.n, pr.v, pr.n, tmp.v);
    for (int i = 0; i < tmp.n; ++i) acc.v[i] = tmp.v[i];
    acc.n = tmp.n;
  };
  for (int i = 0; i < D; ++i) {
    const T ai = std::ldexp(static_cast<T>(a[i]), k);
    const T bi = std::ldexp(static_cast<T>(b[i]), k);
    const T pi = std::ldexp(static_cast<T>(p[i]), k);
    add(ai, bi);
    add(-ai, pi);
    add(-bi, pi);
    add(pi, pi);
  }
  return detail::sign_of(acc);
}

template <int D>
Sign diametral(const double* a, const double* b, const double* p) {
  // Filter: each term (a_i - p_i)(b_i - p_i) has relative error <= 3u + O(u^2), the sum of
  // D <= 3 terms adds <= 2u (sum of magnitudes): below 6u (1 + 2^-40) * perm. Underflowing
  // products add at most 2^-1075 each, covered by DBL_MIN.
  double dot = 0, perm = 0;
  for (int i = 0; i < D; ++i) {
    const double t = (a[i] - p[i]) * (b[i] - p[i]);
    dot += t;
    perm += std::fabs(t);
  }
  const double bound = detail::filter_coefficient(6) * perm + detail::kUnderflowGuard;
  const int s = detail::filter_result(dot, bound);
  if (s != 0) return static_cast<Sign>(-s);
  for (int i = 0; i < D; ++i) {
    if (!std::isfinite(a[i]) || !std::isfinite(b[i]) || !std::isfinite(p[i]))
      throw std::invalid_argument("in_diametral_circle: non-finite coordinate");
  }
  BitRange r;
  for (int i = 0; i < D; ++i) {
    include(r, a[i]);
    include(r, b[i]);
    include(r, p[i]);
  }
  if (r.top == INT_MIN) return Sign::zero;  // all zero
  constexpr int kTop = 488, kLow = -537;
  int k = 0;
  if (r.top > kTop) {
    k = kTop - r.top;
  } else if (r.low < kLow) {
    k = kLow - r.low;
  }
  int sign;
  if (r.top + k <= kTop && r.low + k >= kLow) {
    sign = dot_sign_exact<double, D>(a, b, p, k);
  } else {
    static_assert(std::numeric_limits<long double>::max_exponent >= 2 * 1025 + 40 &&
                      std::numeric_limits<long double>::min_exponent -
                              std::numeric_limits<long double>::digits <=
                          -2 * 1074,
                  "the exact diametral test needs an extended-range long double");
    sign = dot_sign_exact<long double, D>(a, b, p, 0);
  }
  return static_cast<Sign>(-sign);
}

}  // namespace

Sign in_diametral_circle(const double* a, const double* b, const double* p) {
  return diametral<2>(a, b, p);
}
Sign in_diametral_sphere(const double* a, const double* b, const double* p) {
  return diametral<3>(a, b, p);
}

// ---------------------------------------------------------------------------------------
// Construction, frame, storage.

FaceTriangulation::FaceTriangulation(const Vec3& origin, const Vec3& u, const Vec3& v,
                                     const Options& options)
    : origin_(origin), u_(u), v_(v), options_(options) {
  if (!origin.allFinite() || !u.allFinite() || !v.allFinite())
    throw std::invalid_argument("FaceTriangulation: non-finite frame");
}

Vec2 FaceTriangulation::to_local(const Vec3& p) const {
  const double d0 = p[0] - origin_[0], d1 = p[1] - origin_[1], d2 = p[2] - origin_[2];
  return Vec2(d0 * u_[0] + d1 * u_[1] + d2 * u_[2], d0 * v_[0] + d1 * v_[1] + d2 * v_[2]);
}

Vec3 FaceTriangulation::to_world(const Vec2& q) const {
  return Vec3(origin_[0] + q[0] * u_[0] + q[1] * v_[0], origin_[1] + q[0] * u_[1] + q[1] * v_[1],
              origin_[2] + q[0] * u_[2] + q[1] * v_[2]);
}

int FaceTriangulation::dimension() const {
  if (triangulated_) return 2;
  if (pending_.empty()) return -1;
  return pending_.size() == 1 ? 0 : 1;
}

FaceTriangulation::VertexId FaceTriangulation::find_vertex(GlobalId id) const {
  return by_gid_.find(id);
}

FaceTriangulation::VertexId FaceTriangulation::GidMap::find(GlobalId id) const {
  if (slots_.empty() || id == kNoGlobalId) return kNoVertex;
  for (std::size_t i = slot_of(id);; i = (i + 1) & (slots_.size() - 1)) {
    const std::uint64_t e = slots_[i];
    if (e == kEmpty) return kNoVertex;
    if (static_cast<GlobalId>(e >> 32) == id) return static_cast<VertexId>(e & 0xFFFFFFFFu);
  }
}

void FaceTriangulation::GidMap::emplace(GlobalId id, VertexId v) {
  if (id == kNoGlobalId || find(id) != kNoVertex) return;
  if (2 * (size_ + 1) > slots_.size()) {
    std::vector<std::uint64_t> old(std::max<std::size_t>(16, 2 * slots_.size()), kEmpty);
    old.swap(slots_);
    for (const std::uint64_t e : old) {
      if (e == kEmpty) continue;
      std::size_t i = slot_of(static_cast<GlobalId>(e >> 32));
      while (slots_[i] != kEmpty) i = (i + 1) & (slots_.size() - 1);
      slots_[i] = e;
    }
  }
  std::size_t i = slot_of(id);
  while (slots_[i] != kEmpty) i = (i + 1) & (slots_.size() - 1);
  slots_[i] = (std::uint64_t(id) << 32) | v;
  ++size_;
}

TriangleId FaceTriangulation::new_tri(VertexId a, VertexId b, VertexId c) {
  TriangleId t;
  if (free_head_ != kNoTriangle) {
    t = free_head_;
    free_head_ = tris_[t].n[0];
  } else {
    if (tris_.size() >= (std::size_t{1} << 30))
      throw std::length_error("FaceTriangulation: more than 2^30 triangles");
    t = static_cast<TriangleId>(tris_.size());
    tris_.push_back(Tri{{0, 0, 0}, {0, 0, 0}, 0, 0, 0, 0});
  }
  Tri& T = tris_[t];
  T.v[0] = a;
  T.v[1] = b;
  T.v[2] = c;
  T.n[0] = T.n[1] = T.n[2] = 0;
  T.cons = 0;
  T.flags = 0;
  ++num_alive_;
  if (c != kInf) ++num_finite_;
  if (recording_) raw_created_.push_back({t, T.generation});
  return t;
}

void FaceTriangulation::free_tri(TriangleId t) {
  Tri& T = tris_[t];
  if (recording_) raw_removed_.push_back({t, T.generation});
  if (T.v[2] != kInf) --num_finite_;
  --num_alive_;
  ++T.generation;
  T.v[0] = kDeadMark;
  T.n[0] = free_head_;
  free_head_ = t;
}

void FaceTriangulation::link(TriangleId t, int i, TriangleId u, int j) {
  tris_[t].n[i] = u * 4 + static_cast<std::uint32_t>(j);
  tris_[u].n[j] = t * 4 + static_cast<std::uint32_t>(i);
}

void FaceTriangulation::begin_changes() {
  raw_created_.clear();
  raw_removed_.clear();
  recording_ = true;
}

void FaceTriangulation::end_changes(Changes* changes) {
  recording_ = false;
  if (changes == nullptr) return;
  changes->clear();
  for (const TriangleHandle& h : raw_created_)
    if (is_alive(h)) changes->created.push_back(h);
  std::vector<TriangleHandle> made = raw_created_;
  std::sort(made.begin(), made.end());
  for (const TriangleHandle& h : raw_removed_)
    if (!std::binary_search(made.begin(), made.end(), h)) changes->removed.push_back(h);
}

FaceTriangulation::VertexId FaceTriangulation::add_vertex(const Vec2& q, GlobalId id) {
  if (gid_.size() >= std::size_t{kNoVertex})
    throw std::length_error("FaceTriangulation: too many vertices");
  const auto v = static_cast<VertexId>(gid_.size());
  // +0.0 turns a negative zero into a positive one, so equal points have equal bits.
  xy_.push_back(q[0] + 0.0);
  xy_.push_back(q[1] + 0.0);
  gid_.push_back(id);
  vtri_.push_back(kNoTriangle);
  if (id != kNoGlobalId) by_gid_.emplace(id, v);
  grid_add(v);
  return v;
}

std::size_t FaceTriangulation::grid_cell(const double* q) const {
  const double fx = (q[0] - grid_x0_) * grid_inv_, fy = (q[1] - grid_y0_) * grid_inv_;
  // Clamped (points inserted after the rebuild may lie outside its box); NaN-free since
  // coordinates are finite.
  const auto clamp = [](double f, std::uint32_t n) {
    return f <= 0 ? std::uint32_t{0}
                  : f >= static_cast<double>(n - 1) ? n - 1 : static_cast<std::uint32_t>(f);
  };
  return std::size_t(clamp(fy, grid_ny_)) * grid_nx_ + clamp(fx, grid_nx_);
}

void FaceTriangulation::grid_add(VertexId v) {
  const std::size_t n = gid_.size();
  if (n < grid_rebuild_at_) {
    if (!grid_.empty()) grid_[grid_cell(pt(v))] = v;
    return;
  }
  // Rebuild for about 2 vertices per cell (4 when the count has doubled again).
  double x0 = xy_[0], x1 = xy_[0], y0 = xy_[1], y1 = xy_[1];
  for (std::size_t k = 1; k < n; ++k) {
    x0 = std::min(x0, xy_[2 * k]);
    x1 = std::max(x1, xy_[2 * k]);
    y0 = std::min(y0, xy_[2 * k + 1]);
    y1 = std::max(y1, xy_[2 * k + 1]);
  }
  const double w = x1 - x0, h = y1 - y0;
  const double cells = static_cast<double>(n) / 2;
  double side = std::sqrt(std::max(w * h, 0.0) / cells);
  if (!(side > 0)) side = std::max(w, h) / cells;  // (nearly) collinear vertices
  if (!(side > 0) || !std::isfinite(side)) {
    grid_.clear();  // all vertices equal in one coordinate pair: nothing to index
    grid_nx_ = grid_ny_ = 0;
    grid_rebuild_at_ = 2 * n;
    return;
  }
  constexpr double kMaxSide = 1 << 15;
  grid_nx_ = static_cast<std::uint32_t>(std::min(kMaxSide, std::floor(w / side) + 1));
  grid_ny_ = static_cast<std::uint32_t>(std::min(kMaxSide, std::floor(h / side) + 1));
  grid_x0_ = x0;
  grid_y0_ = y0;
  grid_inv_ = 1 / side;
  grid_.assign(std::size_t(grid_nx_) * grid_ny_, kNoVertex);
  for (std::size_t k = 0; k < n; ++k) grid_[grid_cell(pt(static_cast<VertexId>(k)))] = static_cast<VertexId>(k);
  grid_rebuild_at_ = 2 * n;
}

// ---------------------------------------------------------------------------------------
// Location.

TriangleId FaceTriangulation::start_triangle(VertexId hint) const {
  if (hint < vtri_.size() && vtri_[hint] != kNoTriangle) return vtri_[hint];
  if (last_vertex_ < vtri_.size() && vtri_[last_vertex_] != kNoTriangle) return vtri_[last_vertex_];
  for (TriangleId t = 0; t < tris_.size(); ++t)
    if (tris_[t].v[0] != kDeadMark) return t;
  return kNoTriangle;
}

TriangleId FaceTriangulation::start_triangle(VertexId hint, const double* q) const {
  if (hint < vtri_.size() && vtri_[hint] != kNoTriangle) return vtri_[hint];
  VertexId best = kNoVertex;
  double best_d2 = 0;
  auto consider = [&](VertexId v) {
    if (v >= vtri_.size() || vtri_[v] == kNoTriangle) return;
    const double dx = pt(v)[0] - q[0], dy = pt(v)[1] - q[1], d2 = dx * dx + dy * dy;
    if (best == kNoVertex || d2 < best_d2) {
      best = v;
      best_d2 = d2;
    }
  };
  if (!grid_.empty()) {
    // q's cell, else the nearest ring of cells (up to 2) that has a vertex.
    const std::size_t c = grid_cell(q);
    consider(grid_[c]);
    const auto cx = static_cast<std::int64_t>(c % grid_nx_), cy = static_cast<std::int64_t>(c / grid_nx_);
    for (std::int64_t ring = 1; best == kNoVertex && ring <= 2; ++ring)
      for (std::int64_t y = cy - ring; y <= cy + ring; ++y)
        for (std::int64_t x = cx - ring; x <= cx + ring; ++x) {
          if (x < 0 || y < 0 || x >= grid_nx_ || y >= grid_ny_) continue;
          if (std::max(std::abs(x - cx), std::abs(y - cy)) != ring) continue;
          consider(grid_[std::size_t(y) * grid_nx_ + std::size_t(x)]);
        }
  }
  consider(last_vertex_);
  return best != kNoVertex ? vtri_[best] : start_triangle(kNoVertex);
}

FaceTriangulation::Location FaceTriangulation::walk(const double* q, TriangleId t) const {
  // Stochastic visibility walk (Devillers, Pion & Teillaud 2002): cross an edge that has q
  // strictly on its far side, trying the edges in a pseudo-random order. It terminates on
  // any triangulation (with probability 1; a generous step bound falls back to a scan).
  std::uint64_t rng = std::bit_cast<std::uint64_t>(q[0]) * 0x9E3779B97F4A7C15ULL ^
                      std::bit_cast<std::uint64_t>(q[1]) ^ 0x5DEECE66DULL;
  auto next = [&]() {
    rng ^= rng << 13;
    rng ^= rng >> 7;
    rng ^= rng << 17;
    return rng;
  };
  if (tris_[t].v[2] == kInf) {
    const Tri& G = tris_[t];
    if (orient(pt(G.v[0]), pt(G.v[1]), q) > 0) return {t, LocateType::outside_hull, 2};
    t = neighbor(t, 2);
  }
  const std::size_t limit = 8 * tris_.size() + 64;
  int from = -1;  // edge we entered through (known not to separate)
  for (std::size_t step = 0; step < limit; ++step) {
    const Tri& T = tris_[t];
    const int r = static_cast<int>(next() % 3);
    int zeros = 0, zero_edge[2] = {-1, -1};
    bool crossed = false;
    for (int k = 0; k < 3; ++k) {
      const int i = (r + k) % 3;
      if (i == from) continue;
      const int o = orient(pt(T.v[(i + 1) % 3]), pt(T.v[(i + 2) % 3]), q);
      if (o < 0) {
        const TriangleId u = neighbor(t, i);
        if (tris_[u].v[2] == kInf) return {u, LocateType::outside_hull, 2};
        from = neighbor_edge(t, i);
        t = u;
        crossed = true;
        break;
      }
      if (o == 0 && zeros < 2) zero_edge[zeros++] = i;
    }
    if (crossed) continue;
    if (from >= 0 && orient(pt(T.v[(from + 1) % 3]), pt(T.v[(from + 2) % 3]), q) == 0 &&
        zeros < 2)
      zero_edge[zeros++] = from;
    if (zeros == 0) return {t, LocateType::in_triangle, 0};
    if (zeros == 1) return {t, LocateType::on_edge, static_cast<std::uint8_t>(zero_edge[0])};
    return {t, LocateType::on_vertex, static_cast<std::uint8_t>(3 - zero_edge[0] - zero_edge[1])};
  }
  // Fallback (not expected): exhaustive search.
  for (TriangleId s = 0; s < tris_.size(); ++s) {
    const Tri& T = tris_[s];
    if (T.v[0] == kDeadMark || T.v[2] == kInf) continue;
    int o[3];
    for (int i = 0; i < 3; ++i) o[i] = orient(pt(T.v[(i + 1) % 3]), pt(T.v[(i + 2) % 3]), q);
    if (o[0] < 0 || o[1] < 0 || o[2] < 0) continue;
    const int zeros = (o[0] == 0) + (o[1] == 0) + (o[2] == 0);
    if (zeros == 0) return {s, LocateType::in_triangle, 0};
    if (zeros == 1)
      return {s, LocateType::on_edge, static_cast<std::uint8_t>(o[0] == 0 ? 0 : o[1] == 0 ? 1 : 2)};
    return {s, LocateType::on_vertex, static_cast<std::uint8_t>(o[0] != 0 ? 0 : o[1] != 0 ? 1 : 2)};
  }
  for (TriangleId s = 0; s < tris_.size(); ++s) {
    const Tri& T = tris_[s];
    if (T.v[0] == kDeadMark || T.v[2] != kInf) continue;
    if (orient(pt(T.v[0]), pt(T.v[1]), q) > 0) return {s, LocateType::outside_hull, 2};
  }
  throw std::logic_error("FaceTriangulation: point location failed (broken triangulation)");
}

FaceTriangulation::Location FaceTriangulation::locate(const Vec2& q, VertexId hint) const {
  if (!triangulated_) return {};
  const double p[2] = {q[0] + 0.0, q[1] + 0.0};
  return walk(p, start_triangle(hint, p));
}

// ---------------------------------------------------------------------------------------
// Bowyer-Watson insertion.

bool FaceTriangulation::conflict(TriangleId t, const double* q) const {
  const Tri& T = tris_[t];
  if (T.v[2] != kInf)
    return incircle_perturbed(pt(T.v[0]), pt(T.v[1]), pt(T.v[2]), q) == Sign::positive;
  // Ghost (a, b, inf): the open half-plane beyond the hull edge, plus the open edge.
  const double* a = pt(T.v[0]);
  const double* b = pt(T.v[1]);
  const int o = orient(a, b, q);
  if (o != 0) return o > 0;
  return detail::ft::strictly_between(a, b, q);
}

// The cavity of q: from the seed triangle(s) of its location, every triangle in conflict
// reachable across non-constraint edges. Marks members with the returned stamp in the
// thread-local scratch (and tested non-members with stamp + 1).
std::uint32_t FaceTriangulation::collect_cavity(const double* q, const Location& loc,
                                                std::vector<TriangleId>& cavity) const {
  auto& sc = scratch();
  const std::uint32_t e = sc.begin(tris_.size());
  cavity.clear();
  auto add = [&](TriangleId t) {
    sc.stamp[t] = e;
    cavity.push_back(t);
  };
  add(loc.triangle);
  if (loc.type == LocateType::on_edge) add(neighbor(loc.triangle, loc.i));
  for (std::size_t k = 0; k < cavity.size(); ++k) {
    const TriangleId t = cavity[k];
    const Tri& T = tris_[t];
    for (int i = 0; i < 3; ++i) {
      if ((T.cons >> i) & 1u) continue;
      const TriangleId u = T.n[i] >> 2;
      if (sc.stamp[u] == e || sc.stamp[u] == e + 1) continue;
      if (conflict(u, q)) {
        add(u);
      } else {
        sc.stamp[u] = e + 1;
      }
    }
  }
  return e;
}

// The boundary of a cavity (marked with stamp e), counterclockwise as seen from inside,
// into boundary_. False unless the cavity is a disk with every vertex on its boundary,
// star-shaped from q (every finite boundary edge strictly visible), and bounded by no
// constraint it also lies beyond.
bool FaceTriangulation::cavity_boundary(const double* q, std::uint32_t e,
                                        const std::vector<TriangleId>& cavity) {
  const auto& stamp = scratch().stamp;
  std::vector<BoundaryEdge>& boundary = boundary_;
  boundary.clear();
  for (const TriangleId t : cavity) {
    const Tri& T = tris_[t];
    for (int i = 0; i < 3; ++i) {
      const TriangleId u = T.n[i] >> 2;
      const bool is_cons = (T.cons >> i) & 1u;
      if (stamp[u] == e) {
        if (is_cons) return false;  // the cavity on both sides of a constraint
        continue;
      }
      const VertexId x = T.v[(i + 1) % 3], y = T.v[(i + 2) % 3];
      if (x != kInf && y != kInf && orient(pt(x), pt(y), q) <= 0) return false;
      boundary.push_back({x, y, T.n[i], detail::ft::edge_bits(T.cons, i)});
    }
  }
  if (boundary.size() != cavity.size() + 2) return false;  // an interior vertex or a hole
  // One boundary edge starts at each boundary vertex (a simple cycle).
  if (vmap_.size() < gid_.size() + 1) vmap_.resize(gid_.size() + 1, kNone);
  const std::size_t inf_slot = gid_.size();
  bool simple = true;
  std::size_t k = 0;
  for (; k < boundary.size(); ++k) {
    const std::size_t sx = boundary[k].x == kInf ? inf_slot : boundary[k].x;
    if (vmap_[sx] != kNone) {
      simple = false;
      break;
    }
    vmap_[sx] = static_cast<std::uint32_t>(k);
  }
  for (std::size_t j = 0; j < k; ++j) vmap_[boundary[j].x == kInf ? inf_slot : boundary[j].x] = kNone;
  return simple;
}

void FaceTriangulation::insert_vertex(VertexId v, const Location& loc) {
  const double* q = pt(v);
  std::vector<TriangleId>& cavity = cavity_;
  const std::uint32_t e = collect_cavity(q, loc, cavity);
  if (!cavity_boundary(q, e, cavity))
    throw std::logic_error("FaceTriangulation: cavity not a star-shaped disk (broken invariant)");
  fill_cavity(v, cavity);
  last_vertex_ = v;
}

// Replaces the cavity (its boundary in boundary_) by the triangles joining v to the
// boundary edges; created_ receives them.
void FaceTriangulation::fill_cavity(VertexId v, const std::vector<TriangleId>& cavity) {
  const std::vector<BoundaryEdge>& boundary = boundary_;
  const std::uint8_t flag = tris_[cavity[0]].flags & kInsideFlag;
  for (const TriangleId t : cavity) free_tri(t);

  // New triangles (x, y, v), the infinite vertex rotated to index 2. vmap_ holds, per
  // boundary vertex x, the index of the boundary edge starting at x.
  if (vmap_.size() < gid_.size() + 1) vmap_.resize(gid_.size() + 1, kNone);
  const std::size_t inf_slot = gid_.size();
  auto slot = [&](VertexId x) { return x == kInf ? inf_slot : std::size_t(x); };
  created_.clear();
  for (std::size_t k = 0; k < boundary.size(); ++k) {
    const BoundaryEdge& E = boundary[k];
    TriangleId t;
    int ie;  // index of the boundary edge (x, y) in t
    if (E.x == kInf) {
      t = new_tri(E.y, v, kInf);  // (inf, y, v) rotated
      ie = 1;
    } else if (E.y == kInf) {
      t = new_tri(v, E.x, kInf);  // (x, inf, v) rotated
      ie = 0;
    } else {
      t = new_tri(E.x, E.y, v);
      ie = 2;
    }
    Tri& T = tris_[t];
    T.flags = (T.v[2] == kInf) ? 0 : flag;
    T.n[ie] = E.outer;
    tris_[E.outer >> 2].n[E.outer & 3u] = t * 4 + static_cast<std::uint32_t>(ie);
    T.cons = detail::ft::edge_bits_at(E.bits, ie);
    vmap_[slot(E.x)] = static_cast<std::uint32_t>(k);
    created_.push_back(t);
  }
  // Link around v: in t = (x, y, v) the edge (y, v) is opposite x; in the triangle
  // u = (y, z, v) of the next boundary edge the edge (v, y) is opposite z.
  for (std::size_t k = 0; k < boundary.size(); ++k) {
    const std::uint32_t k2 = vmap_[slot(boundary[k].y)];
    if (k2 == kNone) throw std::logic_error("FaceTriangulation: cavity boundary not a cycle");
    const TriangleId t = created_[k], u = created_[k2];
    link(t, index_of(t, boundary[k].x), u, index_of(u, boundary[k2].y));
  }
  for (std::size_t k = 0; k < boundary.size(); ++k) vmap_[slot(boundary[k].x)] = kNone;
  for (const TriangleId t : created_) {
    const Tri& T = tris_[t];
    for (int i = 0; i < 3; ++i)
      if (T.v[i] != kInf) vtri_[T.v[i]] = t;
  }
}

}  // namespace sharpmesh

namespace sharpmesh {

// ---------------------------------------------------------------------------------------
// Building, insertion entry points.

void FaceTriangulation::build_from_pending(VertexId apex) {
  const VertexId p0 = pending_[0], p1 = pending_[1];
  VertexId a = p0, b = p1;
  if (orient(pt(p0), pt(p1), pt(apex)) < 0) std::swap(a, b);
  const TriangleId t = new_tri(a, b, apex);
  // Ghost (y, x, inf) for the hull edge x -> y; its edge 1 is (inf, y), its edge 0 (x, inf).
  const TriangleId g_ab = new_tri(b, a, kInf), g_bc = new_tri(apex, b, kInf),
                   g_ca = new_tri(a, apex, kInf);
  link(t, 2, g_ab, 2);
  link(t, 0, g_bc, 2);
  link(t, 1, g_ca, 2);
  link(g_ab, 1, g_bc, 0);
  link(g_bc, 1, g_ca, 0);
  link(g_ca, 1, g_ab, 0);
  vtri_[a] = vtri_[b] = vtri_[apex] = t;
  triangulated_ = true;
  std::vector<VertexId> rest(pending_.begin() + 2, pending_.end());
  pending_.clear();
  pending_.shrink_to_fit();
  std::sort(rest.begin(), rest.end(), [&](VertexId x, VertexId y) {
    return pt(x)[0] != pt(y)[0] ? pt(x)[0] < pt(y)[0] : pt(x)[1] < pt(y)[1];
  });
  last_vertex_ = apex;
  for (const VertexId w : rest) {
    const Location loc = walk(pt(w), start_triangle(last_vertex_));
    insert_vertex(w, loc);
  }
  last_vertex_ = apex;
}

FaceTriangulation::InsertResult FaceTriangulation::insert(const Vec3& p, GlobalId id,
                                                          VertexId hint, Changes* changes) {
  if (!p.allFinite()) throw std::invalid_argument("FaceTriangulation::insert: non-finite point");
  return insert_2d(to_local(p), id, hint, changes);
}

FaceTriangulation::InsertResult FaceTriangulation::insert_2d(const Vec2& q0, GlobalId id,
                                                             VertexId hint, Changes* changes) {
  if (!std::isfinite(q0[0]) || !std::isfinite(q0[1]))
    throw std::invalid_argument("FaceTriangulation::insert: non-finite point");
  const double q[2] = {q0[0] + 0.0, q0[1] + 0.0};
  InsertResult res;
  begin_changes();
  if (!triangulated_) {
    for (const VertexId w : pending_) {
      if (detail::ft::same_point(pt(w), q)) {
        res.status = Status::duplicate;
        res.vertex = w;
        end_changes(changes);
        return res;
      }
    }
    const bool builds = pending_.size() >= 2 && orient(pt(pending_[0]), pt(pending_[1]), q) != 0;
    res.vertex = add_vertex(Vec2(q[0], q[1]), id);
    if (builds) {
      build_from_pending(res.vertex);
    } else {
      pending_.push_back(res.vertex);
    }
    last_vertex_ = res.vertex;
    end_changes(changes);
    return res;
  }
  const Location loc = walk(q, start_triangle(hint, q));
  if (loc.type == LocateType::on_vertex) {
    res.status = Status::duplicate;
    res.vertex = tris_[loc.triangle].v[loc.i];
    end_changes(changes);
    return res;
  }
  if (loc.type == LocateType::on_edge && is_constraint_edge(loc.triangle, loc.i)) {
    res.status = Status::on_constraint;
    res.a = tris_[loc.triangle].v[(loc.i + 1) % 3];
    res.b = tris_[loc.triangle].v[(loc.i + 2) % 3];
    end_changes(changes);
    return res;
  }
  res.vertex = add_vertex(Vec2(q[0], q[1]), id);
  insert_vertex(res.vertex, loc);
  end_changes(changes);
  return res;
}

std::size_t FaceTriangulation::insert_points(std::span<const Vec3> points,
                                             std::span<const GlobalId> ids,
                                             std::vector<VertexId>* vertex_of) {
  if (!ids.empty() && ids.size() != points.size())
    throw std::invalid_argument("FaceTriangulation::insert_points: ids and points differ in size");
  std::vector<Vec3> local(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (!points[k].allFinite())
      throw std::invalid_argument("FaceTriangulation::insert_points: non-finite point");
    const Vec2 q = to_local(points[k]);
    local[k] = Vec3(q[0], q[1], 0.0);
  }
  tris_.reserve(tris_.size() + 2 * points.size() + 4);
  xy_.reserve(xy_.size() + 2 * points.size());
  gid_.reserve(gid_.size() + points.size());
  vtri_.reserve(vtri_.size() + points.size());
  BrioOptions brio;
  brio.seed = options_.seed;
  const std::vector<std::uint32_t> order = brio_order(local, brio);
  if (vertex_of != nullptr) vertex_of->assign(points.size(), kNoVertex);
  std::size_t inserted = 0;
  VertexId hint = kNoVertex;
  for (const std::uint32_t k : order) {
    const InsertResult r =
        insert_2d(Vec2(local[k][0], local[k][1]), ids.empty() ? kNoGlobalId : ids[k], hint);
    if (r.status == Status::ok) ++inserted;
    if (r.status == Status::ok || r.status == Status::duplicate) hint = r.vertex;
    if (vertex_of != nullptr && r.status != Status::on_constraint) (*vertex_of)[k] = r.vertex;
  }
  return inserted;
}

// ---------------------------------------------------------------------------------------
// Queries.

void FaceTriangulation::conflict_region(const Vec2& q0, VertexId hint, ConflictRegion& out) const {
  out.status = Status::ok;
  out.vertex = out.a = out.b = kNoVertex;
  out.location = Location{};
  out.triangles.clear();
  out.vertices.clear();
  out.constraints.clear();
  const double q[2] = {q0[0] + 0.0, q0[1] + 0.0};
  if (!triangulated_) {
    for (const VertexId w : pending_) {
      if (detail::ft::same_point(pt(w), q)) {
        out.status = Status::duplicate;
        out.vertex = w;
        return;
      }
    }
    out.vertices = pending_;
    std::sort(out.vertices.begin(), out.vertices.end());
    return;
  }
  const Location loc = walk(q, start_triangle(hint, q));
  out.location = loc;
  if (loc.type == LocateType::on_vertex) {
    out.status = Status::duplicate;
    out.vertex = tris_[loc.triangle].v[loc.i];
    return;
  }
  if (loc.type == LocateType::on_edge && is_constraint_edge(loc.triangle, loc.i)) {
    out.status = Status::on_constraint;
    out.a = tris_[loc.triangle].v[(loc.i + 1) % 3];
    out.b = tris_[loc.triangle].v[(loc.i + 2) % 3];
    return;
  }
  auto& cavity = scratch().queue;
  collect_cavity(q, loc, cavity);
  for (const TriangleId t : cavity) {
    const Tri& T = tris_[t];
    out.triangles.push_back({t, T.generation});
    for (int i = 0; i < 3; ++i) {
      if (T.v[i] != kInf) out.vertices.push_back(T.v[i]);
      if ((T.cons >> i) & 1u) out.constraints.push_back({T.v[(i + 1) % 3], T.v[(i + 2) % 3]});
    }
  }
  std::sort(out.vertices.begin(), out.vertices.end());
  out.vertices.erase(std::unique(out.vertices.begin(), out.vertices.end()), out.vertices.end());
}

void FaceTriangulation::incident_triangles(VertexId v, std::vector<TriangleId>& out,
                                           bool include_ghosts) const {
  out.clear();
  if (v >= vtri_.size()) throw std::out_of_range("FaceTriangulation: vertex id out of range");
  const TriangleId t0 = vtri_[v];
  if (t0 == kNoTriangle) return;
  TriangleId t = t0;
  std::size_t guard = 0;
  do {
    if (include_ghosts || tris_[t].v[2] != kInf) out.push_back(t);
    t = neighbor(t, (index_of(t, v) + 1) % 3);
    if (++guard > num_alive_) throw std::logic_error("FaceTriangulation: vertex link not a cycle");
  } while (t != t0);
}

void FaceTriangulation::neighbors(VertexId v, std::vector<VertexId>& out) const {
  out.clear();
  if (v >= vtri_.size()) throw std::out_of_range("FaceTriangulation: vertex id out of range");
  if (!triangulated_) {
    // Collinear vertices: the neighbours along the line (lexicographic order).
    auto less = [&](VertexId x, VertexId y) {
      return pt(x)[0] != pt(y)[0] ? pt(x)[0] < pt(y)[0] : pt(x)[1] < pt(y)[1];
    };
    VertexId before = kNoVertex, after = kNoVertex;
    for (const VertexId w : pending_) {
      if (w == v) continue;
      if (less(w, v) && (before == kNoVertex || less(before, w))) before = w;
      if (less(v, w) && (after == kNoVertex || less(w, after))) after = w;
    }
    if (before != kNoVertex) out.push_back(before);
    if (after != kNoVertex) out.push_back(after);
    std::sort(out.begin(), out.end());
    return;
  }
  const TriangleId t0 = vtri_[v];
  TriangleId t = t0;
  std::size_t guard = 0;
  do {
    const int i = index_of(t, v);
    const VertexId w = tris_[t].v[(i + 1) % 3];
    if (w != kInf) out.push_back(w);
    t = neighbor(t, (i + 1) % 3);
    if (++guard > num_alive_) throw std::logic_error("FaceTriangulation: vertex link not a cycle");
  } while (t != t0);
  std::sort(out.begin(), out.end());
}

bool FaceTriangulation::find_edge(VertexId a, VertexId b, TriangleId& t, int& i) const {
  if (!triangulated_ || a >= vtri_.size() || b >= vtri_.size() || a == b) return false;
  const TriangleId t0 = vtri_[a];
  TriangleId s = t0;
  std::size_t guard = 0;
  do {
    const int ia = index_of(s, a);
    if (tris_[s].v[(ia + 1) % 3] == b) {
      t = s;
      i = (ia + 2) % 3;
      return true;
    }
    s = neighbor(s, (ia + 1) % 3);
    if (++guard > num_alive_) throw std::logic_error("FaceTriangulation: vertex link not a cycle");
  } while (s != t0);
  return false;
}

bool FaceTriangulation::is_edge(VertexId a, VertexId b) const {
  TriangleId t;
  int i;
  return find_edge(a, b, t, i);
}

bool FaceTriangulation::is_constraint(VertexId a, VertexId b) const {
  return constraints_.count(key(a, b)) != 0;
}

bool FaceTriangulation::constraint_info(VertexId a, VertexId b, ConstraintInfo& info) const {
  const auto it = constraints_.find(key(a, b));
  if (it == constraints_.end()) return false;
  info = it->second;
  return true;
}

Sign FaceTriangulation::in_diametral_circle(VertexId a, VertexId b, const Vec2& q) const {
  const double p[2] = {q[0], q[1]};
  return sharpmesh::in_diametral_circle(pt(a), pt(b), p);
}

Sign FaceTriangulation::in_diametral_circle(VertexId a, VertexId b, VertexId q) const {
  return sharpmesh::in_diametral_circle(pt(a), pt(b), pt(q));
}

bool FaceTriangulation::is_delaunay_edge(TriangleId t, int i) const {
  const Tri& T = tris_[t];
  const TriangleId u = T.n[i] >> 2;
  if (T.v[2] == kInf || tris_[u].v[2] == kInf) return true;
  const VertexId d = tris_[u].v[T.n[i] & 3u];
  return incircle_perturbed(pt(T.v[0]), pt(T.v[1]), pt(T.v[2]), pt(d)) != Sign::positive;
}

bool FaceTriangulation::is_locally_delaunay(TriangleId t, int i) const {
  return is_constraint_edge(t, i) || is_delaunay_edge(t, i);
}

Vec2 FaceTriangulation::circumcenter_2d(TriangleId t) const {
  const Tri& T = tris_[t];
  if (T.v[2] == kInf) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return Vec2(nan, nan);
  }
  const double* a = pt(T.v[0]);
  const double* b = pt(T.v[1]);
  const double* c = pt(T.v[2]);
  const double bx = b[0] - a[0], by = b[1] - a[1], cx = c[0] - a[0], cy = c[1] - a[1];
  const double b2 = bx * bx + by * by, c2 = cx * cx + cy * cy;
  const double d = 2.0 * (bx * cy - by * cx);
  return Vec2(a[0] + (cy * b2 - by * c2) / d, a[1] + (bx * c2 - cx * b2) / d);
}

double FaceTriangulation::circumradius(TriangleId t) const {
  const Tri& T = tris_[t];
  if (T.v[2] == kInf) return std::numeric_limits<double>::infinity();
  const Vec2 c = circumcenter_2d(t);
  const double* a = pt(T.v[0]);
  return std::hypot(c[0] - a[0], c[1] - a[1]);
}

// ---------------------------------------------------------------------------------------
// Inside / outside.

bool FaceTriangulation::classify() {
  classification_stale_ = false;
  if (!triangulated_) {
    classification_consistent_ = true;
    return true;
  }
  auto& sc = scratch();
  const std::uint32_t e = sc.begin(tris_.size());
  auto& queue = sc.queue;
  queue.clear();
  for (TriangleId t = 0; t < tris_.size(); ++t) {
    Tri& T = tris_[t];
    if (T.v[0] == kDeadMark || T.v[2] != kInf) continue;
    T.flags = static_cast<std::uint8_t>(T.flags & ~kInsideFlag);
    sc.stamp[t] = e;
    queue.push_back(t);
  }
  bool consistent = true;
  for (std::size_t k = 0; k < queue.size(); ++k) {
    const TriangleId t = queue[k];
    const Tri& T = tris_[t];
    for (int i = 0; i < 3; ++i) {
      const TriangleId u = T.n[i] >> 2;
      const std::uint8_t want = (T.flags & kInsideFlag) ^ ((T.cons >> (3 + i)) & 1u);
      Tri& U = tris_[u];
      if (sc.stamp[u] != e) {
        sc.stamp[u] = e;
        U.flags = static_cast<std::uint8_t>((U.flags & ~kInsideFlag) | want);
        queue.push_back(u);
      } else if ((U.flags & kInsideFlag) != want) {
        consistent = false;
      }
    }
  }
  classification_consistent_ = consistent;
  return consistent;
}

void FaceTriangulation::reclassify_created() {
  auto& sc = scratch();
  const std::uint32_t e = sc.begin(tris_.size());  // e: new, unassigned; e + 1: assigned
  auto& queue = sc.queue;
  queue.clear();
  std::vector<TriangleId>& fresh = created_;
  fresh.clear();
  for (const TriangleHandle& h : raw_created_) {
    if (is_alive(h) && sc.stamp[h.id] != e) {
      sc.stamp[h.id] = e;
      fresh.push_back(h.id);
    }
  }
  for (const TriangleId t : fresh) {
    Tri& T = tris_[t];
    if (T.v[2] == kInf) {
      T.flags = static_cast<std::uint8_t>(T.flags & ~kInsideFlag);
      sc.stamp[t] = e + 1;
      queue.push_back(t);
      continue;
    }
    for (int i = 0; i < 3; ++i) {
      const TriangleId u = T.n[i] >> 2;
      if (sc.stamp[u] == e || sc.stamp[u] == e + 1) continue;  // new too
      const std::uint8_t want = (tris_[u].flags & kInsideFlag) ^ ((T.cons >> (3 + i)) & 1u);
      T.flags = static_cast<std::uint8_t>((T.flags & ~kInsideFlag) | want);
      sc.stamp[t] = e + 1;
      queue.push_back(t);
      break;
    }
  }
  for (std::size_t k = 0; k < queue.size(); ++k) {
    const Tri& T = tris_[queue[k]];
    for (int i = 0; i < 3; ++i) {
      const TriangleId u = T.n[i] >> 2;
      if (sc.stamp[u] != e) continue;
      Tri& U = tris_[u];
      const std::uint8_t want = (T.flags & kInsideFlag) ^ ((T.cons >> (3 + i)) & 1u);
      U.flags = static_cast<std::uint8_t>((U.flags & ~kInsideFlag) | want);
      sc.stamp[u] = e + 1;
      queue.push_back(u);
    }
  }
}

FaceTriangulation::FacePosition FaceTriangulation::face_position(const Vec2& q,
                                                                 VertexId hint) const {
  if (classification_stale_)
    throw std::logic_error("FaceTriangulation::face_position: classify() after inserting boundary constraints");
  if (!triangulated_) return FacePosition::outside;
  const Location loc = locate(q, hint);
  const auto side = [&](TriangleId t) {
    return (tris_[t].flags & kInsideFlag) ? FacePosition::inside : FacePosition::outside;
  };
  switch (loc.type) {
    case LocateType::outside_hull:
    case LocateType::empty:
      return FacePosition::outside;
    case LocateType::in_triangle:
      return side(loc.triangle);
    case LocateType::on_edge:
      return is_boundary_edge(loc.triangle, loc.i) ? FacePosition::boundary : side(loc.triangle);
    case LocateType::on_vertex: {
      const VertexId w = tris_[loc.triangle].v[loc.i];
      const TriangleId t0 = vtri_[w];
      TriangleId t = t0;
      do {
        const int iw = index_of(t, w);
        if (is_boundary_edge(t, (iw + 1) % 3) || is_boundary_edge(t, (iw + 2) % 3))
          return FacePosition::boundary;
        t = neighbor(t, (iw + 1) % 3);
      } while (t != t0);
      return side(loc.triangle);
    }
  }
  return FacePosition::outside;
}

// ---------------------------------------------------------------------------------------
// Validity.

bool FaceTriangulation::is_valid(std::string* why) const {
  auto fail = [&](const std::string& msg) {
    if (why != nullptr) *why = msg;
    return false;
  };
  const std::size_t nv = gid_.size();
  if (xy_.size() != 2 * nv || vtri_.size() != nv) return fail("vertex arrays differ in size");
  std::size_t with_gid = 0;
  for (VertexId v = 0; v < nv; ++v) {
    if (gid_[v] == kNoGlobalId) continue;
    ++with_gid;
    if (by_gid_.find(gid_[v]) != v)
      return fail("global id map misses vertex " + std::to_string(v));
  }
  if (with_gid != by_gid_.size()) return fail("global id map has extra entries");
  if (!triangulated_) {
    if (num_alive_ != 0) return fail("triangles before the triangulation is built");
    if (pending_.size() != nv) return fail("pending vertices do not cover all vertices");
    for (std::size_t k = 2; k < pending_.size(); ++k)
      if (orient(pt(pending_[0]), pt(pending_[1]), pt(pending_[k])) != 0)
        return fail("pending vertices not collinear");
    if (!constraints_.empty()) return fail("constraints before the triangulation is built");
    return true;
  }
  if (!pending_.empty()) return fail("pending vertices after the build");
  // Free list.
  std::size_t dead = 0;
  for (TriangleId t = free_head_; t != kNoTriangle; t = tris_[t].n[0]) {
    if (t >= tris_.size() || tris_[t].v[0] != kDeadMark) return fail("free list corrupt");
    if (++dead > tris_.size()) return fail("free list cycles");
  }
  std::size_t alive = 0, finite = 0, half_constraints = 0;
  for (TriangleId t = 0; t < tris_.size(); ++t) {
    const Tri& T = tris_[t];
    if (T.v[0] == kDeadMark) continue;
    ++alive;
    const std::string name = "triangle " + std::to_string(t);
    const bool ghost = T.v[2] == kInf;
    if (!ghost) ++finite;
    for (int i = 0; i < 3; ++i) {
      if (T.v[i] == kInf ? i != 2 : T.v[i] >= nv) return fail(name + " has a bad vertex id");
    }
    if (T.v[0] == T.v[1] || T.v[1] == T.v[2] || T.v[0] == T.v[2])
      return fail(name + " repeats a vertex");
    if (!ghost && orient(pt(T.v[0]), pt(T.v[1]), pt(T.v[2])) <= 0)
      return fail(name + " is not counterclockwise");
    if (ghost && (T.flags & kInsideFlag) && !classification_stale_)
      return fail(name + " is a ghost marked inside");
    for (int i = 0; i < 3; ++i) {
      const TriangleId u = T.n[i] >> 2;
      const int j = static_cast<int>(T.n[i] & 3u);
      if (u >= tris_.size() || tris_[u].v[0] == kDeadMark || j == 3)
        return fail(name + " has a dead or bad neighbour");
      const Tri& U = tris_[u];
      if (U.n[j] != t * 4 + static_cast<std::uint32_t>(i))
        return fail(name + " neighbour reference not symmetric");
      if (U.v[(j + 1) % 3] != T.v[(i + 2) % 3] || U.v[(j + 2) % 3] != T.v[(i + 1) % 3])
        return fail(name + " and its neighbour do not share the edge");
      if (detail::ft::edge_bits(T.cons, i) != detail::ft::edge_bits(U.cons, j))
        return fail(name + " and its neighbour disagree on the constraint bits");
      const VertexId x = T.v[(i + 1) % 3], y = T.v[(i + 2) % 3];
      const std::uint8_t bits = detail::ft::edge_bits(T.cons, i);
      if ((bits & 2u) && !(bits & 1u)) return fail(name + " boundary bit without constraint");
      if (x == kInf || y == kInf) {
        if (bits != 0) return fail(name + " infinite edge marked as constraint");
        continue;
      }
      if (bits & 1u) {
        ++half_constraints;
        const auto it = constraints_.find(key(x, y));
        if (it == constraints_.end())
          return fail(name + " edge (" + std::to_string(x) + ", " + std::to_string(y) +
                      ") marked but not a registered constraint");
        if (((bits >> 1) & 1u) != (it->second.kind == ConstraintKind::boundary ? 1u : 0u))
          return fail(name + " boundary bit disagrees with the constraint's kind");
      } else if (!is_delaunay_edge(t, i)) {
        return fail(name + " edge (" + std::to_string(x) + ", " + std::to_string(y) +
                    ") is not locally Delaunay");
      }
      if (!classification_stale_ && classification_consistent_ &&
          ((T.flags ^ U.flags) & kInsideFlag) != ((bits >> 1) & 1u))
        return fail(name + " inside flags disagree with the boundary edges");
    }
  }
  if (alive != num_alive_ || finite != num_finite_) return fail("triangle counts are off");
  if (alive + dead != tris_.size()) return fail("free list misses dead triangles");
  if (alive != 2 * nv - 2) return fail("Euler count: " + std::to_string(alive) +
                                       " triangles for " + std::to_string(nv) + " vertices");
  if (half_constraints != 2 * constraints_.size())
    return fail("registered constraints are not all edges");
  // Vertex links and the hull.
  std::size_t link_sum = 0;
  for (VertexId v = 0; v < nv; ++v) {
    const TriangleId t0 = vtri_[v];
    if (t0 >= tris_.size() || tris_[t0].v[0] == kDeadMark || index_of(t0, v) < 0)
      return fail("vertex " + std::to_string(v) + " has no incident triangle");
    TriangleId t = t0;
    std::size_t k = 0;
    do {
      t = neighbor(t, (index_of(t, v) + 1) % 3);
      if (++k > alive || index_of(t, v) < 0)
        return fail("link of vertex " + std::to_string(v) + " is not a cycle");
    } while (t != t0);
    link_sum += k;
  }
  std::size_t ghosts = 0;
  for (TriangleId t = 0; t < tris_.size(); ++t) {
    const Tri& G = tris_[t];
    if (G.v[0] == kDeadMark || G.v[2] != kInf) continue;
    ++ghosts;
    // The next hull edge: across the ghost's edge (b, inf), edge 0.
    const TriangleId h = neighbor(t, 0);
    const Tri& H = tris_[h];
    if (H.v[2] != kInf || H.v[0] != G.v[1]) return fail("ghosts do not chain around the hull");
    const int o = orient(pt(G.v[0]), pt(G.v[1]), pt(H.v[1]));
    if (o > 0) return fail("hull not convex at vertex " + std::to_string(G.v[1]));
    if (o == 0 && !detail::ft::strictly_between(pt(G.v[0]), pt(H.v[1]), pt(G.v[1])))
      return fail("hull folds back at vertex " + std::to_string(G.v[1]));
  }
  if (link_sum + ghosts != 3 * alive) return fail("vertex links do not cover the triangles");
  for (const auto& [k, info] : constraints_) {
    const auto a = static_cast<VertexId>(k >> 32), b = static_cast<VertexId>(k & 0xFFFFFFFFu);
    TriangleId t;
    int i;
    if (!find_edge(a, b, t, i))
      return fail("constraint (" + std::to_string(a) + ", " + std::to_string(b) + ") is not an edge");
    if (!is_constraint_edge(t, i))
      return fail("constraint (" + std::to_string(a) + ", " + std::to_string(b) + ") not marked");
  }
  return true;
}

}  // namespace sharpmesh
