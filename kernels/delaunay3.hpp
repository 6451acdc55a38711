// Incremental 3D Delaunay tetrahedralization (Bowyer, 1981; Watson, 1981) with an
// infinite vertex closing the convex hull, symbolic perturbation of the lifting map for
// degenerate (cospherical, coplanar, grid) input, and batch insertion in BRIO order
// (Amenta, Choi & Rote, 2003) along a Hilbert curve. Every combinatorial decision is an
// exact predicate from kernels/predicates.hpp, so the result is the unique Delaunay
// tetrahedralization of the perturbed points, whatever the insertion order. Vertices can
// also be removed and moved (remove(), move(); kernels/delaunay3_remove.cpp), with the
// same guarantee: the result is the tetrahedralization a fresh Delaunay3 of the current
// points would have.
//
// Storage (docs/delaunay.md): one flat array of 32-byte tetrahedra (4 vertex ids + 4
// neighbour references, a reference being tet*4 + face so it also names the back face), a
// free list threaded through dead tetrahedra, one incident tetrahedron per vertex and the
// points in one contiguous array, in insertion order. A removed vertex keeps its id slot
// (its incident-tet entry says "removed"; ids are never reused). Face j of a tetrahedron
// is the face opposite its vertex j. Every finite tetrahedron (a,b,c,d) has
// orient3d(a,b,c,d) > 0 in the convention of predicates.hpp; an infinite tetrahedron has
// the infinite vertex at index 3 and is oriented as if the infinite vertex were a point
// far beyond its hull face (a,b,c): a point p lies strictly outside that hull face iff
// orient3d(a,b,c,p) > 0.
//
// Thread safety: const methods never modify anything and may run concurrently (the
// scratch space of conflict_region, locate, neighbors, ... lives on the caller's stack or
// in thread_local storage). Non-const methods need exclusive access (remove and move keep
// their buffers in thread_local storage, so different meshes may be edited by different
// threads).
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace sharpmesh {

using Vec3 = Eigen::Vector3d;

struct Delaunay3Options {
  // Seed of the BRIO rounds' pseudo-random assignment (batch insertion). The
  // tetrahedralization does not depend on it, only the running time does.
  std::uint64_t seed = 0x5eed5eedULL;
  // Threads for batch insertion (oneTBB): 1 = sequential, 0 = TBB's default. The set of
  // tets, the vertex ids and vertex_of do not depend on it; tet ids do.
  unsigned threads = 1;
  // A BRIO round is inserted in parallel only if it has at least this many points per
  // thread (below it the threads' start-up and border conflicts cost more than they save).
  std::size_t parallel_round = 20000;
};

class Delaunay3 {
 public:
  using VertexId = std::uint32_t;
  using TetId = std::uint32_t;

  // The infinite vertex (one for the whole triangulation) and "no such vertex / tet".
  static constexpr VertexId kInfinite = 0xFFFFFFFFu;
  static constexpr VertexId kNoVertex = 0xFFFFFFFEu;
  static constexpr TetId kNoTet = 0xFFFFFFFFu;

  // Where a point lies relative to the tetrahedralization (result of locate()).
  enum class LocateType : std::uint8_t {
    in_tet,        // strictly inside finite tet `tet`
    on_face,       // in the relative interior of face `i` of `tet`
    on_edge,       // in the relative interior of the edge (local vertices i, j) of `tet`
    on_vertex,     // equal to vertex `i` of `tet` (a duplicate)
    outside_hull,  // outside the convex hull; `tet` is an infinite tet whose hull face
                   // has the point strictly on its outer side
    empty,         // fewer than 4 affinely independent vertices: no tets yet
  };

  struct Location {
    TetId tet = kNoTet;
    LocateType type = LocateType::empty;
    std::uint8_t i = 0;  // face index (on_face), vertex index (on_vertex, on_edge)
    std::uint8_t j = 0;  // second vertex index (on_edge)
  };

  struct InsertResult {
    VertexId vertex = kNoVertex;  // the new vertex, or the existing vertex it duplicates
    bool inserted = false;        // false: the point equals an existing vertex
  };

  // The conflict region of a point: what insert() would remove and reconnect.
  struct ConflictRegion {
    std::vector<TetId> tets;         // tets whose perturbed circumsphere contains p
                                     // (infinite ones included), in traversal order
    std::vector<VertexId> vertices;  // their finite vertices, sorted: exactly the vertices
                                     // that would become p's Delaunay neighbours
    bool on_hull = false;            // p would be a vertex of the convex hull
    VertexId duplicate_of = kNoVertex;  // p equals this vertex (tets/vertices then empty)
  };

  using Options = Delaunay3Options;

  // Bytes held by the arrays (size = in use, capacity = allocated; on Linux untouched
  // capacity is not resident). peak_used_bytes is the high-water mark of used_bytes.
  struct MemoryStats {
    std::size_t tet_bytes = 0;
    std::size_t vertex_bytes = 0;  // points + incident tets
    std::size_t scratch_bytes = 0;
    std::size_t used_bytes = 0;
    std::size_t capacity_bytes = 0;
    std::size_t peak_used_bytes = 0;
    std::size_t tet_slots = 0;  // alive + free
    std::size_t free_tets = 0;
  };

  Delaunay3();
  // Builds the tetrahedralization of `points` in BRIO/Hilbert order. If `vertex_of` is
  // given it receives, for each input point, its vertex id; a point equal to an earlier
  // one gets the earlier one's id (count them with num_duplicates()).
  explicit Delaunay3(std::span<const Vec3> points, std::vector<VertexId>* vertex_of = nullptr,
                     const Options& options = Options());
  ~Delaunay3();
  Delaunay3(const Delaunay3&);
  Delaunay3& operator=(const Delaunay3&);
  Delaunay3(Delaunay3&&) noexcept;
  Delaunay3& operator=(Delaunay3&&) noexcept;

  // Pre-allocates for `num_points` vertices in total (about 6.7 tets per point).
  void reserve(std::size_t num_points);

  // Inserts p (finite coordinates required). The walk starts at `hint` (a vertex near p;
  // kNoVertex = the last inserted vertex). If `neighbors` is given it receives the finite
  // vertices that became p's Delaunay neighbours (the cavity's boundary vertices, sorted);
  // for a duplicate it is left empty. While the vertices span less than 3 dimensions they
  // are only stored (no tets); the 4th affinely independent point builds the mesh.
  InsertResult insert(const Vec3& p, VertexId hint = kNoVertex,
                      std::vector<VertexId>* neighbors = nullptr);

  // Inserts p whose conflict region (conflict_region(p, ...)) the caller computed on this
  // very mesh, unchanged since: the cavity is not searched again. Same result as
  // insert(p).
  InsertResult insert(const Vec3& p, const ConflictRegion& region,
                      std::vector<VertexId>* neighbors = nullptr);

  // Batch insertion in BRIO/Hilbert order; vertex_of as in the range constructor. Large
  // rounds are inserted by options().threads threads (partitioned along the Hilbert
  // curve, tets locked by atomic ownership, a point whose cavity meets another thread's
  // locks is retried sequentially after the round).
  void insert(std::span<const Vec3> points, std::vector<VertexId>* vertex_of = nullptr);

  const Options& options() const { return options_; }
  void set_options(const Options& options) { options_ = options; }

  // Point location by a stochastic visibility walk from `hint` (terminates on any input).
  Location locate(const Vec3& p, VertexId hint = kNoVertex) const;

  // The tets insert(p) would remove (same walk, same perturbed predicates) and their
  // vertices, without modifying anything. Safe to call concurrently on a const object.
  // While dimension() < 3 there are no tets: `vertices` is then every stored vertex.
  void conflict_region(const Vec3& p, VertexId hint, ConflictRegion& out) const;

  // Finite vertices adjacent to v (sorted); the infinite vertex too if include_infinite.
  void neighbors(VertexId v, std::vector<VertexId>& out, bool include_infinite = false) const;
  // Tets incident to v (finite ones; infinite ones too if include_infinite).
  void incident_tets(VertexId v, std::vector<TetId>& out, bool include_infinite = false) const;
  // A tet (finite or infinite) having the edge (a, b), or kNoTet when (a, b) is not an
  // edge of the mesh. Walks the star of a only until such a tet is found (start from the
  // vertex with the smaller star: the newer one, as a rule). a, b must be finite vertices.
  TetId find_edge(VertexId a, VertexId b) const;
  // A tet (finite or infinite) having the triangle (a, b, c) as a face, or kNoTet when the
  // triangle is not a face of the mesh. Walks the star of a only until a tet containing
  // the edge (a, b) is found, then the ring of tets around that edge: much cheaper than
  // incident_tets when a's star is large. a, b, c must be distinct finite vertices.
  TetId find_facet(VertexId a, VertexId b, VertexId c) const;

  // --- Removal and motion (kernels/delaunay3_remove.cpp, docs/delaunay.md) -----------
  // Removes the finite vertex v. Afterwards the tets are exactly those of a Delaunay3
  // built from scratch on the remaining vertices' points (the same vertex quadruples, the
  // same perturbed decisions), also for a vertex of the convex hull. v's id slot stays:
  // is_removed(v) becomes true, point(v) keeps its last coordinates, no query returns v
  // any more, and later insertions get new ids. Throws std::invalid_argument (changing
  // nothing) if v is kInfinite, out of range or already removed. If the remaining
  // vertices span less than 3 dimensions (e.g. 4 points left, or all but v coplanar),
  // every tet is dropped and the mesh is back in the "no tets yet" state with them stored
  // (dimension() < 3), as a fresh Delaunay3 of them would be; the next affinely
  // independent insertion builds the mesh again. Removal in that state just forgets v.
  // Tet ids of the tets around v change; other tets keep theirs.
  void remove(VertexId v);
  // Moves the finite vertex v to p, keeping its id: afterwards the tets are those of a
  // fresh Delaunay3 of the moved point set (remove(v), then v re-inserted at p). Throws
  // std::invalid_argument, changing nothing, if v is not an alive finite vertex, p is not
  // finite or p equals another alive vertex's point; p == point(v) changes nothing.
  // Through the "no tets yet" state like remove() when the points span < 3 dimensions.
  void move(VertexId v, const Vec3& p);
  // The finite tets remove(v) would create in place of v's star (vertex quadruples,
  // positively oriented), computed exactly as remove() does, without changing anything:
  // what a caller weighs before removing (a coarsening pass). Safe to call concurrently on
  // a const object. Returns false (out empty) when remove(v) would leave the remaining
  // vertices spanning less than 3 dimensions, or when there are no tets. Same
  // std::invalid_argument as remove() for a vertex that is not alive.
  bool removal_fill(VertexId v, std::vector<std::array<VertexId, 4>>& out) const;
  bool is_removed(VertexId v) const {
    return v < num_vertices_ && vertex_tet_[v] == kRemovedTet;
  }
  std::size_t num_removed() const { return num_removed_; }

  // --- Vertices ---------------------------------------------------------------------
  // Vertex ids in use: [0, num_vertices()), removed ones included (check is_removed() when
  // iterating; every query returns nothing for them). The vertices that exist are
  // num_alive_vertices() = num_vertices() - num_removed().
  std::size_t num_vertices() const { return num_vertices_; }
  std::size_t num_alive_vertices() const { return num_vertices_ - num_removed_; }
  Vec3 point(VertexId v) const {
    const double* q = points_ + 3 * static_cast<std::size_t>(v);
    return Vec3(q[0], q[1], q[2]);
  }
  const double* point_data(VertexId v) const { return points_ + 3 * static_cast<std::size_t>(v); }
  // Some tet incident to v (kNoTet while the vertices span less than 3 dimensions, and for
  // a removed vertex).
  TetId incident_tet(VertexId v) const {
    if (v == kInfinite) return infinite_tet_;
    const TetId t = vertex_tet_[v];
    return t == kRemovedTet ? kNoTet : t;
  }
  // Points given to insert() that equalled an existing vertex.
  std::size_t num_duplicates() const { return num_duplicates_; }
  // 3 once a tetrahedron exists, else the dimension of the affine hull (-1 if empty).
  int dimension() const;

  // --- Tets --------------------------------------------------------------------------
  std::size_t num_finite_tets() const { return num_finite_tets_; }
  std::size_t num_infinite_tets() const { return num_alive_tets_ - num_finite_tets_; }
  // Tet ids range over [0, num_tet_slots()); dead slots (free list) must be skipped.
  std::size_t num_tet_slots() const { return num_tet_slots_; }
  bool is_alive(TetId t) const { return tets_[t].v[0] != kDeadMark; }
  bool is_infinite(TetId t) const { return tets_[t].v[3] == kInfinite; }
  VertexId tet_vertex(TetId t, int i) const { return tets_[t].v[i]; }
  // The tet across face i of t, and the index of that face in it.
  TetId tet_neighbor(TetId t, int i) const { return (tets_[t].n[i] & kRefMask) >> 2; }
  int tet_neighbor_face(TetId t, int i) const { return static_cast<int>(tets_[t].n[i] & 3u); }
  // Local index of vertex v in t, or -1.
  int tet_index(TetId t, VertexId v) const {
    for (int i = 0; i < 4; ++i)
      if (tets_[t].v[i] == v) return i;
    return -1;
  }

  // f(TetId) for every finite tet.
  template <class F>
  void for_each_finite_tet(F&& f) const {
    for (TetId t = 0; t < num_tet_slots_; ++t)
      if (is_alive(t) && !is_infinite(t)) f(t);
  }
  // f(TetId t, int i) once for every face with three finite vertices: face i of t
  // (t finite; for a hull face, t is its finite tet).
  template <class F>
  void for_each_finite_face(F&& f) const {
    for (TetId t = 0; t < num_tet_slots_; ++t) {
      if (!is_alive(t) || is_infinite(t)) continue;
      for (int i = 0; i < 4; ++i) {
        const TetId u = tet_neighbor(t, i);
        if (is_infinite(u) || t < u) f(t, i);
      }
    }
  }
  // f(VertexId a, VertexId b), a < b, once for every edge with two finite vertices
  // (removed vertices have none).
  template <class F>
  void for_each_finite_edge(F&& f) const {
    std::vector<VertexId> nb;
    for (VertexId a = 0; a < num_vertices_; ++a) {
      neighbors(a, nb);
      for (VertexId b : nb)
        if (a < b) f(a, b);
    }
  }

  // Exact validity check: combinatorics (alive neighbours, symmetric references, shared
  // faces with the same vertices, free list, incident tets, Euler characteristic of the
  // 3-sphere), orient3d > 0 for every finite tet, and the (perturbed) empty-sphere
  // property of every face, hull faces included (convexity of the hull, and coplanar hull
  // faces Delaunay within their plane). On failure returns false and says why.
  bool is_valid(std::string* why = nullptr) const;
  // For tests of is_valid only: moves vertex v to p without touching the tets (the
  // triangulation is then generally no longer Delaunay, or not even valid).
  void move_vertex_for_testing(VertexId v, const Vec3& p) {
    for (int i = 0; i < 3; ++i) points_[3 * static_cast<std::size_t>(v) + i] = p[i];
  }

  MemoryStats memory_stats() const;

  // Implementation detail, public only for the layout assertions and the detail files.
  struct Tet {
    VertexId v[4];
    std::uint32_t n[4];  // neighbour reference tet*4 + face; the top bit is a scratch mark
  };
  static constexpr std::uint32_t kRefMask = 0x7FFFFFFFu;
  static constexpr VertexId kDeadMark = 0xFFFFFFFDu;  // v[0] of a dead tet
  // vertex_tet_ of a removed vertex (kNoTet and this are above every tet id).
  static constexpr TetId kRemovedTet = 0xFFFFFFFEu;
  struct RemoveScratch;  // remove()'s per-thread buffers (delaunay3_remove.cpp)

 private:
  friend struct Delaunay3Access;  // detail helpers in delaunay3_*.cpp

  Tet* tets_ = nullptr;
  std::size_t num_tet_slots_ = 0;
  std::size_t tet_capacity_ = 0;
  TetId free_head_ = kNoTet;
  std::size_t num_free_ = 0;
  std::size_t num_alive_tets_ = 0;
  std::size_t num_finite_tets_ = 0;

  double* points_ = nullptr;
  TetId* vertex_tet_ = nullptr;
  std::int8_t* grain_ = nullptr;  // per vertex: coordinates are multiples of 2^grain
  std::size_t num_vertices_ = 0;
  std::size_t vertex_capacity_ = 0;
  TetId infinite_tet_ = kNoTet;

  std::size_t num_duplicates_ = 0;
  std::size_t num_removed_ = 0;
  VertexId last_vertex_ = kNoVertex;  // never a removed vertex
  std::size_t peak_used_bytes_ = 0;
  Options options_;

  struct Scratch;
  Scratch* scratch_ = nullptr;  // insert()'s reusable buffers

  void clear_storage();
  void copy_from(const Delaunay3& other);
  void grow_tets(std::size_t min_capacity);
  void grow_vertices(std::size_t min_capacity);
  void note_peak();
  TetId new_tet();
  void free_tet(TetId t);
  VertexId add_vertex(const double* p);
  bool build_initial(VertexId a, VertexId b, VertexId c, VertexId d);
  Location locate_from(const double* p, int grain, TetId start, std::uint64_t seed) const;
  TetId start_tet(VertexId hint) const;
  InsertResult insert_point(const double* p, TetId start, std::vector<VertexId>* neighbors);
  InsertResult insert_pending(const double* p, std::vector<VertexId>* neighbors);
  bool extends_basis(const double* p) const;
  void build_from_pending(VertexId v);
  // Drops every tet and stores the alive vertices again as in the "no tets yet" state (in
  // id order), building the mesh if they span 3 dimensions.
  void restart_pending();
  void set_point(VertexId v, const double* p);  // coordinates and grain
  // delaunay3_remove.cpp: precondition of remove/move (throws std::invalid_argument).
  void check_alive_vertex(VertexId v, const char* what) const;
  // Removes v from a mesh with tets; returns a former neighbour of v (a walk start near
  // v's point), or kNoVertex if the mesh went back to the "no tets yet" state.
  VertexId remove_from_tets(VertexId v);
  // Steps 1-4 of a removal (v's star and link, the tets that fill the hole), into rs;
  // nothing in the mesh changes. False when the remaining vertices would span < 3
  // dimensions. rs is delaunay3_remove.cpp's per-thread scratch.
  bool plan_removal(VertexId v, RemoveScratch& rs) const;
  // Visits the tets around v (infinite ones included) until visit(t) returns true; returns
  // that tet, or kNoTet. Defined (and instantiated) in delaunay3.cpp.
  template <class F>
  TetId walk_star(VertexId v, F&& visit) const;
  // known: the conflict region of v's point when the caller has it (conflict_region on
  // this unchanged mesh); else it is searched from t0.
  void insert_existing_vertex(VertexId v, TetId t0, std::vector<VertexId>* neighbors,
                              std::span<const TetId> known = {});
};

}  // namespace sharpmesh
