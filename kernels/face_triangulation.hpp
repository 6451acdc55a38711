// FaceTriangulation: the 2D constrained Delaunay triangulation (CDT) that sharpmesh keeps
// for every input face beside the 3D mesh (Rand & Walkington, Section 4: "independent
// Delaunay meshes for each of the input features are maintained"; docs/architecture.md,
// "Kernels"). Steps 2b, 2c and 3 insert points into it (segment split points,
// circumcenters, collar points), split its boundary subsegments, ask which triangles lie inside the face,
// which triangles a point's insertion would destroy, and whether a point encroaches the
// diametral circle of a subsegment or collar segment.
//
// Geometry. The face's own orthonormal frame (origin, u, v) is given by the caller. A 3D
// point p gets the frame coordinates ((p - origin).u, (p - origin).v), computed ONCE, when
// it is inserted, and stored; every later decision is an exact predicate
// (kernels/predicates.hpp) on those stored doubles, with the lifting map symbolically
// perturbed (incircle_perturbed), so cocircular and grid input triangulate consistently and
// the result is the unique CDT of the perturbed points, whatever the insertion order.
// Each vertex also stores the caller's 32-bit "global id" (e.g. its 3D mesh vertex id).
//
// Combinatorics (docs/face_triangulation.md). Flat arrays of 32-byte triangles (3 vertex
// ids, 3 neighbour references tri*4 + edge, a generation stamp, constraint bits, the inside
// flag), a free list, one incident triangle per vertex. An infinite vertex closes the convex
// hull: a "ghost" triangle (a, b, kInfinite) has the infinite vertex at index 2 and hull
// edge (a, b) with the hull's exterior to the left of a -> b. Edge i of a triangle is the
// edge opposite its vertex i. Every finite triangle is counterclockwise (orient2d > 0).
//
// Constraints are edges that the triangulation keeps (Delaunay only away from them). Each
// has a kind: `boundary` edges (loop edges of the face: outer loops counterclockwise, holes
// clockwise) flip inside/outside, `interior` edges (interior segments of the face, or any
// edge the caller wants kept) do not. Inside/outside is found by flood fill from the ghost
// triangles (outside) across all edges, flipping at boundary edges. A boundary edge given
// twice (two loops sharing it) counts twice, i.e. modulo 2.
//
// Stability. Vertex ids are never reused (0..num_vertices()-1 in insertion order).
// Triangle slots are reused; each slot carries a generation stamp that changes whenever its
// triangle is destroyed, so a TriangleHandle (id, generation) held by a lazy queue tells
// whether "its" triangle still exists (is_alive(handle)).
//
// Thread safety: const methods never modify anything and may run concurrently (their
// scratch space is thread_local). Non-const methods need exclusive access.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "sharpmesh/kernels/constructions.hpp"
#include "sharpmesh/kernels/predicates.hpp"

namespace sharpmesh {

// Exact: the sign of -(a - p).(b - p), i.e. positive iff p lies strictly inside the circle
// (2D) or sphere (3D) with diameter ab, zero iff on it (or p == a or p == b), negative
// outside. Exact for all finite doubles (filtered, then expansion arithmetic). Points are
// 2 (circle) or 3 (sphere) consecutive doubles.
Sign in_diametral_circle(const double* a, const double* b, const double* p);
Sign in_diametral_sphere(const double* a, const double* b, const double* p);

struct FaceTriangulationOptions {
  // Seed of the BRIO rounds of batch insertion (insert_points). The triangulation does not
  // depend on it, only the running time does.
  std::uint64_t seed = 0x5eed5eedULL;
};

class FaceTriangulation {
 public:
  using VertexId = std::uint32_t;    // local vertex id, 0..num_vertices()-1
  using GlobalId = std::uint32_t;    // the caller's id of the vertex (e.g. 3D mesh vertex)
  using TriangleId = std::uint32_t;  // slot of a triangle (reused: see TriangleHandle)
  using Options = FaceTriangulationOptions;

  static constexpr VertexId kInfinite = 0xFFFFFFFFu;
  static constexpr VertexId kNoVertex = 0xFFFFFFFEu;
  static constexpr GlobalId kNoGlobalId = 0xFFFFFFFFu;  // "the caller has no id for it"
  static constexpr TriangleId kNoTriangle = 0xFFFFFFFFu;
  static constexpr std::uint32_t kNoTag = 0xFFFFFFFFu;

  // A triangle as a lazy queue should hold it.
  struct TriangleHandle {
    TriangleId id = kNoTriangle;
    std::uint32_t generation = 0;
    friend bool operator==(const TriangleHandle&, const TriangleHandle&) = default;
    friend bool operator<(const TriangleHandle& x, const TriangleHandle& y) {
      return x.id != y.id ? x.id < y.id : x.generation < y.generation;
    }
  };

  enum class ConstraintKind : std::uint8_t {
    interior = 0,  // kept as an edge, does not separate inside from outside
    boundary = 1,  // a loop edge of the face: inside/outside flips across it
  };

  // Outcome of an operation. Every operation that does not return `ok` modified nothing.
  enum class Status : std::uint8_t {
    ok,
    duplicate,          // the point equals vertex `vertex` (same frame coordinates)
    on_constraint,      // the point lies in the relative interior of constraint (a, b)
    crossing,           // the segment would cross constraint (a, b)
    vertex_on_segment,  // vertex `vertex` lies in the relative interior of the segment
    not_a_constraint,   // split_constraint: (a, b) is not a constraint
    degenerate,         // constraints need a 2-dimensional triangulation (dimension() == 2)
  };

  enum class LocateType : std::uint8_t {
    in_triangle,   // strictly inside finite triangle `triangle`
    on_edge,       // in the relative interior of edge `i` of `triangle` (a finite triangle)
    on_vertex,     // equal to vertex `i` of `triangle`
    outside_hull,  // strictly outside the convex hull: `triangle` is a ghost whose hull
                   // edge has the point strictly on its outer side
    empty,         // dimension() < 2: no triangles yet
  };

  struct Location {
    TriangleId triangle = kNoTriangle;
    LocateType type = LocateType::empty;
    std::uint8_t i = 0;
  };

  // Where a point lies relative to the face (the union of the inside triangles).
  enum class FacePosition : std::uint8_t { outside, boundary, inside };

  // Triangles one operation destroyed and created (ghosts included). Triangles created and
  // destroyed again within the same operation appear in neither list.
  struct Changes {
    std::vector<TriangleHandle> removed;
    std::vector<TriangleHandle> created;
    void clear() {
      removed.clear();
      created.clear();
    }
  };

  struct InsertResult {
    Status status = Status::ok;   // ok, duplicate, on_constraint
    VertexId vertex = kNoVertex;  // the new vertex (ok) or the vertex it equals (duplicate)
    VertexId a = kNoVertex, b = kNoVertex;  // on_constraint: the constraint
    bool inserted() const { return status == Status::ok; }
  };

  struct ConstraintResult {
    Status status = Status::ok;  // ok, crossing, vertex_on_segment (reported only by
                                 // split_constraint), degenerate
    // ok: the vertices of the constraint from a to b. A vertex lying exactly on the open
    // segment splits it there, so the chain can be longer than {a, b}.
    std::vector<VertexId> chain;
    VertexId a = kNoVertex, b = kNoVertex;  // crossing: the constraint that is crossed
  };

  struct SplitResult {
    // ok, duplicate (vertex = the existing vertex), on_constraint (a, b = another
    // constraint the point lies on), crossing (a, b = the constraint that a-p or p-b
    // would cross), vertex_on_segment (vertex = a vertex exactly on a-p or p-b),
    // not_a_constraint, degenerate.
    Status status = Status::ok;
    VertexId vertex = kNoVertex;  // ok: the new vertex
    VertexId a = kNoVertex, b = kNoVertex;
    bool inserted() const { return status == Status::ok; }
  };

  // What insert(p) would do, computed without modifying anything (the paper's
  // "prospective Delaunay neighbours").
  struct ConflictRegion {
    Status status = Status::ok;  // ok, duplicate (vertex), on_constraint (a, b)
    VertexId vertex = kNoVertex;
    VertexId a = kNoVertex, b = kNoVertex;
    Location location;
    // The triangles insert(p) would destroy: those whose (perturbed) circumcircle contains
    // p, reachable from p's triangle without crossing a constraint (so visible from p),
    // ghosts included; in search order.
    std::vector<TriangleHandle> triangles;
    // Their finite vertices, sorted: exactly p's neighbours after insertion.
    std::vector<VertexId> vertices;
    // Constraint edges on the region's boundary (as (a, b) with the region to the left of
    // a -> b): the constraints p would see; candidates for encroachment tests.
    std::vector<std::array<VertexId, 2>> constraints;
  };

  struct ConstraintInfo {
    std::uint32_t tag = kNoTag;  // the caller's tag (e.g. a Plc segment id)
    ConstraintKind kind = ConstraintKind::interior;  // boundary iff odd boundary count
  };

  // An empty triangulation in the frame (origin, u, v); u and v should be orthonormal
  // (they are used as given).
  FaceTriangulation(const Vec3& origin, const Vec3& u, const Vec3& v,
                    const Options& options = Options());
  explicit FaceTriangulation(const PlaneFrame& frame, const Options& options = Options())
      : FaceTriangulation(frame.origin, frame.u, frame.v, options) {}

  // --- Frame ------------------------------------------------------------------------
  const Vec3& origin() const { return origin_; }
  const Vec3& u() const { return u_; }
  const Vec3& v() const { return v_; }
  // ((p - origin).u, (p - origin).v), the coordinates insert() stores.
  Vec2 to_local(const Vec3& p) const;
  // origin + q.x u + q.y v.
  Vec3 to_world(const Vec2& q) const;

  // --- Insertion ----------------------------------------------------------------------
  // Inserts a point (3D: projected into the frame; 2D: frame coordinates) with the
  // caller's id (kNoGlobalId: none; otherwise it must not be in use). A point equal to a
  // vertex is not inserted (duplicate); a point in the relative interior of a constraint is
  // not inserted (on_constraint: use split_constraint). Points outside the face or the
  // hull are fine. The walk starts at `hint` (kNoVertex: the last inserted vertex).
  // While the vertices are collinear they are only stored (dimension() < 2); the first
  // point off their line builds the triangles.
  InsertResult insert(const Vec3& p, GlobalId id, VertexId hint = kNoVertex,
                      Changes* changes = nullptr);
  InsertResult insert_2d(const Vec2& q, GlobalId id, VertexId hint = kNoVertex,
                         Changes* changes = nullptr);

  // Batch insertion in BRIO/Hilbert order (much faster than one by one for many points).
  // ids may be empty (no global ids) or have points.size() entries. `vertex_of` receives,
  // per point, its vertex (or the vertex it duplicates; or kNoVertex if it was refused as
  // lying on a constraint). Returns the number of points inserted.
  std::size_t insert_points(std::span<const Vec3> points, std::span<const GlobalId> ids,
                            std::vector<VertexId>* vertex_of = nullptr);

  // Inserts the constraint segment between two vertices (needs dimension() == 2): the
  // edges it crosses are flipped away (Sloan 1993) and Lawson flips restore the
  // constrained Delaunay property, so (a, b) becomes an edge. A vertex exactly on the open
  // segment splits the constraint there (result.chain lists the pieces' vertices). An
  // existing constraint keeps its tag (unless it had none); a boundary kind toggles the
  // boundary count. Fails with `crossing` (nothing modified) if the segment crosses an
  // existing constraint. Inserting a boundary constraint makes the classification stale
  // (classify() again when the loops are complete).
  ConstraintResult insert_constraint(VertexId a, VertexId b, ConstraintKind kind,
                                     std::uint32_t tag = kNoTag, Changes* changes = nullptr);

  // Splits constraint (a, b) at a new vertex p ("on the constraint by construction", e.g. a
  // 3D midpoint projected into the frame, so in the frame p is typically NOT exactly on
  // the segment): the constraint is replaced by (a, p) and (p, b) with its kind and tag,
  // and the triangulation is the CDT of the new vertex and constraint set. No tolerance is
  // involved (docs/face_triangulation.md): the operation fails, modifying nothing, only if
  // it is combinatorially impossible -- p equals a vertex, p lies on another constraint, a
  // vertex lies exactly on a-p or p-b, or a-p or p-b crosses a constraint. The
  // classification is kept up to date.
  SplitResult split_constraint(VertexId a, VertexId b, const Vec3& p, GlobalId id,
                               Changes* changes = nullptr);
  SplitResult split_constraint_2d(VertexId a, VertexId b, const Vec2& q, GlobalId id,
                                  Changes* changes = nullptr);

  // Removes constraint (a, b) (the edge stays, and is flipped away by Lawson flips if it
  // is not locally Delaunay). Returns false if it was not a constraint. Keeps the
  // classification up to date only for interior constraints (a removed boundary edge
  // makes it stale).
  bool remove_constraint(VertexId a, VertexId b, Changes* changes = nullptr);

  // --- Inside / outside ---------------------------------------------------------------
  // Flood fill from the ghosts across all edges, flipping at boundary constraints.
  // Returns false (and marks the classification inconsistent) if the boundary constraints
  // do not bound a region, i.e. some boundary edge has the same side on both sides or two
  // triangles sharing a non-boundary edge differ (loops not closed). O(triangles).
  bool classify();
  // True if no boundary constraint was inserted or removed since the last classify() (or
  // none ever was: then everything is outside).
  bool is_classified() const { return !classification_stale_; }
  // Result of the last classify().
  bool classification_consistent() const { return classification_consistent_; }
  // Requires is_classified(). Ghosts are outside.
  bool is_inside(TriangleId t) const { return (tris_[t].flags & kInsideFlag) != 0; }
  // Exact (orient2d on the frame coordinates; the 3D overload projects p first): inside,
  // on a boundary constraint (or a vertex of one) or outside. Throws std::logic_error
  // unless is_classified().
  FacePosition face_position(const Vec2& q, VertexId hint = kNoVertex) const;
  FacePosition face_position(const Vec3& p, VertexId hint = kNoVertex) const {
    return face_position(to_local(p), hint);
  }

  // --- Queries ------------------------------------------------------------------------
  // Point location by a stochastic visibility walk from `hint` (terminates on any input).
  Location locate(const Vec2& q, VertexId hint = kNoVertex) const;
  // What insert_2d(q) would remove (the same search, the same predicates), without
  // modifying anything. While dimension() < 2: `vertices` is every vertex.
  void conflict_region(const Vec2& q, VertexId hint, ConflictRegion& out) const;
  void conflict_region(const Vec3& p, VertexId hint, ConflictRegion& out) const {
    conflict_region(to_local(p), hint, out);
  }

  // Triangles incident to v, counterclockwise around it (ghosts too if include_ghosts).
  void incident_triangles(VertexId v, std::vector<TriangleId>& out,
                          bool include_ghosts = false) const;
  // Finite vertices adjacent to v (sorted); while dimension() < 2, its neighbours on the line.
  void neighbors(VertexId v, std::vector<VertexId>& out) const;
  // The triangle t and edge index i with edge (a, b) and t to the left of a -> b; false if
  // (a, b) is not an edge.
  bool find_edge(VertexId a, VertexId b, TriangleId& t, int& i) const;
  bool is_edge(VertexId a, VertexId b) const;
  bool is_constraint(VertexId a, VertexId b) const;
  // Tag and kind of constraint (a, b); false if it is none.
  bool constraint_info(VertexId a, VertexId b, ConstraintInfo& info) const;
  std::size_t num_constraints() const { return constraints_.size(); }
  // f(a, b, info), a < b, for every constraint.
  template <class F>
  void for_each_constraint(F&& f) const {
    for (const auto& [key, info] : constraints_)
      f(static_cast<VertexId>(key >> 32), static_cast<VertexId>(key & 0xFFFFFFFFu), info);
  }

  // Exact diametral test against two vertices (see in_diametral_circle): positive iff q is
  // strictly inside the circle with diameter (a, b).
  Sign in_diametral_circle(VertexId a, VertexId b, const Vec2& q) const;
  Sign in_diametral_circle(VertexId a, VertexId b, const Vec3& p) const {
    return in_diametral_circle(a, b, to_local(p));
  }
  Sign in_diametral_circle(VertexId a, VertexId b, VertexId q) const;

  // Constrained-Delaunay test of one edge: true for constraints, hull edges, and edges whose
  // two triangles pass the perturbed empty-circle test.
  bool is_locally_delaunay(TriangleId t, int i) const;
  // Edge i of t as a plain Delaunay edge (ignoring that it may be a constraint).
  bool is_delaunay_edge(TriangleId t, int i) const;

  // --- Vertices -----------------------------------------------------------------------
  std::size_t num_vertices() const { return gid_.size(); }
  Vec2 point(VertexId v) const { return Vec2(xy_[2 * std::size_t(v)], xy_[2 * std::size_t(v) + 1]); }
  const double* point_data(VertexId v) const { return xy_.data() + 2 * std::size_t(v); }
  Vec3 world_point(VertexId v) const { return to_world(point(v)); }
  GlobalId global_id(VertexId v) const { return gid_[v]; }
  // The vertex with global id `id`, or kNoVertex.
  VertexId find_vertex(GlobalId id) const;
  // Some triangle incident to v (kNoTriangle while dimension() < 2).
  TriangleId incident_triangle(VertexId v) const { return vtri_[v]; }
  // 2 once a triangle exists, else the dimension of the vertices' affine hull (-1 empty).
  int dimension() const;

  // --- Triangles ----------------------------------------------------------------------
  // Ids range over [0, num_triangle_slots()); dead slots must be skipped.
  std::size_t num_triangle_slots() const { return tris_.size(); }
  std::size_t num_triangles() const { return num_finite_; }  // finite, alive
  std::size_t num_ghosts() const { return num_alive_ - num_finite_; }
  bool is_alive(TriangleId t) const { return t < tris_.size() && tris_[t].v[0] != kDeadMark; }
  bool is_alive(TriangleHandle h) const {
    return is_alive(h.id) && tris_[h.id].generation == h.generation;
  }
  bool is_ghost(TriangleId t) const { return tris_[t].v[2] == kInfinite; }
  TriangleHandle handle(TriangleId t) const { return {t, tris_[t].generation}; }
  VertexId vertex(TriangleId t, int i) const { return tris_[t].v[i]; }
  std::array<VertexId, 3> vertices(TriangleId t) const {
    return {tris_[t].v[0], tris_[t].v[1], tris_[t].v[2]};
  }
  TriangleId neighbor(TriangleId t, int i) const { return tris_[t].n[i] >> 2; }
  int neighbor_edge(TriangleId t, int i) const { return static_cast<int>(tris_[t].n[i] & 3u); }
  bool is_constraint_edge(TriangleId t, int i) const { return (tris_[t].cons >> i) & 1u; }
  bool is_boundary_edge(TriangleId t, int i) const { return (tris_[t].cons >> (3 + i)) & 1u; }
  // Local index of vertex v in t, or -1.
  int index_of(TriangleId t, VertexId v) const {
    const Tri& T = tris_[t];
    return T.v[0] == v ? 0 : T.v[1] == v ? 1 : T.v[2] == v ? 2 : -1;
  }
  // Circumcenter and circumradius of finite triangle t (rounded; relative to its first
  // vertex, so the error scales with the triangle). The 3D circumcenter is to_world of the
  // 2D one (it lies in the frame's plane).
  Vec2 circumcenter_2d(TriangleId t) const;
  Vec3 circumcenter(TriangleId t) const { return to_world(circumcenter_2d(t)); }
  double circumradius(TriangleId t) const;

  // f(TriangleId) for every finite triangle / every finite triangle inside the face.
  template <class F>
  void for_each_triangle(F&& f) const {
    for (TriangleId t = 0; t < tris_.size(); ++t)
      if (tris_[t].v[0] != kDeadMark && tris_[t].v[2] != kInfinite) f(t);
  }
  template <class F>
  void for_each_inside_triangle(F&& f) const {
    for (TriangleId t = 0; t < tris_.size(); ++t)
      if (tris_[t].v[0] != kDeadMark && (tris_[t].flags & kInsideFlag)) f(t);
  }

  // Exact validity check: combinatorics (alive neighbours, symmetric references with equal
  // constraint bits, ghosts, free list, incident triangles, Euler count of the sphere),
  // orient2d > 0 for every finite triangle, convexity of the hull, every registered
  // constraint an edge with the right bits and no other edge marked, the constrained
  // Delaunay property (every non-constraint edge locally Delaunay by the perturbed
  // incircle), and, when classified, the inside flags consistent with the boundary edges.
  // On failure returns false and says why.
  bool is_valid(std::string* why = nullptr) const;

  // Implementation detail, public for the layout assertion and the detail files.
  struct Tri {
    VertexId v[3];
    std::uint32_t n[3];  // neighbour reference: triangle * 4 + edge index in it
    std::uint32_t generation;
    std::uint8_t cons;   // bit i: edge i is a constraint; bit 3 + i: a boundary edge
    std::uint8_t flags;  // kInsideFlag
    std::uint16_t pad;
  };
  static constexpr VertexId kDeadMark = 0xFFFFFFFDu;  // v[0] of a dead triangle
  static constexpr std::uint8_t kInsideFlag = 1;

 private:
  // Steps of a walk along a segment (face_triangulation_constraints.cpp).
  struct Trace;

  Vec3 origin_, u_, v_;
  Options options_;

  std::vector<double> xy_;        // 2 per vertex
  std::vector<GlobalId> gid_;
  std::vector<TriangleId> vtri_;  // one incident triangle per vertex
  // Global id -> vertex: an open-addressing table (linear probing, at most half full;
  // entries are never removed), one cache line per lookup instead of a node hash map's
  // bucket and node.
  class GidMap {
   public:
    VertexId find(GlobalId id) const;
    // Inserts id -> v unless id is present (then nothing changes).
    void emplace(GlobalId id, VertexId v);
    std::size_t count(GlobalId id) const { return find(id) != kNoVertex ? 1 : 0; }
    std::size_t size() const { return size_; }

   private:
    static constexpr std::uint64_t kEmpty = ~std::uint64_t{0};  // id kNoGlobalId is never stored
    std::vector<std::uint64_t> slots_;  // id << 32 | vertex
    std::size_t size_ = 0;
    std::size_t slot_of(GlobalId id) const {
      return static_cast<std::size_t>((std::uint64_t(id) * 0x9E3779B97F4A7C15ULL) >> 32) &
             (slots_.size() - 1);
    }
  };
  GidMap by_gid_;

  std::vector<Tri> tris_;
  TriangleId free_head_ = kNoTriangle;
  std::size_t num_alive_ = 0;
  std::size_t num_finite_ = 0;

  // Constraints by key (min << 32 | max): the authority the edge bits mirror.
  std::unordered_map<std::uint64_t, ConstraintInfo> constraints_;

  bool triangulated_ = false;            // dimension() == 2
  std::vector<VertexId> pending_;        // vertices stored before that (collinear)
  VertexId last_vertex_ = kNoVertex;
  bool classification_stale_ = false;
  bool classification_consistent_ = true;

  // Where a walk without a hint starts: a uniform grid over the vertices' bounding box
  // (rebuilt whenever the vertex count doubles, about 2 to 4 vertices per cell) holding
  // the last vertex inserted in each cell. Refinement inserts points all over a face in
  // no spatial order (largest triangle first), so the last inserted vertex is usually far
  // away; the walk from the point's own cell is a few steps. Only the start changes: the
  // located position is the same (for a point on an edge or vertex, the triangle that
  // reports it may be another one), and the triangulations built are unique anyway.
  std::vector<VertexId> grid_;
  double grid_x0_ = 0, grid_y0_ = 0, grid_inv_ = 0;
  std::uint32_t grid_nx_ = 0, grid_ny_ = 0;
  std::size_t grid_rebuild_at_ = 64;

  // Scratch of the mutating operations.
  struct BoundaryEdge {
    VertexId x, y;         // counterclockwise as seen from the region being replaced
    std::uint32_t outer;   // reference of the half-edge outside the region
    std::uint8_t bits;     // constraint (bit 0) and boundary (bit 1) bits of the edge
  };
  std::vector<TriangleHandle> raw_created_, raw_removed_;
  bool recording_ = false;
  std::vector<TriangleId> cavity_, created_;
  std::vector<BoundaryEdge> boundary_;
  std::vector<std::uint32_t> vmap_;  // per vertex (+1 slot for the infinite vertex)

  static std::uint64_t key(VertexId a, VertexId b) {
    return a < b ? (std::uint64_t(a) << 32) | b : (std::uint64_t(b) << 32) | a;
  }
  const double* pt(VertexId v) const { return xy_.data() + 2 * std::size_t(v); }

  // Storage (face_triangulation.cpp).
  TriangleId new_tri(VertexId a, VertexId b, VertexId c);
  void free_tri(TriangleId t);
  void link(TriangleId t, int i, TriangleId u, int j);
  VertexId add_vertex(const Vec2& q, GlobalId id);
  void begin_changes();
  void end_changes(Changes* changes);
  void build_from_pending(VertexId apex);
  void insert_vertex(VertexId v, const Location& loc);
  bool cavity_boundary(const double* q, std::uint32_t e, const std::vector<TriangleId>& cavity);
  void fill_cavity(VertexId v, const std::vector<TriangleId>& cavity);
  bool conflict(TriangleId t, const double* q) const;
  Location walk(const double* q, TriangleId start) const;
  TriangleId start_triangle(VertexId hint) const;
  // start_triangle(hint) if the hint is a vertex with a triangle, else the start the grid
  // gives for q (or the last inserted vertex's, whichever vertex is nearer to q).
  TriangleId start_triangle(VertexId hint, const double* q) const;
  std::size_t grid_cell(const double* q) const;
  void grid_add(VertexId v);
  std::uint32_t collect_cavity(const double* q, const Location& loc,
                               std::vector<TriangleId>& cavity) const;
  void reclassify_created();

  // Constraints (face_triangulation_constraints.cpp).
  void trace(VertexId s, const double* q, Trace& out) const;
  void set_edge_bits(TriangleId t, int i, std::uint8_t bits);
  void insert_piece(VertexId a, VertexId b, std::uint8_t bits);
  void restore_delaunay(std::vector<std::pair<VertexId, VertexId>>& stack);
  void flip(TriangleId t, int i);
};

}  // namespace sharpmesh
