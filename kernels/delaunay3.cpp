// Delaunay3: incremental Bowyer-Watson tetrahedralization. Design notes, error bounds of
// the inline filters and measured figures: docs/delaunay.md.
#include "sharpmesh/kernels/delaunay3.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <climits>
#include <cstring>
#include <new>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <memory>

#include "sharpmesh/kernels/predicates.hpp"
#include "sharpmesh/kernels/spatial_sort.hpp"
#include "sharpmesh/kernels/detail/delaunay3.hpp"

namespace sharpmesh {

static_assert(sizeof(Delaunay3::Tet) == 32, "a tet is two uint32 quadruples");

namespace {

using namespace detail::d3;  // VertexId, TetId, Tet, kInf, kMask, kMark
// Scratch marks during a cavity search: top bit of n[0] = in the cavity, top bit of n[1] =
// tested, not in conflict. All marks are cleared before insert() returns.
constexpr std::size_t kMaxTets = std::size_t{1} << 29;  // tet*4+face must fit in 31 bits

// ---------------------------------------------------------------------------------------
// Predicates, in three tiers (docs/delaunay.md, "Predicates", proves every constant):
//  1. inline semi-static filters: the sign when the error bound certifies it;
//  2. the dyadic-grid path: if every coordinate is an integer multiple of 2^q (q >= -127,
//     the "grain", kept per vertex) and the differences are small in units of 2^q, every
//     operation of the filter's evaluation has an exactly representable result, so the
//     filter's value IS the determinant; exact zeros (cospherical grid points) are then
//     resolved by the symbolic perturbation from a few exact orient3d's;
//  3. otherwise the exact predicates of predicates.hpp (expansion arithmetic).

constexpr double kO3Bound = 5.4e-15;  // > 48.001 u, u = 2^-53
constexpr double kO3Lo = 1e-97;       // range of every per-axis maximum
constexpr double kO3Hi = 1e100;
constexpr double kISBound = 4.3e-14;  // > 384.01 u
constexpr double kISLo = 1e-116;      // range of the largest lift
constexpr double kISHi = 1e120;
constexpr double kO3Dyadic = 1e10;   // orient3d exact if sum of squared maxima < this 4^q
constexpr double kISDyadic = 6.5e5;  // insphere exact if the largest lift < this 4^q
constexpr int kNoGrain = -128;       // "not on a usable dyadic grid"

inline double max3(double a, double b, double c) { return std::max(a, std::max(b, c)); }
inline double max4(double a, double b, double c, double d) {
  return std::max(std::max(a, b), std::max(c, d));
}
inline int sign_of(double x) { return x > 0 ? 1 : (x < 0 ? -1 : 0); }

// 4^q as a double, q in [-127, 127].
inline double pow4(int q) {
  const std::uint64_t bits = static_cast<std::uint64_t>(2 * q + 1023) << 52;
  double x;
  std::memcpy(&x, &bits, sizeof x);
  return x;
}

// The grain of a point: the largest q <= 127 such that its coordinates are multiples of
// 2^q, or kNoGrain if that is below -127.
std::int8_t point_grain(const double* p) {
  int q = 127;
  for (int k = 0; k < 3; ++k) {
    if (p[k] == 0) continue;
    std::uint64_t bits;
    std::memcpy(&bits, p + k, sizeof bits);
    const int e = static_cast<int>((bits >> 52) & 0x7FF);
    const std::uint64_t m = bits & ((std::uint64_t{1} << 52) - 1);
    const int lsb = e == 0 ? -1074 + __builtin_ctzll(m)
                           : e - 1075 + __builtin_ctzll(m | (std::uint64_t{1} << 52));
    q = std::min(q, lsb);
  }
  return static_cast<std::int8_t>(std::max(q, kNoGrain));
}

// det[r0; r1; r2] with Shewchuk's orient3d evaluation order.
inline double det3(const double* r0, const double* r1, const double* r2) {
  return r0[0] * (r1[1] * r2[2] - r1[2] * r2[1]) + r1[0] * (r2[1] * r0[2] - r2[2] * r0[1]) +
         r2[0] * (r0[1] * r1[2] - r0[2] * r1[1]);
}

[[gnu::noinline]] int orient3d_library(const double* a, const double* b, const double* c,
                                       const double* d) {
  return to_int(orient3d(a, b, c, d));
}

// Sign of orient3d(a,b,c,d) = sign det[a-d; b-d; c-d], exact; q = the points' least grain.
inline int orient3d_sign(const double* a, const double* b, const double* c, const double* d,
                         int q) {
  const double ad[3] = {a[0] - d[0], a[1] - d[1], a[2] - d[2]};
  const double bd[3] = {b[0] - d[0], b[1] - d[1], b[2] - d[2]};
  const double cd[3] = {c[0] - d[0], c[1] - d[1], c[2] - d[2]};
  const double mx = max3(std::fabs(ad[0]), std::fabs(bd[0]), std::fabs(cd[0]));
  const double my = max3(std::fabs(ad[1]), std::fabs(bd[1]), std::fabs(cd[1]));
  const double mz = max3(std::fabs(ad[2]), std::fabs(bd[2]), std::fabs(cd[2]));
  const double det = det3(ad, bd, cd);
  const double lo = std::min(mx, std::min(my, mz));
  const double hi = std::max(mx, std::max(my, mz));
  if (lo >= kO3Lo && hi <= kO3Hi) [[likely]] {
    const double bound = kO3Bound * (mx * my * mz);
    if (det > bound) return 1;
    if (det < -bound) return -1;
  }
  if (q != kNoGrain && mx * mx + my * my + mz * mz < kO3Dyadic * pow4(q)) return sign_of(det);
  return orient3d_library(a, b, c, d);
}

// Lexicographic order of points (x, then y, then z).
inline bool lex_less(const double* p, const double* q) {
  if (p[0] != q[0]) return p[0] < q[0];
  if (p[1] != q[1]) return p[1] < q[1];
  return p[2] < q[2];
}

// The symbolic perturbation of insphere for five points on a dyadic grid with an exactly
// zero determinant (lifts |p|^2 + eps^rank(p), the lexicographically largest point
// perturbed most, as insphere_perturbed in predicates.hpp): D_eps = sum_r eps^rank(r)
// Cof(r), Cof(r) = (-1)^(r+1) orient3d(the rows other than r) of det[(p, |p|^2, 1)], so
// the largest point with a nonzero cofactor decides. The cofactors' differences have
// squared lengths below 4 kISDyadic 4^q, so det3 in double is exact.
[[gnu::noinline]] int insphere_tie(const double* const* P) {
  unsigned used = 0;
  for (int k = 0; k < 5; ++k) {
    int r = -1;
    for (int i = 0; i < 5; ++i)
      if (!(used & (1u << i)) && (r < 0 || lex_less(P[r], P[i]))) r = i;
    used |= 1u << r;
    const double* w[4];
    for (int i = 0, m = 0; i < 5; ++i)
      if (i != r) w[m++] = P[i];
    const double w0[3] = {w[0][0] - w[3][0], w[0][1] - w[3][1], w[0][2] - w[3][2]};
    const double w1[3] = {w[1][0] - w[3][0], w[1][1] - w[3][1], w[1][2] - w[3][2]};
    const double w2[3] = {w[2][0] - w[3][0], w[2][1] - w[3][1], w[2][2] - w[3][2]};
    const double o = det3(w0, w1, w2);
    if (o != 0) return ((o > 0) == (r % 2 == 1)) ? 1 : -1;
  }
  return 0;  // five coplanar points
}

[[gnu::noinline]] bool insphere_library(const double* a, const double* b, const double* c,
                                        const double* d, const double* e) {
  return insphere_perturbed(a, b, c, d, e) == Sign::positive;
}

// e strictly inside the perturbed circumsphere of the positively oriented (a,b,c,d)?
// grain() = the five points' least grain (evaluated only when the filter fails).
template <class GrainFn>
[[gnu::always_inline]] inline bool in_sphere(const double* a, const double* b, const double* c,
                                             const double* d, const double* e, GrainFn grain) {
  const double aex = a[0] - e[0], aey = a[1] - e[1], aez = a[2] - e[2];
  const double bex = b[0] - e[0], bey = b[1] - e[1], bez = b[2] - e[2];
  const double cex = c[0] - e[0], cey = c[1] - e[1], cez = c[2] - e[2];
  const double dex = d[0] - e[0], dey = d[1] - e[1], dez = d[2] - e[2];
  const double ab = aex * bey - bex * aey;
  const double bc = bex * cey - cex * bey;
  const double cd = cex * dey - dex * cey;
  const double da = dex * aey - aex * dey;
  const double ac = aex * cey - cex * aey;
  const double bd = bex * dey - dex * bey;
  const double abc = aez * bc - bez * ac + cez * ab;
  const double bcd = bez * cd - cez * bd + dez * bc;
  const double cda = cez * da + dez * ac + aez * cd;
  const double dab = dez * ab + aez * bd + bez * da;
  const double alift = aex * aex + aey * aey + aez * aez;
  const double blift = bex * bex + bey * bey + bez * bez;
  const double clift = cex * cex + cey * cey + cez * cez;
  const double dlift = dex * dex + dey * dey + dez * dez;
  const double det = (dlift * abc - clift * dab) + (blift * cda - alift * bcd);
  // Every monomial of det is at most L^(5/2), L the largest lift.
  const double lmax = max4(alift, blift, clift, dlift);
  if (lmax >= kISLo && lmax <= kISHi) [[likely]] {
    const double bound = kISBound * (lmax * lmax) * std::sqrt(lmax);
    if (det > bound) return true;
    if (det < -bound) return false;
  }
  const int q = grain();
  if (q != kNoGrain && lmax < kISDyadic * pow4(q)) {
    if (det != 0) return det > 0;
    const double* P[5] = {a, b, c, d, e};
    return insphere_tie(P) > 0;
  }
  return insphere_library(a, b, c, d, e);
}

// ---------------------------------------------------------------------------------------
// Small helpers.

inline std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

inline std::uint64_t seed_of(const double* p) {
  std::uint64_t h = 0x243F6A8885A308D3ULL;
  for (int k = 0; k < 3; ++k) {
    std::uint64_t bits;
    std::memcpy(&bits, p + k, sizeof bits);
    h = mix64(h ^ bits);
  }
  return h | 1;
}

// Vertices of face i of a tet: the indices other than i.
constexpr int kFaceIdx[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};

// Open-addressing set of tet ids with two states, cleared in O(1) by a generation stamp.
// Used by the const queries (one per thread).
class TetMarks {
 public:
  // 0 = unseen, else the state stored.
  int get(TetId t) const {
    std::size_t h = hash(t);
    for (;;) {
      const Slot& s = slots_[h];
      if (s.stamp != stamp_) return 0;
      if (s.tet == t) return s.state;
      h = (h + 1) & mask_;
    }
  }
  void set(TetId t, int state) { claim(t, state).state = state; }
  // Marks t with `state` if it is unseen; returns whether it was (one probe sequence).
  bool set_if_unseen(TetId t, int state) {
    const std::size_t before = count_;
    claim(t, state);
    return count_ != before;
  }
  void clear() {
    count_ = 0;
    if (++stamp_ == 0) {  // wrapped: really clear
      for (Slot& s : slots_) s.stamp = 0;
      stamp_ = 1;
    }
  }

 private:
  struct Slot {
    TetId tet;
    std::uint32_t stamp;
    int state;
  };
  // t's slot; an unseen t gets a new slot holding `state`.
  Slot& claim(TetId t, int state) {
    if (2 * (count_ + 1) > slots_.size()) grow();
    std::size_t h = hash(t);
    for (;;) {
      Slot& s = slots_[h];
      if (s.stamp != stamp_) {
        s = Slot{t, stamp_, state};
        ++count_;
        return s;
      }
      if (s.tet == t) return s;
      h = (h + 1) & mask_;
    }
  }
  std::size_t hash(TetId t) const {
    return static_cast<std::size_t>((static_cast<std::uint64_t>(t) * 0x9E3779B97F4A7C15ULL) >> 40) &
           mask_;
  }
  void grow() {
    std::vector<Slot> old;
    old.swap(slots_);
    const std::size_t n = old.empty() ? 256 : 2 * old.size();
    slots_.assign(n, Slot{0, 0, 0});
    mask_ = n - 1;
    const std::uint32_t st = stamp_;
    count_ = 0;
    for (const Slot& s : old)
      if (s.stamp == st) set(s.tet, s.state);
  }
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
  std::size_t count_ = 0;
  std::uint32_t stamp_ = 1;
};

struct QueryScratch {
  TetMarks marks;
  TetMarks vertex_marks;  // keyed by vertex id (conflict_region's neighbour set)
  std::vector<TetId> stack;
};

QueryScratch& query_scratch() {
  thread_local QueryScratch s;
  return s;
}

// Realloc-based growth: glibc moves large blocks with mremap (no copy, no doubled peak).
// The returned pointer is 64-byte aligned inside the block; `offset` remembers where.
void* grow_aligned(void* block, std::size_t& offset, std::size_t used_bytes,
                   std::size_t new_bytes) {
  void* nb = std::realloc(block, new_bytes + 64);
  if (nb == nullptr) throw std::bad_alloc();
  const auto base = reinterpret_cast<std::uintptr_t>(nb);
  const std::size_t want = (64 - (base & 63)) & 63;
  if (want != offset) {
    std::memmove(static_cast<char*>(nb) + want, static_cast<char*>(nb) + offset, used_bytes);
    offset = want;
  }
  return nb;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// insert()'s scratch (owned, never shared between threads).
struct Delaunay3::Scratch {
  std::vector<TetId> cavity;
  std::vector<TetId> rejected;
  std::vector<std::uint32_t> boundary;  // face refs c*4+j of the cavity's boundary
  std::vector<TetId> created;
  struct EdgeSlot {
    std::uint64_t key;
    std::uint32_t ref;
    std::uint32_t stamp;
  };
  std::vector<EdgeSlot> edges;
  std::uint32_t edge_stamp = 0;
  std::vector<VertexId> nbr;              // the cavity's boundary vertices
  std::vector<std::uint32_t> edge_matrix;  // 64 x 64: oriented edge -> face ref
  std::vector<std::uint32_t> pairs;        // per new face: its reversed edge's cell
  std::vector<TetId> owner;                // per local id: a new tet containing it
  // Raw blocks behind the aligned arrays (see grow_aligned).
  void* tet_block = nullptr;
  std::size_t tet_offset = 0;
  void* point_block = nullptr;
  std::size_t point_offset = 0;
  void* vtet_block = nullptr;
  std::size_t vtet_offset = 0;
  void* grain_block = nullptr;
  std::size_t grain_offset = 0;
  // While the vertices span less than 3 dimensions: exact-coordinate index for
  // duplicates, and the affinely independent vertices found so far.
  struct KeyHash {
    std::size_t operator()(const std::array<std::uint64_t, 3>& k) const {
      return static_cast<std::size_t>(mix64(k[0] ^ mix64(k[1] ^ mix64(k[2]))));
    }
  };
  std::unordered_map<std::array<std::uint64_t, 3>, VertexId, KeyHash> pending_index;
  VertexId basis[3] = {kNoVertex, kNoVertex, kNoVertex};
  int basis_size = 0;
  std::uint64_t walk_state = 0x9E3779B97F4A7C15ULL;

  std::size_t bytes() const {
    return cavity.capacity() * 4 + rejected.capacity() * 4 + boundary.capacity() * 4 +
           created.capacity() * 4 + edges.capacity() * sizeof(EdgeSlot) + nbr.capacity() * 4 +
           edge_matrix.capacity() * 4 + pairs.capacity() * 4 + owner.capacity() * 4 +
           pending_index.size() * 48;
  }
};

namespace {
std::array<std::uint64_t, 3> coord_key(const double* p) {
  std::array<std::uint64_t, 3> k{};
  for (int i = 0; i < 3; ++i) {
    const double x = p[i] + 0.0;  // -0.0 -> +0.0
    std::memcpy(&k[i], &x, sizeof x);
  }
  return k;
}
}  // namespace

// ---------------------------------------------------------------------------------------
// Construction, storage.

Delaunay3::Delaunay3() : scratch_(new Scratch) {}

Delaunay3::Delaunay3(std::span<const Vec3> points, std::vector<VertexId>* vertex_of,
                     const Options& options)
    : options_(options), scratch_(new Scratch) {
  try {
    insert(points, vertex_of);
  } catch (...) {  // no destructor runs for a constructor that throws
    clear_storage();
    delete scratch_;
    throw;
  }
}

Delaunay3::~Delaunay3() {
  clear_storage();
  delete scratch_;
}

void Delaunay3::clear_storage() {
  if (scratch_ != nullptr) {
    std::free(scratch_->tet_block);
    std::free(scratch_->point_block);
    std::free(scratch_->vtet_block);
    std::free(scratch_->grain_block);
    scratch_->tet_block = scratch_->point_block = scratch_->vtet_block = nullptr;
    scratch_->grain_block = nullptr;
    scratch_->tet_offset = scratch_->point_offset = scratch_->vtet_offset = 0;
    scratch_->grain_offset = 0;
  }
  tets_ = nullptr;
  points_ = nullptr;
  vertex_tet_ = nullptr;
  grain_ = nullptr;
  num_tet_slots_ = tet_capacity_ = 0;
  num_vertices_ = vertex_capacity_ = 0;
  free_head_ = kNoTet;
  num_free_ = num_alive_tets_ = num_finite_tets_ = 0;
  infinite_tet_ = kNoTet;
  num_duplicates_ = 0;
  num_removed_ = 0;
  last_vertex_ = kNoVertex;
}

void Delaunay3::copy_from(const Delaunay3& o) {
  grow_tets(o.num_tet_slots_);
  grow_vertices(o.num_vertices_);
  if (o.num_tet_slots_ > 0) std::memcpy(tets_, o.tets_, o.num_tet_slots_ * sizeof(Tet));
  if (o.num_vertices_ > 0) {
    std::memcpy(points_, o.points_, o.num_vertices_ * 3 * sizeof(double));
    std::memcpy(vertex_tet_, o.vertex_tet_, o.num_vertices_ * sizeof(TetId));
    std::memcpy(grain_, o.grain_, o.num_vertices_);
  }
  num_tet_slots_ = o.num_tet_slots_;
  free_head_ = o.free_head_;
  num_free_ = o.num_free_;
  num_alive_tets_ = o.num_alive_tets_;
  num_finite_tets_ = o.num_finite_tets_;
  num_vertices_ = o.num_vertices_;
  infinite_tet_ = o.infinite_tet_;
  num_duplicates_ = o.num_duplicates_;
  num_removed_ = o.num_removed_;
  last_vertex_ = o.last_vertex_;
  peak_used_bytes_ = o.peak_used_bytes_;
  options_ = o.options_;
  scratch_->pending_index = o.scratch_->pending_index;
  std::copy(o.scratch_->basis, o.scratch_->basis + 3, scratch_->basis);
  scratch_->basis_size = o.scratch_->basis_size;
}

Delaunay3::Delaunay3(const Delaunay3& o) : scratch_(new Scratch) { copy_from(o); }

Delaunay3& Delaunay3::operator=(const Delaunay3& o) {
  if (this != &o) {
    clear_storage();
    scratch_->pending_index.clear();
    copy_from(o);
  }
  return *this;
}

Delaunay3::Delaunay3(Delaunay3&& o) noexcept { *this = std::move(o); }

Delaunay3& Delaunay3::operator=(Delaunay3&& o) noexcept {
  if (this != &o) {
    clear_storage();
    delete scratch_;
    tets_ = o.tets_;
    num_tet_slots_ = o.num_tet_slots_;
    tet_capacity_ = o.tet_capacity_;
    free_head_ = o.free_head_;
    num_free_ = o.num_free_;
    num_alive_tets_ = o.num_alive_tets_;
    num_finite_tets_ = o.num_finite_tets_;
    points_ = o.points_;
    vertex_tet_ = o.vertex_tet_;
    grain_ = o.grain_;
    num_vertices_ = o.num_vertices_;
    vertex_capacity_ = o.vertex_capacity_;
    infinite_tet_ = o.infinite_tet_;
    num_duplicates_ = o.num_duplicates_;
    num_removed_ = o.num_removed_;
    last_vertex_ = o.last_vertex_;
    peak_used_bytes_ = o.peak_used_bytes_;
    options_ = o.options_;
    scratch_ = o.scratch_;
    o.scratch_ = new (std::nothrow) Scratch;
    o.tets_ = nullptr;
    o.points_ = nullptr;
    o.vertex_tet_ = nullptr;
    o.grain_ = nullptr;
    o.num_tet_slots_ = o.tet_capacity_ = o.num_vertices_ = o.vertex_capacity_ = 0;
    o.free_head_ = o.infinite_tet_ = kNoTet;
    o.num_free_ = o.num_alive_tets_ = o.num_finite_tets_ = o.num_duplicates_ = 0;
    o.num_removed_ = 0;
    o.last_vertex_ = kNoVertex;
  }
  return *this;
}

void Delaunay3::grow_tets(std::size_t min_capacity) {
  if (min_capacity <= tet_capacity_) return;
  if (min_capacity > kMaxTets)
    throw std::length_error("Delaunay3: more than 2^29 tetrahedra (" +
                            std::to_string(min_capacity) + ")");
  std::size_t cap = std::max<std::size_t>(min_capacity, tet_capacity_ + tet_capacity_ / 2);
  cap = std::min(std::max<std::size_t>(cap, 64), kMaxTets);
  scratch_->tet_block = grow_aligned(scratch_->tet_block, scratch_->tet_offset,
                                     num_tet_slots_ * sizeof(Tet), cap * sizeof(Tet));
  tets_ = reinterpret_cast<Tet*>(static_cast<char*>(scratch_->tet_block) + scratch_->tet_offset);
  tet_capacity_ = cap;
}

void Delaunay3::grow_vertices(std::size_t min_capacity) {
  if (min_capacity <= vertex_capacity_) return;
  if (min_capacity >= kNoVertex - 1)
    throw std::length_error("Delaunay3: too many vertices (" + std::to_string(min_capacity) + ")");
  std::size_t cap = std::max<std::size_t>(min_capacity, vertex_capacity_ + vertex_capacity_ / 2);
  cap = std::max<std::size_t>(cap, 16);
  scratch_->point_block = grow_aligned(scratch_->point_block, scratch_->point_offset,
                                       num_vertices_ * 3 * sizeof(double),
                                       cap * 3 * sizeof(double));
  points_ = reinterpret_cast<double*>(static_cast<char*>(scratch_->point_block) +
                                      scratch_->point_offset);
  scratch_->vtet_block = grow_aligned(scratch_->vtet_block, scratch_->vtet_offset,
                                      num_vertices_ * sizeof(TetId), cap * sizeof(TetId));
  vertex_tet_ = reinterpret_cast<TetId*>(static_cast<char*>(scratch_->vtet_block) +
                                         scratch_->vtet_offset);
  scratch_->grain_block =
      grow_aligned(scratch_->grain_block, scratch_->grain_offset, num_vertices_, cap);
  grain_ = reinterpret_cast<std::int8_t*>(static_cast<char*>(scratch_->grain_block) +
                                          scratch_->grain_offset);
  vertex_capacity_ = cap;
}

void Delaunay3::reserve(std::size_t num_points) {
  grow_vertices(num_points);
  // About 6.5 tets per point for uniform points, a little more near degeneracy; slack
  // beyond it is virtual memory only (untouched pages are not resident).
  grow_tets(std::min(kMaxTets, num_points * 7 + 64));
}

void Delaunay3::note_peak() {
  const std::size_t used = num_tet_slots_ * sizeof(Tet) +
                           num_vertices_ * (3 * sizeof(double) + sizeof(TetId) + 1) +
                           scratch_->bytes();
  peak_used_bytes_ = std::max(peak_used_bytes_, used);
}

Delaunay3::MemoryStats Delaunay3::memory_stats() const {
  MemoryStats s;
  s.tet_bytes = num_tet_slots_ * sizeof(Tet);
  s.vertex_bytes = num_vertices_ * (3 * sizeof(double) + sizeof(TetId) + 1);
  s.scratch_bytes = scratch_->bytes();
  s.used_bytes = s.tet_bytes + s.vertex_bytes + s.scratch_bytes;
  s.capacity_bytes = tet_capacity_ * sizeof(Tet) +
                     vertex_capacity_ * (3 * sizeof(double) + sizeof(TetId) + 1) + s.scratch_bytes;
  s.peak_used_bytes = std::max(peak_used_bytes_, s.used_bytes);
  s.tet_slots = num_tet_slots_;
  s.free_tets = num_free_;
  return s;
}

int Delaunay3::dimension() const {
  if (num_alive_tets_ > 0) return 3;
  return scratch_->basis_size - 1;
}

inline TetId Delaunay3::new_tet() {
  if (free_head_ != kNoTet) {
    const TetId t = free_head_;
    free_head_ = tets_[t].n[0];
    --num_free_;
    return t;
  }
  if (num_tet_slots_ == tet_capacity_) grow_tets(num_tet_slots_ + 1);
  return static_cast<TetId>(num_tet_slots_++);
}

inline void Delaunay3::free_tet(TetId t) {
  tets_[t].v[0] = kDeadMark;
  tets_[t].n[0] = free_head_;
  free_head_ = t;
  ++num_free_;
}

VertexId Delaunay3::add_vertex(const double* p) {
  if (num_vertices_ == vertex_capacity_) grow_vertices(num_vertices_ + 1);
  const auto v = static_cast<VertexId>(num_vertices_++);
  double* q = points_ + 3 * static_cast<std::size_t>(v);
  q[0] = p[0];
  q[1] = p[1];
  q[2] = p[2];
  vertex_tet_[v] = kNoTet;
  grain_[v] = point_grain(p);
  return v;
}

void Delaunay3::set_point(VertexId v, const double* p) {
  double* q = points_ + 3 * static_cast<std::size_t>(v);
  q[0] = p[0];
  q[1] = p[1];
  q[2] = p[2];
  grain_[v] = point_grain(p);
}

// ---------------------------------------------------------------------------------------
// The first tetrahedron and its four infinite neighbours.

bool Delaunay3::build_initial(VertexId a, VertexId b, VertexId c, VertexId d) {
  const int o = to_int(orient3d(point_data(a), point_data(b), point_data(c), point_data(d)));
  if (o == 0) return false;
  if (o < 0) std::swap(a, b);
  const TetId t0 = new_tet();
  Tet& f = tets_[t0];
  f.v[0] = a;
  f.v[1] = b;
  f.v[2] = c;
  f.v[3] = d;
  TetId inf[4];
  for (int j = 0; j < 4; ++j) {
    // The hull face opposite v_j, oriented so that v_j is on its inner side.
    VertexId w[3] = {tets_[t0].v[kFaceIdx[j][0]], tets_[t0].v[kFaceIdx[j][1]],
                     tets_[t0].v[kFaceIdx[j][2]]};
    if (orient3d_sign(point_data(w[0]), point_data(w[1]), point_data(w[2]),
                      point_data(tets_[t0].v[j]), kNoGrain) > 0)
      std::swap(w[0], w[1]);
    inf[j] = new_tet();
    Tet& g = tets_[inf[j]];
    g.v[0] = w[0];
    g.v[1] = w[1];
    g.v[2] = w[2];
    g.v[3] = kInf;
    tets_[t0].n[j] = inf[j] * 4 + 3;
    g.n[3] = t0 * 4 + static_cast<std::uint32_t>(j);
  }
  // Infinite tets meet along the faces (edge of t0, infinite vertex).
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 3; ++i) {  // face i of inf[j]: the edge without g.v[i], plus inf
      const Tet& g = tets_[inf[j]];
      const VertexId e0 = g.v[kFaceIdx[i][0]], e1 = g.v[kFaceIdx[i][1]];  // both finite
      for (int k = 0; k < 4; ++k) {
        if (k == j) continue;
        const Tet& h = tets_[inf[k]];
        for (int m = 0; m < 3; ++m) {
          const VertexId x0 = h.v[kFaceIdx[m][0]], x1 = h.v[kFaceIdx[m][1]];
          if ((x0 == e0 && x1 == e1) || (x0 == e1 && x1 == e0))
            tets_[inf[j]].n[i] = inf[k] * 4 + static_cast<std::uint32_t>(m);
        }
      }
    }
  }
  num_alive_tets_ = 5;
  num_finite_tets_ = 1;
  infinite_tet_ = inf[0];
  for (int j = 0; j < 4; ++j) vertex_tet_[tets_[t0].v[j]] = t0;
  return true;
}

// ---------------------------------------------------------------------------------------
// Point location: remembering stochastic visibility walk (Devillers, Pion & Teillaud,
// "Walking in a triangulation", 2002). On a (perturbed) Delaunay tetrahedralization the
// visibility walk cannot cycle (Edelsbrunner 1989); the step limit and exhaustive scan are
// a guard that never triggers on a valid mesh.

TetId Delaunay3::start_tet(VertexId hint) const {
  if (num_alive_tets_ == 0) return kNoTet;
  // (kNoTet and kRemovedTet are the two largest values: neither is a tet to start from.)
  if (hint < num_vertices_ && vertex_tet_[hint] < kRemovedTet) return vertex_tet_[hint];
  if (last_vertex_ < num_vertices_ && vertex_tet_[last_vertex_] < kRemovedTet)
    return vertex_tet_[last_vertex_];
  return infinite_tet_;
}

Delaunay3::Location Delaunay3::locate_from(const double* p, int pgrain, TetId t,
                                           std::uint64_t seed) const {
  Location loc;
  if (t == kNoTet) return loc;
  std::uint64_t rnd = seed | 1;
  int bits_left = 0;
  std::uint64_t bits = 0;
  int came = -1;  // face of t we entered through (p strictly on t's side of it)
  const std::size_t max_steps = 4 * num_alive_tets_ + 1000;
  for (std::size_t step = 0; step < max_steps; ++step) {
    const Tet& T = tets_[t];
    if (T.v[3] == kInf) {
      const int q = std::min(std::min<int>(grain_[T.v[0]], grain_[T.v[1]]),
                             std::min<int>(grain_[T.v[2]], pgrain));
      const int o = orient3d_sign(point_data(T.v[0]), point_data(T.v[1]), point_data(T.v[2]), p, q);
      if (o > 0) {
        loc.tet = t;
        loc.type = LocateType::outside_hull;
        return loc;
      }
      t = (T.n[3] & kMask) >> 2;
      came = -1;  // p may lie on the hull face's plane: test every face
      continue;
    }
    const double* vp[4] = {point_data(T.v[0]), point_data(T.v[1]), point_data(T.v[2]),
                           point_data(T.v[3])};
    double D[4][3];
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < 3; ++k) D[i][k] = vp[i][k] - p[k];
    const double mx = max4(std::fabs(D[0][0]), std::fabs(D[1][0]), std::fabs(D[2][0]),
                           std::fabs(D[3][0]));
    const double my = max4(std::fabs(D[0][1]), std::fabs(D[1][1]), std::fabs(D[2][1]),
                           std::fabs(D[3][1]));
    const double mz = max4(std::fabs(D[0][2]), std::fabs(D[1][2]), std::fabs(D[2][2]),
                           std::fabs(D[3][2]));
    const double lo = std::min(mx, std::min(my, mz));
    const double hi = std::max(mx, std::max(my, mz));
    const bool filter_ok = lo >= kO3Lo && hi <= kO3Hi;
    const double bound = kO3Bound * (mx * my * mz);
    int dyadic = -1;  // exact on a dyadic grid? (computed when first needed)
    if (bits_left == 0) {
      rnd ^= rnd << 13;
      rnd ^= rnd >> 7;
      rnd ^= rnd << 17;
      bits = rnd;
      bits_left = 32;
    }
    const int first = static_cast<int>(bits & 3);
    bits >>= 2;
    --bits_left;
    int zero_mask = 0;
    int next = -1;
    for (int kk = 0; kk < 4; ++kk) {
      const int j = (first + kk) & 3;
      if (j == came) continue;
      // orient3d(T with v_j := p) = (-1)^(j+1) det3 of the other rows of D.
      const int* f = kFaceIdx[j];
      double det = det3(D[f[0]], D[f[1]], D[f[2]]);
      if (j == 0 || j == 2) det = -det;
      int s = 0;
      if (filter_ok) s = det > bound ? 1 : (det < -bound ? -1 : 0);
      if (s == 0) {
        if (dyadic < 0) {
          // On a dyadic grid the filter's det3 is the determinant itself.
          const int q = std::min(std::min<int>(grain_[T.v[0]], grain_[T.v[1]]),
                                 std::min<int>(std::min<int>(grain_[T.v[2]], grain_[T.v[3]]),
                                               pgrain));
          dyadic = q != kNoGrain && mx * mx + my * my + mz * mz < kO3Dyadic * pow4(q) ? 1 : 0;
        }
        if (dyadic == 1) {
          s = sign_of(det);
        } else {
          const double* w[4] = {vp[0], vp[1], vp[2], vp[3]};
          w[j] = p;
          s = orient3d_library(w[0], w[1], w[2], w[3]);
        }
      }
      if (s < 0) {
        next = j;
        break;
      }
      if (s == 0) zero_mask |= 1 << j;
    }
    if (next >= 0) {
      const std::uint32_t r = T.n[next] & kMask;
      t = r >> 2;
      came = static_cast<int>(r & 3);
      continue;
    }
    loc.tet = t;
    const int zeros = __builtin_popcount(static_cast<unsigned>(zero_mask));
    if (zeros == 0) {
      loc.type = LocateType::in_tet;
    } else if (zeros == 1) {
      loc.type = LocateType::on_face;
      loc.i = static_cast<std::uint8_t>(__builtin_ctz(static_cast<unsigned>(zero_mask)));
    } else if (zeros == 2) {
      loc.type = LocateType::on_edge;  // the edge's endpoints are the two nonzero faces
      const int nz = ~zero_mask & 15;
      loc.i = static_cast<std::uint8_t>(__builtin_ctz(static_cast<unsigned>(nz)));
      loc.j = static_cast<std::uint8_t>(31 - __builtin_clz(static_cast<unsigned>(nz)));
    } else {
      loc.type = LocateType::on_vertex;
      loc.i = static_cast<std::uint8_t>(__builtin_ctz(static_cast<unsigned>(~zero_mask & 15)));
    }
    return loc;
  }
  // Guard (never reached on a valid mesh): exhaustive search, exact predicates.
  for (TetId u = 0; u < num_tet_slots_; ++u) {
    if (!is_alive(u)) continue;
    const Tet& T = tets_[u];
    if (T.v[3] == kInf) continue;
    int zero_mask = 0;
    bool inside = true;
    for (int j = 0; j < 4 && inside; ++j) {
      const double* w[4] = {point_data(T.v[0]), point_data(T.v[1]), point_data(T.v[2]),
                            point_data(T.v[3])};
      w[j] = p;
      const int s = to_int(orient3d(w[0], w[1], w[2], w[3]));
      if (s < 0) inside = false;
      if (s == 0) zero_mask |= 1 << j;
    }
    if (!inside) continue;
    // Re-run the classification from this tet (no steps needed).
    return locate_from(p, pgrain, u, seed);
  }
  for (TetId u = 0; u < num_tet_slots_; ++u) {
    if (!is_alive(u) || !is_infinite(u)) continue;
    const Tet& T = tets_[u];
    if (orient3d(point_data(T.v[0]), point_data(T.v[1]), point_data(T.v[2]), p) ==
        Sign::positive) {
      loc.tet = u;
      loc.type = LocateType::outside_hull;
      return loc;
    }
  }
  return loc;
}

Delaunay3::Location Delaunay3::locate(const Vec3& p, VertexId hint) const {
  const double q[3] = {p[0], p[1], p[2]};
  return locate_from(q, point_grain(q), start_tet(hint), seed_of(q));
}

// ---------------------------------------------------------------------------------------
// Conflict test shared by insert() and conflict_region(): a finite tet is in conflict if p
// is strictly inside its perturbed circumsphere; an infinite tet (hull face abc) if p is
// strictly outside abc's plane, or on it and inside the perturbed circumcircle of abc in
// that plane, which is the perturbed insphere of the finite tet across abc (the lifting
// perturbation of p's coplanar configuration does not depend on that tet's 4th vertex).

namespace {
inline const double* pt(const double* pts, VertexId v) {
  return pts + 3 * static_cast<std::size_t>(v);
}

// Least grain of a finite tet's vertices and a point.
inline int tet_grain(const std::int8_t* grains, const Tet& T, int pgrain) {
  return std::min(std::min<int>(grains[T.v[0]], grains[T.v[1]]),
                  std::min<int>(std::min<int>(grains[T.v[2]], grains[T.v[3]]), pgrain));
}

[[gnu::noinline]] bool infinite_conflict(const Tet* tets, const double* pts,
                                         const std::int8_t* grains, const Tet& T,
                                         const double* p, int pgrain) {
  const int q = std::min(std::min<int>(grains[T.v[0]], grains[T.v[1]]),
                         std::min<int>(grains[T.v[2]], pgrain));
  const int o = orient3d_sign(pt(pts, T.v[0]), pt(pts, T.v[1]), pt(pts, T.v[2]), p, q);
  if (o != 0) return o > 0;
  const Tet& U = tets[(T.n[3] & kMask) >> 2];
  return in_sphere(pt(pts, U.v[0]), pt(pts, U.v[1]), pt(pts, U.v[2]), pt(pts, U.v[3]), p,
                   [&] { return tet_grain(grains, U, pgrain); });
}

[[gnu::always_inline]] inline bool tet_conflict(const Tet* tets, const double* pts,
                                                const std::int8_t* grains, TetId t,
                                                const double* p, int pgrain) {
  const Tet& T = tets[t];
  if (T.v[3] == kInf) [[unlikely]]
    return infinite_conflict(tets, pts, grains, T, p, pgrain);
  return in_sphere(pt(pts, T.v[0]), pt(pts, T.v[1]), pt(pts, T.v[2]), pt(pts, T.v[3]), p,
                   [&] { return tet_grain(grains, T, pgrain); });
}
}  // namespace

// ---------------------------------------------------------------------------------------
// Insertion.

namespace {
// Faces through the new vertex. In a tet with the new vertex at index j, kThrough[j] are
// the three faces containing it, and kEdge[j][i] = {x, y} says that face i is the
// triangle (new vertex, v_x, v_y) in the tet's outward cyclic order (the cyclic orders of
// the faces of a positive tet are f0 = 132, f1 = 023, f2 = 031, f3 = 012). A neighbouring
// tet sees the same triangle in the opposite order: its oriented edge is y -> x.
constexpr std::uint8_t kThrough[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
constexpr std::uint8_t kEdge[4][4][2] = {
    {{0, 0}, {2, 3}, {3, 1}, {1, 2}},
    {{3, 2}, {0, 0}, {0, 3}, {2, 0}},
    {{1, 3}, {3, 0}, {0, 0}, {0, 1}},
    {{2, 1}, {0, 2}, {1, 0}, {0, 0}},
};
constexpr std::uint32_t kLocalBit = 0x80000000u;  // vertex_tet_ holds a local id
constexpr std::uint32_t kLocalStride = 64;        // local ids 0..63; 0 = infinite vertex
}  // namespace

// Bowyer-Watson step: p = point of vertex v, t0 a tet in conflict with p.
void Delaunay3::insert_existing_vertex(VertexId v, TetId t0, std::vector<VertexId>* neighbors,
                                       std::span<const TetId> known) {
  Scratch& s = *scratch_;
  const double* p = point_data(v);
  Tet* tets = tets_;
  const double* const pts = points_;
  const std::int8_t* const grains = grain_;
  const int pgrain = grain_[v];

  // 1. The cavity: breadth-first over tets in conflict (marked in the top bit of n[0]);
  //    tested tets not in conflict are marked in the top bit of n[1]. The buffers grow
  //    on demand (by whole multiples, rarely: cavities have about 20 tets).
  if (s.cavity.size() < 256) s.cavity.resize(256);
  if (s.rejected.size() < 256) s.rejected.resize(256);
  if (s.boundary.size() < 256) s.boundary.resize(256);
  TetId* cav = s.cavity.data();
  TetId* rej = s.rejected.data();
  std::uint32_t* bnd = s.boundary.data();
  std::size_t cap_cav = s.cavity.size(), cap_rej = s.rejected.size(), cap_bnd = s.boundary.size();
  std::size_t ncav = 1, nrej = 0, nb = 0;
  std::size_t finite_old = 0;
  if (!known.empty()) {
    // The caller's conflict region of v's point on this unchanged mesh: exactly the tets
    // the search below would find. Only the boundary faces are left to list.
    while (cap_cav < known.size()) {
      s.cavity.resize(cap_cav *= 2);
      cav = s.cavity.data();
    }
    ncav = known.size();
    for (std::size_t i = 0; i < ncav; ++i) {
      cav[i] = known[i];
      tets[known[i]].n[0] |= kMark;
      finite_old += tets[known[i]].v[3] != kInf ? 1 : 0;
    }
    for (std::size_t i = 0; i < ncav; ++i) {
      if (nb + 4 > cap_bnd) [[unlikely]] {
        s.boundary.resize(cap_bnd *= 2);
        bnd = s.boundary.data();
      }
      const TetId c = cav[i];
      for (std::uint32_t j = 0; j < 4; ++j)
        if (!(tets[(tets[c].n[j] & kMask) >> 2].n[0] & kMark)) bnd[nb++] = c * 4 + j;
    }
  } else {
  finite_old = tets[t0].v[3] != kInf ? 1 : 0;
  tets[t0].n[0] |= kMark;
  cav[0] = t0;
  for (std::size_t i = 0; i < ncav; ++i) {
    const TetId c = cav[i];
    // Room for this tet's 4 neighbours in every buffer.
    if (ncav + 4 > cap_cav) [[unlikely]] {
      s.cavity.resize(cap_cav *= 2);
      cav = s.cavity.data();
    }
    if (nrej + 4 > cap_rej) [[unlikely]] {
      s.rejected.resize(cap_rej *= 2);
      rej = s.rejected.data();
    }
    if (nb + 4 > cap_bnd) [[unlikely]] {
      s.boundary.resize(cap_bnd *= 2);
      bnd = s.boundary.data();
    }
    for (std::uint32_t j = 0; j < 4; ++j) {
      const TetId u = (tets[c].n[j] & kMask) >> 2;
      Tet& U = tets[u];
      if (U.n[0] & kMark) continue;
      if (U.n[1] & kMark) {
        bnd[nb++] = c * 4 + j;
        continue;
      }
      if (tet_conflict(tets, pts, grains, u, p, pgrain)) {
        U.n[0] |= kMark;
        cav[ncav++] = u;
        for (int k = 0; k < 4; ++k) __builtin_prefetch(tets + ((U.n[k] & kMask) >> 2));
        finite_old += U.v[3] != kInf ? 1 : 0;
      } else {
        U.n[1] |= kMark;
        rej[nrej++] = u;
        bnd[nb++] = c * 4 + j;
      }
    }
  }
  }
  for (std::size_t i = 0; i < nrej; ++i) tets[rej[i]].n[1] &= kMask;
  const std::uint32_t* const boundary = bnd;
  const TetId* const cavity = cav;

  // 2. One new tet per boundary face (c, j): c's vertices with v_j := v, glued to the
  //    outer tet across that face. (New tets never reuse the cavity's slots, which are
  //    freed at the end, so the cavity stays readable.)
  if (nb > num_free_ && num_tet_slots_ + (nb - num_free_) > tet_capacity_)
    grow_tets(num_tet_slots_ + (nb - num_free_));
  tets = tets_;  // grow_tets may have moved the array
  if (s.created.size() < nb) s.created.resize(std::max<std::size_t>(nb, 256));
  TetId* const created = s.created.data();
  std::size_t finite_new = 0;
  for (std::size_t b = 0; b < nb; ++b) {
    const TetId c = boundary[b] >> 2;
    const std::uint32_t j = boundary[b] & 3;
    const TetId nt = new_tet();
    Tet& N = tets[nt];
    const Tet& C = tets[c];
    N.v[0] = C.v[0];
    N.v[1] = C.v[1];
    N.v[2] = C.v[2];
    N.v[3] = C.v[3];
    N.v[j] = v;
    const std::uint32_t outer = C.n[j] & kMask;
    N.n[j] = outer;
    tets[outer >> 2].n[outer & 3] = nt * 4 + j;
    created[b] = nt;
    finite_new += N.v[3] != kInf ? 1 : 0;
  }

  // 3. Glue the new tets to each other along the faces through v. The boundary of the
  //    cavity is a triangulated sphere with nb = 2 V - 4 triangles; each of its edges x -> y
  //    is seen by two new tets in opposite orders.
  std::vector<VertexId>& locals = s.nbr;
  locals.clear();
  const std::size_t num_boundary_vertices = nb / 2 + 2;
  if (num_boundary_vertices < kLocalStride) {
    // Small cavity (always, but for heavy degeneracy): local ids of the boundary vertices
    // live in vertex_tet_ (overwritten in step 4 anyway), edges in a 64 x 64 table.
    if (s.edge_matrix.size() < kLocalStride * kLocalStride)
      s.edge_matrix.assign(kLocalStride * kLocalStride, 0);
    std::uint32_t* const table = s.edge_matrix.data();
    std::uint32_t* const vt = vertex_tet_;
    s.pairs.resize(3 * nb);
    std::uint32_t* const pairs = s.pairs.data();
    s.owner.resize(kLocalStride);
    TetId* const owner = s.owner.data();
    auto local = [&](VertexId w, TetId nt) -> std::uint32_t {
      if (w == kInf) return 0;
      const std::uint32_t x = vt[w];
      if (x & kLocalBit) return x & ~kLocalBit;
      const auto id = static_cast<std::uint32_t>(locals.size() + 1);
      locals.push_back(w);
      owner[id] = nt;
      vt[w] = kLocalBit | id;
      return id;
    };
    for (std::size_t b = 0; b < nb; ++b) {
      const TetId nt = created[b];
      const std::uint32_t j = boundary[b] & 3;
      const Tet& N = tets[nt];
      std::uint32_t l[4];
      l[j] = 0;
      for (std::uint32_t k = 0; k < 4; ++k)
        if (k != j) l[k] = local(N.v[k], nt);
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t i = kThrough[j][k];
        const std::uint32_t lx = l[kEdge[j][i][0]];
        const std::uint32_t ly = l[kEdge[j][i][1]];
        table[lx * kLocalStride + ly] = nt * 4 + i;
        pairs[3 * b + k] = ly * kLocalStride + lx;
      }
    }
    for (std::size_t b = 0; b < nb; ++b) {
      Tet& N = tets[created[b]];
      const std::uint32_t j = boundary[b] & 3;
      for (int k = 0; k < 3; ++k) N.n[kThrough[j][k]] = table[pairs[3 * b + k]];
    }
    // 4. Incident tets of the boundary vertices.
    for (std::size_t l = 0; l < locals.size(); ++l) vt[locals[l]] = owner[l + 1];
  } else {
    // Large cavity: match the edges in an open-addressing hash table.
    std::size_t tsize = 64;
    while (tsize < 3 * nb) tsize *= 2;
    if (s.edges.size() < tsize) {
      s.edges.assign(tsize, Scratch::EdgeSlot{0, 0, 0});
      s.edge_stamp = 0;
    }
    if (++s.edge_stamp == 0) {
      for (auto& e : s.edges) e.stamp = 0;
      s.edge_stamp = 1;
    }
    const std::uint32_t stamp = s.edge_stamp;
    const std::size_t hmask = tsize - 1;
    Scratch::EdgeSlot* const edges = s.edges.data();
    for (std::size_t b = 0; b < nb; ++b) {
      const TetId nt = created[b];
      const std::uint32_t j = boundary[b] & 3;
      Tet& N = tets[nt];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t i = kThrough[j][k];
        VertexId e0 = N.v[kEdge[j][i][0]], e1 = N.v[kEdge[j][i][1]];
        if (e0 > e1) std::swap(e0, e1);
        const std::uint64_t key = (static_cast<std::uint64_t>(e0) << 32) | e1;
        std::size_t h = static_cast<std::size_t>(mix64(key)) & hmask;
        for (;;) {
          Scratch::EdgeSlot& e = edges[h];
          if (e.stamp != stamp) {
            e.key = key;
            e.ref = nt * 4 + i;
            e.stamp = stamp;
            break;
          }
          if (e.key == key) {
            N.n[i] = e.ref;
            tets[e.ref >> 2].n[e.ref & 3] = nt * 4 + i;
            break;
          }
          h = (h + 1) & hmask;
        }
      }
    }
    // 4. Incident tets of the boundary vertices.
    for (std::size_t b = 0; b < nb; ++b) {
      const TetId nt = created[b];
      const Tet& N = tets[nt];
      for (int k = 0; k < 4; ++k)
        if (N.v[k] != kInf && N.v[k] != v) {
          if (neighbors != nullptr && vertex_tet_[N.v[k]] != nt) locals.push_back(N.v[k]);
          vertex_tet_[N.v[k]] = nt;
        }
    }
    if (neighbors != nullptr) {
      std::sort(locals.begin(), locals.end());
      locals.erase(std::unique(locals.begin(), locals.end()), locals.end());
    }
  }
  vertex_tet_[v] = created[0];
  if (tets[infinite_tet_].n[0] & kMark) {  // infinite_tet_ is in the cavity
    for (std::size_t b = 0; b < nb; ++b)
      if (tets[created[b]].v[3] == kInf) {
        infinite_tet_ = created[b];
        break;
      }
  }
  if (neighbors != nullptr) {
    neighbors->assign(locals.begin(), locals.end());
    std::sort(neighbors->begin(), neighbors->end());
  }
  for (std::size_t i = 0; i < ncav; ++i) free_tet(cavity[i]);
  num_alive_tets_ += nb - ncav;
  num_finite_tets_ += finite_new - finite_old;
}

Delaunay3::InsertResult Delaunay3::insert(const Vec3& p, const ConflictRegion& region,
                                          std::vector<VertexId>* neighbors) {
  if (num_alive_tets_ == 0 || region.duplicate_of != kNoVertex || region.tets.empty())
    return insert(p, kNoVertex, neighbors);
  const double q[3] = {p[0], p[1], p[2]};
  if (!(std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2])))
    return insert(p, kNoVertex, neighbors);  // throws
  if (neighbors != nullptr) neighbors->clear();
  const VertexId v = add_vertex(q);
  insert_existing_vertex(v, region.tets.front(), neighbors, region.tets);
  last_vertex_ = v;
  return InsertResult{v, true};
}

Delaunay3::InsertResult Delaunay3::insert_point(const double* p, TetId start,
                                                std::vector<VertexId>* neighbors) {
  if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2])))
    throw std::invalid_argument("Delaunay3::insert: non-finite coordinate (" +
                                std::to_string(p[0]) + ", " + std::to_string(p[1]) + ", " +
                                std::to_string(p[2]) + ")");
  if (neighbors != nullptr) neighbors->clear();
  if (num_alive_tets_ == 0) return insert_pending(p, neighbors);
  const Location loc = locate_from(p, point_grain(p), start, scratch_->walk_state);
  scratch_->walk_state = mix64(scratch_->walk_state);
  if (loc.type == LocateType::on_vertex) {
    ++num_duplicates_;
    return InsertResult{tets_[loc.tet].v[loc.i], false};
  }
  const VertexId v = add_vertex(p);
  insert_existing_vertex(v, loc.tet, neighbors);
  last_vertex_ = v;
  return InsertResult{v, true};
}

// Fewer than 4 affinely independent vertices so far: store p; build the mesh as soon as it
// completes an affine basis.
Delaunay3::InsertResult Delaunay3::insert_pending(const double* p,
                                                  std::vector<VertexId>* neighbors) {
  Scratch& s = *scratch_;
  const auto key = coord_key(p);
  if (auto it = s.pending_index.find(key); it != s.pending_index.end()) {
    ++num_duplicates_;
    return InsertResult{it->second, false};
  }
  const VertexId v = add_vertex(p);
  last_vertex_ = v;
  s.pending_index.emplace(key, v);
  if (!extends_basis(p)) return InsertResult{v, true};
  if (s.basis_size < 3) {
    s.basis[s.basis_size++] = v;
    return InsertResult{v, true};
  }
  build_from_pending(v);
  if (neighbors != nullptr) this->neighbors(v, *neighbors);
  return InsertResult{v, true};
}

// Is p affinely independent of the basis vertices found so far (fewer than 4)?
bool Delaunay3::extends_basis(const double* p) const {
  const Scratch& s = *scratch_;
  switch (s.basis_size) {
    case 0:
    case 1:
      return true;  // distinct from the first vertex
    case 2: {
      const double* a = point_data(s.basis[0]);
      const double* b = point_data(s.basis[1]);
      // Not collinear with a, b: some coordinate projection is not collinear.
      const double pa[3][2] = {{a[0], a[1]}, {a[1], a[2]}, {a[2], a[0]}};
      const double pb[3][2] = {{b[0], b[1]}, {b[1], b[2]}, {b[2], b[0]}};
      const double pp[3][2] = {{p[0], p[1]}, {p[1], p[2]}, {p[2], p[0]}};
      for (int k = 0; k < 3; ++k)
        if (orient2d(pa[k], pb[k], pp[k]) != Sign::zero) return true;
      return false;
    }
    default:
      return orient3d(point_data(s.basis[0]), point_data(s.basis[1]), point_data(s.basis[2]),
                      p) != Sign::zero;
  }
}

// v completes the affine basis: build the first tet, then insert every other stored vertex.
void Delaunay3::build_from_pending(VertexId v) {
  Scratch& s = *scratch_;
  build_initial(s.basis[0], s.basis[1], s.basis[2], v);
  s.basis_size = 4;
  for (VertexId w = 0; w < num_vertices_; ++w) {
    if (vertex_tet_[w] != kNoTet) continue;  // a tet's vertex, or removed
    const Location loc = locate_from(point_data(w), grain_[w], infinite_tet_, s.walk_state);
    insert_existing_vertex(w, loc.tet, nullptr);
  }
  s.pending_index.clear();
  s.pending_index.rehash(0);
}

// Removal and motion (delaunay3_remove.cpp): drops every tet and stores the alive vertices
// again, in id order, as insert() does while there are no tets; the mesh is built as soon
// as they span 3 dimensions. The result is the same as a fresh Delaunay3 of those points.
void Delaunay3::restart_pending() {
  Scratch& s = *scratch_;
  num_tet_slots_ = 0;
  free_head_ = kNoTet;
  num_free_ = num_alive_tets_ = num_finite_tets_ = 0;
  infinite_tet_ = kNoTet;
  s.pending_index.clear();
  s.basis_size = 0;
  last_vertex_ = kNoVertex;
  for (VertexId w = 0; w < num_vertices_; ++w)
    if (vertex_tet_[w] != kRemovedTet) vertex_tet_[w] = kNoTet;
  for (VertexId w = 0; w < num_vertices_; ++w) {
    if (vertex_tet_[w] == kRemovedTet) continue;
    last_vertex_ = w;
    s.pending_index.emplace(coord_key(point_data(w)), w);
    if (!extends_basis(point_data(w))) continue;
    if (s.basis_size < 3) {
      s.basis[s.basis_size++] = w;
      continue;
    }
    build_from_pending(w);
    break;
  }
}

Delaunay3::InsertResult Delaunay3::insert(const Vec3& p, VertexId hint,
                                          std::vector<VertexId>* neighbors) {
  const double q[3] = {p[0], p[1], p[2]};
  const InsertResult r = insert_point(q, start_tet(hint), neighbors);
  note_peak();
  return r;
}

// ---------------------------------------------------------------------------------------
// Parallel insertion of one BRIO round.
//
// The round's points, already deduplicated and given their vertex ids in BRIO order (so
// ids do not depend on the thread count), are split into `threads` contiguous pieces of
// the Hilbert order; each thread inserts its piece. A thread locks every tet it reads (a
// byte per tet slot, compare-and-swap from 0 to its id), along its walk and its cavity
// search and the outer tets it will glue to; if a lock is held by another thread it
// undoes its marks, releases its locks and defers the point, which is inserted
// sequentially after the round. No tet is modified before all of an insertion's locks
// are held, and a tet is only reachable through its neighbours, which are locked too, so
// every insertion sees and leaves a consistent tetrahedralization. New tets come from a
// private free list or from chunks of slots reserved with one atomic counter. Every
// insertion is exact, so the result is the unique perturbed Delaunay tetrahedralization.

struct Delaunay3Access {
  using Location = Delaunay3::Location;
  using LocateType = Delaunay3::LocateType;
  static constexpr std::size_t kChunk = 4096;

  struct Shared {
    Delaunay3& d;
    std::atomic<std::uint8_t>* locks;
    std::atomic<std::size_t> next_slot;
    std::size_t capacity;
  };

  struct Worker {
    Shared* sh;
    std::uint8_t id;
    std::vector<TetId> locked, cav, rej, created;
    std::vector<std::uint32_t> bnd;
    std::vector<Delaunay3::Scratch::EdgeSlot> edges;
    std::uint32_t stamp = 0;
    TetId free_head = Delaunay3::kNoTet;
    std::size_t nfree = 0;
    std::size_t chunk_next = 0, chunk_end = 0;
    std::vector<std::pair<std::size_t, std::size_t>> unused;  // failed chunk grabs
    std::ptrdiff_t alive_delta = 0, finite_delta = 0;
    TetId last_tet = Delaunay3::kNoTet;
    TetId some_infinite = Delaunay3::kNoTet;
    std::vector<VertexId> deferred;

    bool lock(TetId t) {
      std::atomic<std::uint8_t>& l = sh->locks[t];
      if (l.load(std::memory_order_relaxed) == id) return true;
      std::uint8_t expected = 0;
      if (!l.compare_exchange_strong(expected, id, std::memory_order_acquire,
                                     std::memory_order_relaxed))
        return false;
      locked.push_back(t);
      return true;
    }
    void release() {
      for (TetId t : locked) sh->locks[t].store(0, std::memory_order_release);
      locked.clear();
    }
    bool fail(Tet* tets, std::size_t ncav, std::size_t nrej) {
      for (std::size_t i = 0; i < ncav; ++i) tets[cav[i]].n[0] &= kMask;
      for (std::size_t i = 0; i < nrej; ++i) tets[rej[i]].n[1] &= kMask;
      release();
      return false;
    }
    // Slots for n new tets, so that no insertion runs out of them half-way.
    bool reserve_slots(std::size_t n) {
      if (nfree + (chunk_end - chunk_next) >= n) return true;
      const std::size_t want = std::max(kChunk, n);
      const std::size_t s = sh->next_slot.fetch_add(want, std::memory_order_relaxed);
      if (s + want > sh->capacity) {
        unused.emplace_back(s, want);
        return false;
      }
      if (chunk_next < chunk_end) unused.emplace_back(chunk_next, chunk_end - chunk_next);
      chunk_next = s;
      chunk_end = s + want;
      return true;
    }
  };

  // Inserts vertex v (already stored) or returns false having changed nothing.
  static bool insert_locked(Worker& w, VertexId v) {
    Delaunay3& d = w.sh->d;
    Tet* const tets = d.tets_;
    const double* const pts = d.points_;
    const std::int8_t* const grains = d.grain_;
    const double* p = pt(pts, v);
    const int pgrain = grains[v];
    TetId t = w.last_tet;
    if (t == Delaunay3::kNoTet || !w.lock(t) || tets[t].v[0] == Delaunay3::kDeadMark) {
      // The last tet was destroyed by another thread: start from the incident tet of the
      // piece's previous vertex instead (any live tet will do).
      w.release();
      t = v > 0 ? std::atomic_ref<TetId>(d.vertex_tet_[v - 1]).load(std::memory_order_relaxed)
                : Delaunay3::kNoTet;
      if (t == Delaunay3::kNoTet || t >= w.sh->capacity || !w.lock(t) ||
          tets[t].v[0] == Delaunay3::kDeadMark)
        return w.fail(tets, 0, 0);
    }
    // Walk (as locate_from, locking each tet before reading it).
    int came = -1;
    std::uint64_t rnd = 0x9E3779B97F4A7C15ULL ^ (static_cast<std::uint64_t>(v) << 20);
    for (int step = 0;; ++step) {
      if (step > 4096) return w.fail(tets, 0, 0);
      const Tet& T = tets[t];
      int next = -1;
      if (T.v[3] == kInf) {
        const int q = std::min(std::min<int>(grains[T.v[0]], grains[T.v[1]]),
                               std::min<int>(grains[T.v[2]], pgrain));
        if (orient3d_sign(pt(pts, T.v[0]), pt(pts, T.v[1]), pt(pts, T.v[2]), p, q) > 0) break;
        next = 3;
      } else {
        const double* vp[4] = {pt(pts, T.v[0]), pt(pts, T.v[1]), pt(pts, T.v[2]),
                               pt(pts, T.v[3])};
        double D[4][3];
        for (int i = 0; i < 4; ++i)
          for (int k = 0; k < 3; ++k) D[i][k] = vp[i][k] - p[k];
        const double mx = max4(std::fabs(D[0][0]), std::fabs(D[1][0]), std::fabs(D[2][0]),
                               std::fabs(D[3][0]));
        const double my = max4(std::fabs(D[0][1]), std::fabs(D[1][1]), std::fabs(D[2][1]),
                               std::fabs(D[3][1]));
        const double mz = max4(std::fabs(D[0][2]), std::fabs(D[1][2]), std::fabs(D[2][2]),
                               std::fabs(D[3][2]));
        const double lo = std::min(mx, std::min(my, mz));
        const double hi = std::max(mx, std::max(my, mz));
        const bool filter_ok = lo >= kO3Lo && hi <= kO3Hi;
        const double bound = kO3Bound * (mx * my * mz);
        rnd ^= rnd << 13;
        rnd ^= rnd >> 7;
        rnd ^= rnd << 17;
        const int first = static_cast<int>((rnd >> 20) & 3);
        int zeros = 0;
        for (int kk = 0; kk < 4; ++kk) {
          const int j = (first + kk) & 3;
          if (j == came) continue;
          const int* f = kFaceIdx[j];
          double det = det3(D[f[0]], D[f[1]], D[f[2]]);
          if (j == 0 || j == 2) det = -det;
          int sg = 0;
          if (filter_ok) sg = det > bound ? 1 : (det < -bound ? -1 : 0);
          if (sg == 0) {
            const double* wv[4] = {vp[0], vp[1], vp[2], vp[3]};
            wv[j] = p;
            sg = orient3d_sign(wv[0], wv[1], wv[2], wv[3], tet_grain(grains, T, pgrain));
          }
          if (sg < 0) {
            next = j;
            break;
          }
          if (sg == 0) ++zeros;
        }
        if (next < 0 && zeros == 3) return w.fail(tets, 0, 0);  // duplicate: not here
        if (next < 0) break;
      }
      const std::uint32_t r = T.n[next] & kMask;
      if (!w.lock(r >> 2)) return w.fail(tets, 0, 0);
      came = T.v[3] == kInf ? -1 : static_cast<int>(r & 3);
      t = r >> 2;
    }
    // Cavity, locking every tet tested and, for infinite ones, the finite tet behind.
    std::size_t ncav = 1, nrej = 0, nb = 0;
    if (w.cav.size() < 64) w.cav.resize(64);
    if (w.rej.size() < 64) w.rej.resize(64);
    if (w.bnd.size() < 64) w.bnd.resize(64);
    std::ptrdiff_t finite_old = tets[t].v[3] != kInf ? 1 : 0;
    tets[t].n[0] |= kMark;
    w.cav[0] = t;
    for (std::size_t i = 0; i < ncav; ++i) {
      const TetId c = w.cav[i];
      if (ncav + 4 > w.cav.size()) w.cav.resize(2 * w.cav.size());
      if (nrej + 4 > w.rej.size()) w.rej.resize(2 * w.rej.size());
      if (nb + 4 > w.bnd.size()) w.bnd.resize(2 * w.bnd.size());
      for (std::uint32_t j = 0; j < 4; ++j) {
        const TetId u = (tets[c].n[j] & kMask) >> 2;
        if (!w.lock(u)) return w.fail(tets, ncav, nrej);
        Tet& U = tets[u];
        if (U.n[0] & kMark) continue;
        if (U.n[1] & kMark) {
          w.bnd[nb++] = c * 4 + j;
          continue;
        }
        if (U.v[3] == kInf && !w.lock((U.n[3] & kMask) >> 2)) return w.fail(tets, ncav, nrej);
        if (tet_conflict(tets, pts, grains, u, p, pgrain)) {
          U.n[0] |= kMark;
          w.cav[ncav++] = u;
          finite_old += U.v[3] != kInf ? 1 : 0;
          for (int k = 0; k < 4; ++k) {
            const TetId x = (U.n[k] & kMask) >> 2;
            __builtin_prefetch(tets + x);
            __builtin_prefetch(w.sh->locks + x);
          }
        } else {
          U.n[1] |= kMark;
          w.rej[nrej++] = u;
          w.bnd[nb++] = c * 4 + j;
        }
      }
    }
    if (!w.reserve_slots(nb)) return w.fail(tets, ncav, nrej);
    // Take and lock the new tets' slots before changing anything: a dead slot can still be
    // some other thread's stale walk start (it then locks it, sees it dead and gives up).
    if (w.created.size() < nb) w.created.resize(2 * nb);
    for (std::size_t b = 0; b < nb; ++b) {
      TetId nt;
      if (w.free_head != Delaunay3::kNoTet) {
        nt = w.free_head;
        w.free_head = tets[nt].n[0];
        --w.nfree;
      } else {
        nt = static_cast<TetId>(w.chunk_next++);
        tets[nt].v[0] = Delaunay3::kDeadMark;
      }
      w.created[b] = nt;
      if (!w.lock(nt)) {
        for (std::size_t k = 0; k <= b; ++k) {  // back to the free list, still dead
          tets[w.created[k]].n[0] = w.free_head;
          w.free_head = w.created[k];
          ++w.nfree;
        }
        return w.fail(tets, ncav, nrej);
      }
    }
    for (std::size_t i = 0; i < nrej; ++i) tets[w.rej[i]].n[1] &= kMask;
    // Fill and glue (edge hash, as the sequential path for large cavities).
    std::size_t tsize = 64;
    while (tsize < 3 * nb) tsize *= 2;
    if (w.edges.size() < tsize) {
      w.edges.assign(tsize, Delaunay3::Scratch::EdgeSlot{0, 0, 0});
      w.stamp = 0;
    }
    if (++w.stamp == 0) {
      for (auto& e : w.edges) e.stamp = 0;
      w.stamp = 1;
    }
    const std::size_t hmask = tsize - 1;
    std::ptrdiff_t finite_new = 0;
    for (std::size_t b = 0; b < nb; ++b) {
      const TetId c = w.bnd[b] >> 2;
      const std::uint32_t j = w.bnd[b] & 3;
      const TetId nt = w.created[b];
      Tet& N = tets[nt];
      const Tet& C = tets[c];
      for (int k = 0; k < 4; ++k) N.v[k] = C.v[k];
      N.v[j] = v;
      const std::uint32_t outer = C.n[j] & kMask;
      N.n[j] = outer;
      tets[outer >> 2].n[outer & 3] = nt * 4 + j;
      if (N.v[3] != kInf)
        ++finite_new;
      else
        w.some_infinite = nt;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t i = kThrough[j][k];
        VertexId e0 = N.v[kEdge[j][i][0]], e1 = N.v[kEdge[j][i][1]];
        if (e0 > e1) std::swap(e0, e1);
        const std::uint64_t key = (static_cast<std::uint64_t>(e0) << 32) | e1;
        std::size_t h = static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ULL) >> 32) & hmask;
        for (;;) {
          auto& e = w.edges[h];
          if (e.stamp != w.stamp) {
            e.key = key;
            e.ref = nt * 4 + i;
            e.stamp = w.stamp;
            break;
          }
          if (e.key == key) {
            N.n[i] = e.ref;
            tets[e.ref >> 2].n[e.ref & 3] = nt * 4 + i;
            break;
          }
          h = (h + 1) & hmask;
        }
      }
    }
    for (std::size_t b = 0; b < nb; ++b) {
      const Tet& N = tets[w.created[b]];
      for (int k = 0; k < 4; ++k)
        if (N.v[k] != kInf)
          std::atomic_ref<TetId>(d.vertex_tet_[N.v[k]])
              .store(w.created[b], std::memory_order_relaxed);
    }
    for (std::size_t i = 0; i < ncav; ++i) {  // to the private free list
      const TetId c = w.cav[i];
      tets[c].v[0] = Delaunay3::kDeadMark;
      tets[c].n[0] = w.free_head;
      w.free_head = c;
      ++w.nfree;
    }
    w.alive_delta += static_cast<std::ptrdiff_t>(nb) - static_cast<std::ptrdiff_t>(ncav);
    w.finite_delta += finite_new - finite_old;
    w.last_tet = w.created[0];
    w.release();
    return true;
  }

  static void insert_round_parallel(Delaunay3& d, std::span<const Vec3> points,
                                    std::span<const std::uint32_t> order,
                                    std::vector<VertexId>* vertex_of, unsigned threads,
                                    bool check_existing) {
    // 1. Duplicates: equal points are consecutive in the round; points equal to vertices
    //    inserted before this batch are found by a (read-only, parallel) locate.
    std::vector<VertexId> dup(order.size(), Delaunay3::kNoVertex);
    if (check_existing) {
      tbb::task_arena arena(std::min(static_cast<int>(threads), tbb::info::default_concurrency()));
      arena.execute([&] {
        tbb::parallel_for(std::size_t{0}, order.size(), [&](std::size_t k) {
          const Location loc = d.locate(points[order[k]]);
          if (loc.type == LocateType::on_vertex) dup[k] = d.tets_[loc.tet].v[loc.i];
        });
      });
    }
    // 2. Vertex ids in BRIO order.
    const auto first = static_cast<VertexId>(d.num_vertices_);
    for (std::size_t k = 0; k < order.size(); ++k) {
      const std::uint32_t idx = order[k];
      if (dup[k] == Delaunay3::kNoVertex && k > 0 && points[idx] == points[order[k - 1]])
        dup[k] = dup[k - 1];  // the vertex of the equal predecessor
      if (dup[k] != Delaunay3::kNoVertex) {
        ++d.num_duplicates_;
        if (vertex_of != nullptr) (*vertex_of)[idx] = dup[k];
        continue;
      }
      const double q[3] = {points[idx][0], points[idx][1], points[idx][2]};
      const VertexId v = d.add_vertex(q);
      dup[k] = v;
      if (vertex_of != nullptr) (*vertex_of)[idx] = v;
    }
    const auto last = static_cast<VertexId>(d.num_vertices_);
    const std::size_t count = last - first;
    if (count == 0) return;
    // 3. Room: slots and one lock byte per slot.
    d.grow_tets(d.num_tet_slots_ + static_cast<std::size_t>(7.5 * static_cast<double>(count)) +
                2 * kChunk * threads);
    Shared sh{d, nullptr, {d.num_tet_slots_}, d.tet_capacity_};
    auto locks = std::make_unique<std::atomic<std::uint8_t>[]>(d.tet_capacity_);
    for (std::size_t i = 0; i < d.tet_capacity_; ++i) locks[i].store(0, std::memory_order_relaxed);
    sh.locks = locks.get();
    std::vector<Worker> workers(threads);
    const TetId seed_tet = d.vertex_tet_[d.last_vertex_];
    for (unsigned i = 0; i < threads; ++i) {
      workers[i].sh = &sh;
      workers[i].id = static_cast<std::uint8_t>(i + 1);
      workers[i].last_tet = seed_tet;
    }
    // Each piece starts its walk from the tet of the piece's first point's predecessor
    // in the previous round's geometry: use a locate per piece start.
    for (unsigned i = 0; i < threads; ++i) {
      const VertexId v0 = first + static_cast<VertexId>(count * i / threads);
      const Location loc = d.locate_from(d.point_data(v0), d.grain_[v0], seed_tet, v0);
      workers[i].last_tet = loc.tet;
    }
    // 4. In parallel.
    tbb::task_arena arena(std::min(static_cast<int>(threads), tbb::info::default_concurrency()));
    arena.execute([&] {
      tbb::parallel_for(0u, threads, [&](unsigned i) {
        Worker& w = workers[i];
        const VertexId b = first + static_cast<VertexId>(count * i / threads);
        const VertexId e = first + static_cast<VertexId>(count * (i + 1) / threads);
        for (VertexId v = b; v < e; ++v)
          if (!insert_locked(w, v)) w.deferred.push_back(v);
      });
    });
    // 5. Merge: slots, free lists, counts.
    const std::size_t final_slots = std::min(sh.next_slot.load(), sh.capacity);
    for (Worker& w : workers) {
      if (w.chunk_next < w.chunk_end) w.unused.emplace_back(w.chunk_next, w.chunk_end - w.chunk_next);
      for (const auto& [s0, n] : w.unused)
        for (std::size_t t = s0; t < std::min(s0 + n, final_slots); ++t) {
          d.tets_[t].v[0] = Delaunay3::kDeadMark;
          d.tets_[t].n[0] = w.free_head;
          w.free_head = static_cast<TetId>(t);
        }
    }
    d.num_tet_slots_ = final_slots;
    for (Worker& w : workers) {
      for (TetId t = w.free_head; t != Delaunay3::kNoTet;) {
        const TetId nx = d.tets_[t].n[0];
        d.tets_[t].n[0] = d.free_head_;
        d.free_head_ = t;
        ++d.num_free_;
        t = nx;
      }
      d.num_alive_tets_ = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(d.num_alive_tets_) + w.alive_delta);
      d.num_finite_tets_ = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(d.num_finite_tets_) + w.finite_delta);
      if (w.some_infinite != Delaunay3::kNoTet && d.is_alive(w.some_infinite) &&
          d.is_infinite(w.some_infinite))
        d.infinite_tet_ = w.some_infinite;
    }
    if (!d.is_alive(d.infinite_tet_) || !d.is_infinite(d.infinite_tet_))
      for (TetId t = 0; t < d.num_tet_slots_; ++t)
        if (d.is_alive(t) && d.is_infinite(t)) {
          d.infinite_tet_ = t;
          break;
        }
    // 6. The deferred points, sequentially.
    for (Worker& w : workers)
      for (VertexId v : w.deferred) {
        TetId start = d.infinite_tet_;
        if (d.last_vertex_ < d.num_vertices_ && d.vertex_tet_[d.last_vertex_] != Delaunay3::kNoTet)
          start = d.vertex_tet_[d.last_vertex_];
        const Location loc = d.locate_from(d.point_data(v), d.grain_[v], start, v);
        if (loc.type == LocateType::on_vertex)
          throw std::logic_error("Delaunay3: parallel insertion met an undetected duplicate");
        d.insert_existing_vertex(v, loc.tet, nullptr);
        d.last_vertex_ = v;
      }
    d.last_vertex_ = last - 1;
    if (d.vertex_tet_[d.last_vertex_] == Delaunay3::kNoTet)
      throw std::logic_error("Delaunay3: parallel insertion lost a vertex");
  }
};

void Delaunay3::insert(std::span<const Vec3> points, std::vector<VertexId>* vertex_of) {
  if (vertex_of != nullptr) vertex_of->assign(points.size(), kNoVertex);
  if (points.empty()) return;
  for (const Vec3& p : points)
    if (!p.allFinite())
      throw std::invalid_argument("Delaunay3: non-finite input coordinate at point " +
                                  std::to_string(&p - points.data()));
  reserve(num_vertices_ + points.size());
  BrioOptions bo;
  bo.seed = options_.seed;
  std::vector<std::size_t> rounds;
  std::vector<std::uint32_t> order = brio_order(points, bo, &rounds);
  const std::size_t extra = order.capacity() * sizeof(std::uint32_t);
  peak_used_bytes_ = std::max(peak_used_bytes_, extra);
  unsigned threads = options_.threads;
  if (threads == 0) threads = static_cast<unsigned>(tbb::this_task_arena::max_concurrency());
  threads = std::clamp(threads, 1u, 64u);
  const bool had_vertices = num_vertices_ > 0;
  rounds.push_back(order.size());
  for (std::size_t r = 0; r + 1 < rounds.size(); ++r) {
    const std::size_t b = rounds[r], e = rounds[r + 1];
    if (threads > 1 && e - b >= std::max<std::size_t>(options_.parallel_round, 1) * threads &&
        num_alive_tets_ > 0) {
      Delaunay3Access::insert_round_parallel(*this, points, std::span(order).subspan(b, e - b),
                                             vertex_of, threads, had_vertices);
      continue;
    }
    constexpr std::size_t kAhead = 16;  // the input is read in BRIO order: prefetch it
    for (std::size_t k = b; k < e; ++k) {
      if (k + kAhead < e) __builtin_prefetch(points[order[k + kAhead]].data());
      const std::uint32_t idx = order[k];
      const double q[3] = {points[idx][0], points[idx][1], points[idx][2]};
      const TetId start =
          last_vertex_ < num_vertices_ ? vertex_tet_[last_vertex_] : start_tet(kNoVertex);
      const InsertResult res = insert_point(q, start, nullptr);
      if (vertex_of != nullptr) (*vertex_of)[idx] = res.vertex;
    }
  }
  note_peak();
  peak_used_bytes_ = std::max(peak_used_bytes_, memory_stats().used_bytes + extra);
}

// ---------------------------------------------------------------------------------------
// Const queries.

void Delaunay3::conflict_region(const Vec3& p, VertexId hint, ConflictRegion& out) const {
  out.tets.clear();
  out.vertices.clear();
  out.on_hull = false;
  out.duplicate_of = kNoVertex;
  const double q[3] = {p[0], p[1], p[2]};
  if (num_alive_tets_ == 0) {  // no tets: every stored vertex is a prospective neighbour
    for (VertexId v = 0; v < num_vertices_; ++v) {
      if (vertex_tet_[v] == kRemovedTet) continue;
      const double* w = point_data(v);
      if (w[0] == q[0] && w[1] == q[1] && w[2] == q[2]) {
        out.duplicate_of = v;
        out.vertices.clear();
        return;
      }
      out.vertices.push_back(v);
    }
    return;
  }
  const int qgrain = point_grain(q);
  const Location loc = locate_from(q, qgrain, start_tet(hint), seed_of(q));
  if (loc.type == LocateType::on_vertex) {
    out.duplicate_of = tets_[loc.tet].v[loc.i];
    return;
  }
  QueryScratch& s = query_scratch();
  s.marks.clear();
  s.marks.set(loc.tet, 1);
  out.tets.push_back(loc.tet);
  for (std::size_t i = 0; i < out.tets.size(); ++i) {
    const TetId c = out.tets[i];
    for (int j = 0; j < 4; ++j) {
      const TetId u = tet_neighbor(c, j);
      if (s.marks.get(u) != 0) continue;
      if (tet_conflict(tets_, points_, grain_, u, q, qgrain)) {
        s.marks.set(u, 1);
        out.tets.push_back(u);
      } else {
        s.marks.set(u, 2);
      }
    }
  }
  // Each vertex of the region is in several of its tets: drop the repeats with a mark set
  // first, so that only the distinct vertices (a few times fewer) are sorted. On large
  // regions (kappa = 8 in Step 3) sorting all 4 |tets| entries took ~9% of the run.
  s.vertex_marks.clear();
  for (TetId c : out.tets)
    for (int k = 0; k < 4; ++k) {
      const VertexId w = tets_[c].v[k];
      if (w == kInf) {
        out.on_hull = true;
      } else if (s.vertex_marks.set_if_unseen(w, 1)) {
        out.vertices.push_back(w);
      }
    }
  std::sort(out.vertices.begin(), out.vertices.end());
}

template <class F>
Delaunay3::TetId Delaunay3::walk_star(VertexId v, F&& visit) const {
  const TetId t0 = incident_tet(v);
  if (t0 == kNoTet) return kNoTet;
  // Depth-first across the faces that contain v.
  QueryScratch& s = query_scratch();
  s.marks.clear();
  std::vector<TetId>& stack = s.stack;
  stack.clear();
  stack.push_back(t0);
  s.marks.set(t0, 1);
  while (!stack.empty()) {
    const TetId t = stack.back();
    stack.pop_back();
    if (visit(t)) return t;
    const Tet& T = tets_[t];
    for (int j = 0; j < 4; ++j) {
      if (T.v[j] == v) continue;  // the face opposite v does not contain v
      const TetId u = (T.n[j] & kMask) >> 2;
      if (s.marks.get(u) != 0) continue;
      s.marks.set(u, 1);
      stack.push_back(u);
    }
  }
  return kNoTet;
}

void Delaunay3::incident_tets(VertexId v, std::vector<TetId>& out, bool include_infinite) const {
  out.clear();
  walk_star(v, [&](TetId t) {
    if (include_infinite || !is_infinite(t)) out.push_back(t);
    return false;
  });
}

Delaunay3::TetId Delaunay3::find_edge(VertexId a, VertexId b) const {
  if (a == b) return kNoTet;
  return walk_star(a, [&](TetId t) { return tet_index(t, b) >= 0; });
}

Delaunay3::TetId Delaunay3::find_facet(VertexId a, VertexId b, VertexId c) const {
  if (b == c || a == c) return kNoTet;
  // 1. A tet of a's star containing b (the edge (a, b)).
  const TetId start = find_edge(a, b);
  if (start == kNoTet) return kNoTet;
  // 2. The ring around the edge: each tet {a, b, x, y} shares the face (a, b, y) with the
  // next one (across the face opposite x), whose fourth vertex is the new y.
  TetId t = start;
  int ix = -1;  // index in t of the vertex whose opposite face leads on
  {
    const Tet& T = tets_[t];
    for (int i = 0; i < 4; ++i)
      if (T.v[i] != a && T.v[i] != b) {
        ix = i;
        break;
      }
  }
  for (std::size_t steps = 0; steps <= num_alive_tets_; ++steps) {
    const Tet& T = tets_[t];
    for (int i = 0; i < 4; ++i)
      if (T.v[i] == c) return t;
    const TetId u = (T.n[ix] & kMask) >> 2;
    const int back = static_cast<int>(T.n[ix] & 3u);  // index in u of its vertex off the face
    if (u == start) break;
    // In u, the vertex to leave through next is the one of the shared face (a, b, y) that
    // is neither a nor b: the face opposite it contains a, b and u's new vertex.
    const Tet& U = tets_[u];
    int next = -1;
    for (int i = 0; i < 4; ++i)
      if (i != back && U.v[i] != a && U.v[i] != b) {
        next = i;
        break;
      }
    if (next < 0) break;
    t = u;
    ix = next;
  }
  return kNoTet;
}

void Delaunay3::neighbors(VertexId v, std::vector<VertexId>& out, bool include_infinite) const {
  out.clear();
  walk_star(v, [&](TetId t) {
    const Tet& T = tets_[t];
    for (int j = 0; j < 4; ++j)
      if (T.v[j] != v && (T.v[j] != kInf || include_infinite)) out.push_back(T.v[j]);
    return false;
  });
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

// ---------------------------------------------------------------------------------------
// Validity.

bool Delaunay3::is_valid(std::string* why) const {
  auto fail = [&](const std::string& msg) {
    if (why != nullptr) *why = msg;
    return false;
  };
  const std::string ts = "tet ";
  std::size_t removed = 0;
  for (VertexId w = 0; w < num_vertices_; ++w) removed += vertex_tet_[w] == kRemovedTet ? 1 : 0;
  if (removed != num_removed_) return fail("removed vertex count wrong");
  if (num_alive_tets_ == 0) {
    if (num_finite_tets_ != 0 || num_tet_slots_ != num_free_)
      return fail("no tets but counts say otherwise");
    if (scratch_->basis_size >= 4) return fail("affine basis complete but no tets");
    return true;
  }
  std::size_t alive = 0, finite = 0;
  std::vector<std::uint32_t> count(num_vertices_, 0);
  for (TetId t = 0; t < num_tet_slots_; ++t) {
    if (!is_alive(t)) continue;
    ++alive;
    const Tet& T = tets_[t];
    const bool inf = T.v[3] == kInf;
    if (!inf) ++finite;
    for (int i = 0; i < 4; ++i) {
      const VertexId w = T.v[i];
      if (w == kInf ? i != 3 : w >= num_vertices_)
        return fail(ts + std::to_string(t) + ": bad vertex id at index " + std::to_string(i));
      if (w != kInf && vertex_tet_[w] == kRemovedTet)
        return fail(ts + std::to_string(t) + ": has the removed vertex " + std::to_string(w));
      if (w != kInf) ++count[w];
      for (int k = 0; k < i; ++k)
        if (T.v[k] == w) return fail(ts + std::to_string(t) + ": repeated vertex");
      if ((T.n[i] & kMark) != 0) return fail(ts + std::to_string(t) + ": stale scratch mark");
      const std::uint32_t r = T.n[i];
      const TetId u = r >> 2;
      const int k = static_cast<int>(r & 3);
      if (u >= num_tet_slots_ || !is_alive(u))
        return fail(ts + std::to_string(t) + ": dead or bad neighbour across face " +
                    std::to_string(i));
      if (tets_[u].n[k] != t * 4 + static_cast<std::uint32_t>(i))
        return fail(ts + std::to_string(t) + ": neighbour reference not symmetric, face " +
                    std::to_string(i));
      // Same three vertices on both sides, different opposite vertices.
      for (int m = 0; m < 3; ++m) {
        const VertexId x = T.v[kFaceIdx[i][m]];
        if (tet_index(u, x) < 0 || tet_index(u, x) == k)
          return fail(ts + std::to_string(t) + ": face " + std::to_string(i) +
                      " not shared with its neighbour");
      }
      if (tet_index(u, T.v[i]) >= 0)
        return fail(ts + std::to_string(t) + ": neighbour contains the opposite vertex");
    }
    if (!inf) {
      if (orient3d(point_data(T.v[0]), point_data(T.v[1]), point_data(T.v[2]),
                   point_data(T.v[3])) != Sign::positive)
        return fail(ts + std::to_string(t) + ": not positively oriented");
    }
  }
  if (alive != num_alive_tets_ || finite != num_finite_tets_)
    return fail("tet counts wrong: alive " + std::to_string(alive) + " finite " +
                std::to_string(finite));
  std::size_t nfree = 0;
  for (TetId t = free_head_; t != kNoTet; t = tets_[t].n[0]) {
    if (t >= num_tet_slots_ || is_alive(t)) return fail("free list holds a live or bad tet");
    if (++nfree > num_tet_slots_) return fail("free list cycles");
  }
  if (nfree != num_free_ || nfree + alive != num_tet_slots_) return fail("free list count wrong");
  if (infinite_tet_ >= num_tet_slots_ || !is_alive(infinite_tet_) || !is_infinite(infinite_tet_))
    return fail("infinite vertex's incident tet is not an infinite tet");
  // Stars: every vertex's incident tet contains it, and its star (tets reached around it
  // across faces containing it) holds every tet containing it: the link is connected.
  // One walk per vertex gives its star and its neighbours. Vertices and then tets are
  // checked in parallel; the failure reported is the one at the smallest vertex (tet)
  // id, so the verdict and the message do not depend on the number of threads.
  auto first_failure = [](std::size_t n, auto&& failing) {
    std::atomic<std::size_t> first{n};
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 2048),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i < r.end(); ++i) {
                          if (i >= first.load(std::memory_order_relaxed)) return;
                          if (!failing(i)) continue;
                          std::size_t cur = first.load();
                          while (i < cur && !first.compare_exchange_weak(cur, i)) {
                          }
                          return;
                        }
                      });
    return first.load();
  };
  // 0: fine; 1: the incident tet does not contain w; 2: star size != count. Adds w's
  // neighbours (the infinite vertex included) to `deg` and 1 to `inf` if it has kInf.
  // Visited marks: per thread, one stamp per tet slot (w + 1 while walking w's star), so
  // nothing needs clearing between walks.
  tbb::enumerable_thread_specific<std::vector<std::uint32_t>> stamps(
      [this] { return std::vector<std::uint32_t>(num_tet_slots_, 0); });
  auto check_star = [&](VertexId w, std::size_t& deg, std::size_t& inf, std::size_t& star_size) {
    const TetId t0 = vertex_tet_[w];
    if (t0 == kRemovedTet) return 0;  // in no tet (checked above)
    if (t0 >= num_tet_slots_ || !is_alive(t0) || tet_index(t0, w) < 0) return 1;
    std::uint32_t* const mark = stamps.local().data();
    const std::uint32_t stamp = w + 1;
    thread_local std::vector<TetId> stack;
    thread_local std::vector<VertexId> nb;
    nb.clear();
    stack.clear();
    stack.push_back(t0);
    mark[t0] = stamp;
    star_size = 0;
    while (!stack.empty()) {
      const TetId t = stack.back();
      stack.pop_back();
      ++star_size;
      const Tet& T = tets_[t];
      for (int j = 0; j < 4; ++j) {
        if (T.v[j] == w) continue;
        nb.push_back(T.v[j]);
        const TetId u = (T.n[j] & kMask) >> 2;
        if (mark[u] == stamp) continue;
        mark[u] = stamp;
        stack.push_back(u);
      }
    }
    if (star_size != count[w]) return 2;
    std::sort(nb.begin(), nb.end());
    nb.erase(std::unique(nb.begin(), nb.end()), nb.end());
    deg += nb.size();
    if (nb.back() == kInf) ++inf;  // kInf is the largest id
    return 0;
  };
  std::atomic<std::size_t> sum_deg_all{0}, inf_deg_all{0};
  const std::size_t bad_vertex = first_failure(num_vertices_, [&](std::size_t i) {
    std::size_t deg = 0, inf = 0, size = 0;
    const int e = check_star(static_cast<VertexId>(i), deg, inf, size);
    sum_deg_all += deg;
    inf_deg_all += inf;
    return e != 0;
  });
  if (bad_vertex < num_vertices_) {
    const auto w = static_cast<VertexId>(bad_vertex);
    std::size_t deg = 0, inf = 0, size = 0;
    if (check_star(w, deg, inf, size) == 1)
      return fail("vertex " + std::to_string(w) + ": incident tet does not contain it");
    return fail("vertex " + std::to_string(w) + ": star has " + std::to_string(size) +
                " tets, " + std::to_string(count[w]) + " contain it");
  }
  const std::size_t sum_deg = sum_deg_all.load(), inf_deg = inf_deg_all.load();
  // Euler characteristic of the 3-sphere: V - E + F - T = 0 with F = 2T.
  const std::size_t V = num_vertices_ - num_removed_ + 1;
  if ((sum_deg + inf_deg) % 2 != 0 || (sum_deg + inf_deg) / 2 != V + alive)
    return fail("Euler characteristic is not that of the 3-sphere");
  // Empty (perturbed) spheres: across every face, the opposite vertex is not in conflict
  // with the tet, by the exact rule insertion uses (hull convexity included).
  // 0: fine; 1: a vertex inside the circumsphere; 2: inside the perturbed one; 3: hull not
  // convex; 4: coplanar hull faces not Delaunay. `at` receives the offending vertex.
  auto check_spheres = [&](TetId t, VertexId& at) {
    if (!is_alive(t)) return 0;
    const Tet& T = tets_[t];
    for (int i = 0; i < 4; ++i) {
      const TetId u = tet_neighbor(t, i);
      const VertexId x = tets_[u].v[tet_neighbor_face(t, i)];
      if (x == kInf) continue;  // t finite, u infinite: a hull face (checked from u)
      at = x;
      const double* px = point_data(x);
      if (T.v[3] != kInf) {
        // Between two finite tets the test is one determinant of the same five points,
        // whichever side it is asked from: ask it once.
        if (u < t && tets_[u].v[3] != kInf) continue;
        const Sign s = insphere(point_data(T.v[0]), point_data(T.v[1]), point_data(T.v[2]),
                                point_data(T.v[3]), px);
        if (s == Sign::positive) return 1;
        if (s == Sign::zero &&
            insphere_perturbed(point_data(T.v[0]), point_data(T.v[1]), point_data(T.v[2]),
                               point_data(T.v[3]), px) != Sign::negative)
          return 2;
      } else {
        const Sign o = orient3d(point_data(T.v[0]), point_data(T.v[1]), point_data(T.v[2]), px);
        if (o == Sign::positive) return 3;
        if (o == Sign::zero) {
          const Tet& U = tets_[tet_neighbor(t, 3)];
          if (insphere_perturbed(point_data(U.v[0]), point_data(U.v[1]), point_data(U.v[2]),
                                 point_data(U.v[3]), px) != Sign::negative)
            return 4;
        }
      }
    }
    return 0;
  };
  const std::size_t bad_tet = first_failure(num_tet_slots_, [&](std::size_t i) {
    VertexId at = 0;
    return check_spheres(static_cast<TetId>(i), at) != 0;
  });
  if (bad_tet < num_tet_slots_) {
    const auto t = static_cast<TetId>(bad_tet);
    VertexId x = 0;
    switch (check_spheres(t, x)) {
      case 1:
        return fail(ts + std::to_string(t) + ": vertex " + std::to_string(x) +
                    " inside its circumsphere");
      case 2:
        return fail(ts + std::to_string(t) + ": vertex " + std::to_string(x) +
                    " inside its perturbed circumsphere");
      case 3:
        return fail(ts + std::to_string(t) + ": hull not convex at vertex " + std::to_string(x));
      default: return fail(ts + std::to_string(t) + ": coplanar hull faces not Delaunay");
    }
  }
  return true;
}

}  // namespace sharpmesh
