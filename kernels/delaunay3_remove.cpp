// Delaunay3: exact vertex removal and motion. Method, perturbation, hull vertices and
// measured cost: docs/delaunay.md, "Removal and motion".
//
// Removing v from DT(S) (the perturbed Delaunay tetrahedralization, infinite vertex
// included) changes exactly the tets of v's star. In DT(S \ v), inserting v back would
// remove precisely the tets in conflict with v, whose union is that same star region (the
// "hole") and whose vertices are v's link vertices L. Each of those tets has an empty
// perturbed circumsphere in S \ v, hence in L, so it is a tet of DT(L): the hole is filled
// by the tets of DT(L) that lie in it. DT(L) is built with the very predicates insertion
// uses, and the perturbation depends only on the points (lexicographic ranks), so DT(L) is
// the restriction of the same perturbed configuration: the result is the tetrahedralization
// a fresh Delaunay3 of S \ v has, tet for tet.
//
// The tets of DT(L) in the hole are found combinatorially, without a predicate: the link is
// a triangulated 2-sphere, and every link face, seen from the hole in the outward cyclic
// order of its star tet, is a face of DT(L) with that orientation on the hole side. A
// flood fill in DT(L) from a tet having a link face so oriented, never crossing a link
// face, collects the hole's tets.
#include "sharpmesh/kernels/delaunay3.hpp"

#include "sharpmesh/kernels/predicates.hpp"
#include "sharpmesh/kernels/detail/delaunay3.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

namespace sharpmesh {

namespace detail::d3_remove {

using namespace detail::d3;  // VertexId, TetId, Tet, kInf, kMask, kMark

// Face j of a positively oriented tet in outward cyclic order (the orders insertion glues
// by: f0 = 132, f1 = 023, f2 = 031, f3 = 012). Infinite tets are oriented consistently
// with finite ones, so across every face the two tets see opposite orders.
constexpr int kOutward[4][3] = {{1, 3, 2}, {0, 2, 3}, {0, 3, 1}, {0, 1, 2}};

// A new tet's face code: the index of a new tet * 4 + face, or kLinkBit | link face.
constexpr std::uint32_t kLinkBit = 0x80000000u;

struct LinkFace {
  std::uint32_t v[3];   // local ids (positions in the sorted link), outward order of the
                        // star tet: the hole-side orientation
  std::uint32_t outer;  // reference tet*4+face of the face in the tet outside the hole
  bool used;
};

struct NewTet {
  VertexId v[4];
  std::uint32_t n[4];  // face codes (kLinkBit)
};

// Link face of each oriented link edge (x -> y in a face's outward order; each oriented
// edge of a consistently oriented 2-sphere is in exactly one face). Dense 128 x 128 table
// for links of up to 127 vertices (all but heavily degenerate ones), a hash map beyond.
class OrientedEdges {
 public:
  void start(std::uint32_t num_ids) {
    dense_ = num_ids <= kStride;
    if (dense_ && cells_.empty()) cells_.assign(kStride * kStride, 0);
  }
  // False if (a, b) already had a face (the link is not an oriented 2-sphere).
  bool set(std::uint32_t a, std::uint32_t b, std::uint32_t value) {
    if (dense_) {
      std::uint32_t& c = cells_[a * kStride + b];
      if (c != 0) return false;
      c = value;
      touched_.push_back(a * kStride + b);
      return true;
    }
    return sparse_.emplace(key(a, b), value).second;
  }
  std::uint32_t get(std::uint32_t a, std::uint32_t b) const {
    if (dense_) return cells_[a * kStride + b];
    const auto it = sparse_.find(key(a, b));
    return it == sparse_.end() ? 0 : it->second;
  }
  void finish() {
    for (std::uint32_t i : touched_) cells_[i] = 0;
    touched_.clear();
    sparse_.clear();
  }

 private:
  static constexpr std::uint32_t kStride = 128;
  static std::uint64_t key(std::uint32_t a, std::uint32_t b) {
    return (static_cast<std::uint64_t>(a) << 32) | b;
  }
  bool dense_ = true;
  std::vector<std::uint32_t> cells_;
  std::vector<std::uint32_t> touched_;
  std::unordered_map<std::uint64_t, std::uint32_t> sparse_;
};

[[noreturn]] void broken(const char* what) {
  throw std::logic_error(std::string("Delaunay3::remove: ") + what +
                         " (the mesh is unchanged; is_valid() would fail on it)");
}

}  // namespace detail::d3_remove

using namespace detail::d3_remove;

// Per-thread scratch of remove() and removal_fill(): the link's Delaunay tetrahedralization
// and the buffers (kept between calls, so a removal allocates nothing once they have grown).
struct Delaunay3::RemoveScratch {
  Delaunay3 aux;                  // DT of the finite link vertices (ids = link positions)
  std::vector<TetId> star;        // v's tets (infinite ones included)
  std::vector<VertexId> link;     // v's neighbours, sorted (kInf, the largest id, last)
  std::vector<LinkFace> faces;    // face opposite v of star[i] is faces[i]
  OrientedEdges edges;            // oriented link edge -> 1 + link face
  std::vector<std::int32_t> hole_of;  // per aux tet slot: index in `fresh`, or -1
  std::vector<TetId> hole;        // aux tets in the hole, in flood-fill order
  std::vector<NewTet> fresh;      // the tets that fill the hole
  std::vector<TetId> created;     // their slots in the mesh
  std::unordered_map<std::uint64_t, std::uint32_t> open_faces;  // flat-link case
  bool on_hull = false;           // the infinite vertex is in the link
  std::size_t finite_old = 0;     // finite tets of the star
};

namespace {

Delaunay3::RemoveScratch& remove_scratch() {
  thread_local Delaunay3::RemoveScratch s;
  return s;
}

// Leaves the per-thread tables clean on every exit (also when an exception leaves).
struct ScratchGuard {
  Delaunay3::RemoveScratch& rs;
  ~ScratchGuard() {
    rs.edges.finish();
    for (TetId t : rs.hole) rs.hole_of[t] = -1;
    rs.hole.clear();
    rs.open_faces.clear();
  }
};

}  // namespace

void Delaunay3::check_alive_vertex(VertexId v, const char* what) const {
  const std::string f = std::string("Delaunay3::") + what + ": ";
  if (v == kInfinite)
    throw std::invalid_argument(f + "the infinite vertex cannot be " + what + "d");
  if (v >= num_vertices_)
    throw std::invalid_argument(f + "vertex " + std::to_string(v) + " out of range (" +
                                std::to_string(num_vertices_) + " vertex ids)");
  if (vertex_tet_[v] == kRemovedTet)
    throw std::invalid_argument(f + "vertex " + std::to_string(v) + " was removed");
}

void Delaunay3::remove(VertexId v) {
  check_alive_vertex(v, "remove");
  if (num_alive_tets_ == 0) {  // no tets: forget v (it may have been an affine basis vertex)
    vertex_tet_[v] = kRemovedTet;
    ++num_removed_;
    restart_pending();
    return;
  }
  remove_from_tets(v);
  note_peak();
}

bool Delaunay3::removal_fill(VertexId v, std::vector<std::array<VertexId, 4>>& out) const {
  check_alive_vertex(v, "remove");
  out.clear();
  if (num_alive_tets_ == 0) return false;
  RemoveScratch& rs = remove_scratch();
  const ScratchGuard guard{rs};
  if (!plan_removal(v, rs)) return false;
  for (const NewTet& N : rs.fresh)
    if (N.v[3] != kInf) out.push_back({N.v[0], N.v[1], N.v[2], N.v[3]});
  return true;
}

bool Delaunay3::plan_removal(VertexId v, RemoveScratch& rs) const {
  // 1. The star (walk_star's per-thread marks: nothing in the mesh is touched).
  std::vector<TetId>& star = rs.star;
  incident_tets(v, star, true);

  // 2. The link: its vertices (sorted, local id = position; kInf last) and its faces, each
  //    in its star tet's outward order, with the reference of the tet beyond it.
  std::vector<VertexId>& link = rs.link;
  link.clear();
  std::size_t finite_old = 0;
  for (TetId t : star) {
    const Tet& T = tets_[t];
    for (int k = 0; k < 4; ++k)
      if (T.v[k] != v) link.push_back(T.v[k]);
    finite_old += T.v[3] != kInf ? 1 : 0;
  }
  std::sort(link.begin(), link.end());
  link.erase(std::unique(link.begin(), link.end()), link.end());
  const bool on_hull = link.back() == kInf;
  rs.on_hull = on_hull;
  rs.finite_old = finite_old;
  const auto nl = static_cast<std::uint32_t>(link.size() - (on_hull ? 1 : 0));  // finite
  auto local = [&](VertexId w) {
    return static_cast<std::uint32_t>(std::lower_bound(link.begin(), link.end(), w) -
                                      link.begin());
  };
  rs.edges.start(nl + 1);  // local ids 0..nl (nl: the infinite vertex)
  std::vector<LinkFace>& faces = rs.faces;
  faces.resize(star.size());
  for (std::size_t s = 0; s < star.size(); ++s) {
    const Tet& T = tets_[star[s]];
    const int j = tet_index(star[s], v);
    if (j < 0) broken("a star tet does not contain the vertex");
    const int* o = kOutward[j];
    LinkFace& F = faces[s];
    for (int m = 0; m < 3; ++m) F.v[m] = local(T.v[o[m]]);
    F.outer = T.n[j] & kMask;
    F.used = false;
    const auto id = static_cast<std::uint32_t>(s + 1);
    if (!rs.edges.set(F.v[0], F.v[1], id) || !rs.edges.set(F.v[1], F.v[2], id) ||
        !rs.edges.set(F.v[2], F.v[0], id))
      broken("the link of the vertex is not an oriented 2-sphere");
  }
  // Link face that is face i of u (vertices given as local ids), in the hole-side order.
  auto link_face = [&](const std::uint32_t* l, int i) -> int {
    const int* o = kOutward[i];
    const std::uint32_t f1 = rs.edges.get(l[o[0]], l[o[1]]);
    if (f1 == 0) return -1;
    const LinkFace& F = faces[f1 - 1];
    const std::uint32_t c = l[o[2]];
    return F.v[0] == c || F.v[1] == c || F.v[2] == c ? static_cast<int>(f1 - 1) : -1;
  };

  // 3. DT(L) of the finite link vertices, with the same exact perturbed predicates (aux
  //    vertex i = link[i]). It starts from a tet of link vertices: a finite link face
  //    (a triangle of a finite star tet) and a link vertex off its plane; if there is
  //    none, the finite link is flat (step 4b).
  Delaunay3& aux = rs.aux;
  aux.num_vertices_ = 0;
  aux.num_removed_ = 0;
  aux.num_duplicates_ = 0;
  aux.restart_pending();
  std::uint32_t base[4] = {0, 0, 0, 0};
  bool flat = true;
  for (std::size_t s = 0; s < star.size() && flat; ++s) {
    if (tets_[star[s]].v[3] == kInf) continue;
    const LinkFace& F = faces[s];  // finite: its local ids are below nl
    for (std::uint32_t w = 0; w < nl && flat; ++w) {
      if (w == F.v[0] || w == F.v[1] || w == F.v[2]) continue;
      if (orient3d(point_data(link[F.v[0]]), point_data(link[F.v[1]]),
                   point_data(link[F.v[2]]), point_data(link[w])) != Sign::zero) {
        base[0] = F.v[0];
        base[1] = F.v[1];
        base[2] = F.v[2];
        base[3] = w;
        flat = false;
      }
    }
    break;  // one finite face is enough: the finite link spans its plane and more, or not
  }
  if (!flat) {
    for (std::uint32_t i = 0; i < nl; ++i) aux.add_vertex(point_data(link[i]));
    aux.build_initial(base[0], base[1], base[2], base[3]);
    for (std::uint32_t i = 0; i < nl; ++i) {
      if (aux.vertex_tet_[i] != kNoTet) continue;  // a base vertex
      const Location loc = aux.locate_from(point_data(link[i]), aux.grain_[i],
                                           aux.start_tet(kNoVertex), 0x2545F4914F6CDD1DULL ^ i);
      if (loc.type == LocateType::on_vertex) broken("two link vertices have the same point");
      aux.insert_existing_vertex(i, loc.tet, nullptr);
      aux.last_vertex_ = i;
    }
  }

  std::vector<NewTet>& fresh = rs.fresh;
  fresh.clear();
  std::size_t matched = 0;
  if (!flat) {
    // 4a. The tets of DT(L) in the hole: flood fill from a tet that has a link face in
    //     the hole-side order, never crossing a link face.
    const Tet* const at = aux.tets_;
    auto locals = [&](const Tet& U, std::uint32_t* l) {
      for (int k = 0; k < 4; ++k) l[k] = U.v[k] == kInf ? nl : U.v[k];
    };
    TetId seed = kNoTet;
    for (TetId u = 0; u < aux.num_tet_slots_ && seed == kNoTet; ++u) {
      if (!aux.is_alive(u)) continue;
      std::uint32_t l[4];
      locals(at[u], l);
      for (int i = 0; i < 4; ++i)
        if (link_face(l, i) >= 0) {
          seed = u;
          break;
        }
    }
    if (seed == kNoTet) broken("no link face in the link's tetrahedralization");
    if (rs.hole_of.size() < aux.num_tet_slots_) rs.hole_of.resize(aux.num_tet_slots_, -1);
    rs.hole.push_back(seed);
    rs.hole_of[seed] = 0;
    for (std::size_t k = 0; k < rs.hole.size(); ++k) {
      const Tet& U = at[rs.hole[k]];
      std::uint32_t l[4];
      locals(U, l);
      NewTet N;
      for (int i = 0; i < 4; ++i) N.v[i] = U.v[i] == kInf ? kInf : link[U.v[i]];
      for (int i = 0; i < 4; ++i) {
        const int f = link_face(l, i);
        if (f >= 0) {
          if (faces[f].used) broken("a link face bounds two tets of the hole");
          faces[f].used = true;
          ++matched;
          N.n[i] = kLinkBit | static_cast<std::uint32_t>(f);
          continue;
        }
        const std::uint32_t r = U.n[i] & kMask;
        const TetId w = r >> 2;
        if (rs.hole_of[w] < 0) {
          rs.hole_of[w] = static_cast<std::int32_t>(rs.hole.size());
          rs.hole.push_back(w);
        }
        N.n[i] = static_cast<std::uint32_t>(rs.hole_of[w]) * 4 + (r & 3);
      }
      fresh.push_back(N);
    }
  } else {
    // 4b. The finite link vertices are coplanar (then v is a hull vertex above their
    //     plane): the hole holds no finite tet, and its tets are the finite link faces
    //     joined to the infinite vertex. If v was in every finite tet, the remaining
    //     vertices span less than 3 dimensions: back to the "no tets yet" state.
    if (!on_hull) broken("the link of an interior vertex is flat");
    if (finite_old == num_finite_tets_) return false;  // v is in every finite tet
    if (nl + 1 >= (1u << 21)) throw std::length_error("Delaunay3::remove: link too large");
    for (std::size_t s = 0; s < star.size(); ++s) {
      const Tet& T = tets_[star[s]];
      if (T.v[3] == kInf) continue;
      // T's vertices with v := the infinite vertex, which goes to index 3 by an even
      // permutation (v is beyond the plane, as the infinite vertex is taken to be).
      const int j = tet_index(star[s], v);
      if (j < 0) broken("a star tet does not contain the vertex");
      NewTet N;
      for (int k = 0; k < 4; ++k) N.v[k] = T.v[k];
      N.v[j] = kInf;
      if (j != 3) {
        std::swap(N.v[j], N.v[3]);
        std::swap(N.v[j == 0 ? 1 : 0], N.v[j == 2 ? 1 : 2]);
      }
      const auto m = static_cast<std::uint32_t>(fresh.size());
      std::uint32_t l[4];
      for (int k = 0; k < 4; ++k) l[k] = local(N.v[k]);
      for (int i = 0; i < 4; ++i) {
        const int f = link_face(l, i);
        if (f >= 0) {
          if (faces[f].used) broken("a link face bounds two tets of the hole");
          faces[f].used = true;
          ++matched;
          N.n[i] = kLinkBit | static_cast<std::uint32_t>(f);
          continue;
        }
        std::uint32_t k3[3] = {l[kOutward[i][0]], l[kOutward[i][1]], l[kOutward[i][2]]};
        std::sort(k3, k3 + 3);
        const std::uint64_t key = (static_cast<std::uint64_t>(k3[0]) << 42) |
                                  (static_cast<std::uint64_t>(k3[1]) << 21) | k3[2];
        const auto [it, added] = rs.open_faces.emplace(key, m * 4 + static_cast<std::uint32_t>(i));
        if (!added) {
          const std::uint32_t other = it->second;
          N.n[i] = other;
          fresh[other >> 2].n[other & 3] = m * 4 + static_cast<std::uint32_t>(i);
          rs.open_faces.erase(it);
        }
      }
      fresh.push_back(N);
    }
    if (!rs.open_faces.empty()) broken("the hole's triangulation is not closed");
  }
  if (matched != faces.size()) broken("the hole's tets do not meet every link face");
  return true;
}

VertexId Delaunay3::remove_from_tets(VertexId v) {
  RemoveScratch& rs = remove_scratch();
  const ScratchGuard guard{rs};
  if (!plan_removal(v, rs)) {  // the others span < 3 dimensions: the "no tets yet" state
    vertex_tet_[v] = kRemovedTet;
    ++num_removed_;
    restart_pending();
    return kNoVertex;
  }
  const std::vector<TetId>& star = rs.star;
  const std::vector<LinkFace>& faces = rs.faces;
  const std::vector<NewTet>& fresh = rs.fresh;
  const std::vector<VertexId>& link = rs.link;
  const std::size_t finite_old = rs.finite_old;

  // 5. Commit (nothing above changed the mesh). Room first, so that nothing below throws:
  //    the new tets take the star's slots (freed first), then the free list, then new ones.
  const std::size_t ns = star.size(), nn = fresh.size();
  if (nn > num_free_ + ns) grow_tets(num_tet_slots_ + (nn - num_free_ - ns));
  rs.created.resize(nn);
  bool infinite_in_star = false;
  for (TetId t : star) {
    infinite_in_star |= t == infinite_tet_;
    tets_[t].v[0] = kDeadMark;
    tets_[t].n[0] = free_head_;
    free_head_ = t;
    ++num_free_;
  }
  TetId* const created = rs.created.data();
  for (std::size_t m = 0; m < nn; ++m) {
    if (free_head_ != kNoTet) {
      created[m] = free_head_;
      free_head_ = tets_[free_head_].n[0];
      --num_free_;
    } else {
      created[m] = static_cast<TetId>(num_tet_slots_++);
    }
  }
  std::size_t finite_new = 0;
  for (std::size_t m = 0; m < nn; ++m) {
    const NewTet& F = fresh[m];
    const TetId t = created[m];
    Tet& N = tets_[t];
    for (int i = 0; i < 4; ++i) N.v[i] = F.v[i];
    finite_new += F.v[3] != kInf ? 1 : 0;
    for (int i = 0; i < 4; ++i) {
      const std::uint32_t code = F.n[i];
      if (code & kLinkBit) {
        const std::uint32_t outer = faces[code & ~kLinkBit].outer;
        N.n[i] = outer;
        tets_[outer >> 2].n[outer & 3] = t * 4 + static_cast<std::uint32_t>(i);
      } else {
        N.n[i] = created[code >> 2] * 4 + (code & 3);
      }
    }
    for (int i = 0; i < 4; ++i)
      if (F.v[i] != kInf) vertex_tet_[F.v[i]] = t;
  }
  if (infinite_in_star)
    for (std::size_t m = 0; m < nn; ++m)
      if (fresh[m].v[3] == kInf) {
        infinite_tet_ = created[m];
        break;
      }
  num_alive_tets_ = num_alive_tets_ + nn - ns;
  num_finite_tets_ = num_finite_tets_ + finite_new - finite_old;
  vertex_tet_[v] = kRemovedTet;
  ++num_removed_;
  if (last_vertex_ == v) last_vertex_ = link[0];
  return link[0];
}

void Delaunay3::move(VertexId v, const Vec3& p) {
  check_alive_vertex(v, "move");
  const double q[3] = {p[0], p[1], p[2]};
  if (!(std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2])))
    throw std::invalid_argument("Delaunay3::move: non-finite coordinate (" +
                                std::to_string(q[0]) + ", " + std::to_string(q[1]) + ", " +
                                std::to_string(q[2]) + ")");
  const double* old = point_data(v);
  if (old[0] == q[0] && old[1] == q[1] && old[2] == q[2]) return;
  // Refuse a duplicate before changing anything.
  VertexId dup = kNoVertex;
  if (num_alive_tets_ > 0) {
    const Location loc = locate(p, v);
    if (loc.type == LocateType::on_vertex) dup = tets_[loc.tet].v[loc.i];
  } else {
    for (VertexId w = 0; w < num_vertices_ && dup == kNoVertex; ++w) {
      const double* x = point_data(w);
      if (w != v && vertex_tet_[w] != kRemovedTet && x[0] == q[0] && x[1] == q[1] && x[2] == q[2])
        dup = w;
    }
  }
  if (dup != kNoVertex)
    throw std::invalid_argument("Delaunay3::move: the target point is vertex " +
                                std::to_string(dup) + "'s");
  if (num_alive_tets_ == 0) {  // no tets: store the new point, maybe the mesh gets built
    set_point(v, q);
    restart_pending();
    note_peak();
    return;
  }
  const VertexId near = remove_from_tets(v);
  // v alive again, at q (num_removed_ and vertex_tet_ as before remove_from_tets).
  vertex_tet_[v] = kNoTet;
  --num_removed_;
  set_point(v, q);
  if (num_alive_tets_ == 0) {  // the others alone span < 3 dimensions
    restart_pending();
    note_peak();
    return;
  }
  const Location loc =
      locate_from(q, grain_[v], start_tet(near), 0x9E3779B97F4A7C15ULL ^ (std::uint64_t{v} << 17));
  if (loc.type == LocateType::on_vertex || loc.type == LocateType::empty)
    throw std::logic_error("Delaunay3::move: re-insertion found a duplicate");
  insert_existing_vertex(v, loc.tet, nullptr);
  last_vertex_ = v;
  note_peak();
}

}  // namespace sharpmesh
