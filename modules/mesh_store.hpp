// The mesh-hierarchy store (docs/architecture.md, "The mesh-hierarchy store"):
// the input Plc, the one 3D Delaunay tetrahedralization of all points, a record per
// vertex (owner feature, kind, inserting stage), the segment chains, and per face the
// vertices inside it, the face meshes and the collar records.
//
// Insertion goes through the store, never around it. Every insertion puts the point into
// every mesh that contains it (3D mesh, its segment chain, and every face mesh containing
// its segment or, for a point constructed in a face, that face's mesh) before it returns: the paper's partial order,
// "forced insertions before simplex splits" (Rand & Walkington, Section 4). The owner of
// a new vertex comes from the construction (the caller says which feature the point was
// constructed on), never from a geometric test on the rounded coordinates.
//
// Vertex ids are the Delaunay3 vertex ids: 0..num_vertices()-1 in insertion order.
#pragma once

#include "sharpmesh/kernels/delaunay3.hpp"
#include "sharpmesh/modules/collar.hpp"
#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/face_meshes.hpp"
#include "sharpmesh/modules/plc.hpp"

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace sharpmesh {

// How a vertex came to be.
enum class VertexKind : std::uint8_t {
  input = 0,    // a vertex of the input PLC
  box = 1,      // a point of the enclosing box (its 8 corners and the Step 0 points on it)
  steiner = 2,  // inserted by refinement
  collar = 3,   // a collar point (Step 2c, and collar splits in Step 3)
};

std::string_view to_string(VertexKind kind);

struct VertexRecord {
  // The lowest-dimensional input feature containing the vertex: a Plc vertex, segment,
  // face, or the volume.
  FeatureRef owner;
  VertexKind kind = VertexKind::steiner;
  std::uint8_t stage = 0;  // index into MeshStore::stage_names()
  // Owner is a segment: the vertex is a + t (b - a), 0 < t < 1, with a, b the segment's
  // endpoints (the chain is ordered by t). Otherwise 0.
  double t = 0;
};

// A subsegment: two consecutive vertices of a segment chain, `a` before `b` (from the
// segment's endpoint a towards its endpoint b).
struct Subsegment {
  Index segment = kNoIndex;
  Index a = kNoIndex;
  Index b = kNoIndex;
  friend bool operator==(const Subsegment&, const Subsegment&) = default;
};

// A point to insert, with the feature it was constructed on.
struct PointRequest {
  // Where the point lies: {vertex, v} inserts Plc vertex v (Step 0 only); {segment, s}
  // the point a + t (b - a) of segment s, computed by the store from `t`; {face, f} the
  // point `point`, constructed inside face f; {volume} the point `point`.
  FeatureRef owner;
  double t = 0;             // segment owners: the parameter, strictly inside (0, 1)
  Vec3 point = Vec3::Zero();  // face and volume owners
  VertexKind kind = VertexKind::steiner;
  // A vertex near the point, where the Delaunay walk starts (kNoIndex: the last inserted
  // vertex). For segment owners: a chain vertex at or before t, where the search for the
  // point's place in the chain starts (kNoIndex: the segment's endpoint a).
  Index hint = kNoIndex;

  static PointRequest plc_vertex(Index v);
  static PointRequest on_segment(Index segment, double t, VertexKind kind = VertexKind::steiner,
                                 Index hint = kNoIndex);
  static PointRequest on_face(Index face, const Vec3& p, VertexKind kind = VertexKind::steiner,
                              Index hint = kNoIndex);
  static PointRequest in_volume(const Vec3& p, VertexKind kind = VertexKind::steiner,
                                Index hint = kNoIndex);
};

// What one insertion did: the new vertex and the vertices that became its Delaunay
// neighbours (sorted), so stages can requeue what may have changed.
struct Insertion {
  Index vertex = kNoIndex;
  std::vector<Index> new_neighbors;
};

// The vertex limit was reached (PipelineOptions::max_vertices). Thrown before anything
// is inserted, so the store holds a consistent partial mesh.
class VertexLimitError : public MeshingError {
 public:
  VertexLimitError(std::string stage, std::size_t limit, std::size_t vertices,
                   std::size_t requested);
  const std::string& stage() const { return stage_; }
  std::size_t limit() const { return limit_; }

 private:
  std::string stage_;
  std::size_t limit_;
};

// Per input face: the vertices constructed inside it (owner == the face). The face's 2D
// Delaunay mesh is in FaceMeshes, its collar pieces in CollarRecords.
struct FaceRecord {
  std::vector<Index> vertices;         // owner == this face, in insertion order
  std::vector<Index> collar_vertices;  // those of kind collar
};

class MeshStore {
 public:
  explicit MeshStore(Plc plc);
  MeshStore(const MeshStore&) = delete;
  MeshStore& operator=(const MeshStore&) = delete;
  MeshStore(MeshStore&&) noexcept = default;
  MeshStore& operator=(MeshStore&&) noexcept = default;

  const Plc& plc() const { return plc_; }
  // The 3D mesh, read-only (insertion only through the store).
  const Delaunay3& delaunay() const { return delaunay_; }

  // --- Stages (set by the runner) ------------------------------------------------------
  // Starts recording insertions as done by stage `name` (max 255 stages per store).
  void begin_stage(std::string_view name);
  // Names of the stages begun so far; index 0 is "" (insertions before any stage).
  std::span<const std::string> stage_names() const { return stage_names_; }
  std::string_view current_stage() const { return stage_names_[current_stage_]; }
  // 0: no limit. See PipelineOptions::max_vertices.
  void set_vertex_limit(std::size_t max_vertices) { vertex_limit_ = max_vertices; }
  std::size_t vertex_limit() const { return vertex_limit_; }

  // --- Insertion -----------------------------------------------------------------------
  // Inserts one point into the 3D mesh, its segment chain and its face's vertex list,
  // and reports its new Delaunay neighbours. Throws VertexLimitError at the limit, and
  // MeshingError (nothing modified) when a segment point does not fall strictly between
  // its chain neighbours or rounds onto one of them ("cannot split further in double
  // precision"), or when the point duplicates an existing vertex.
  Insertion insert(const PointRequest& request);
  // The same, with the request point's conflict region (Delaunay3::conflict_region on the
  // current mesh, computed by the caller since the last change): the cavity is not
  // searched again.
  Insertion insert(const PointRequest& request, const Delaunay3::ConflictRegion& region);
  Insertion insert_on_segment(Index segment, double t, VertexKind kind = VertexKind::steiner,
                              Index hint = kNoIndex) {
    return insert(PointRequest::on_segment(segment, t, kind, hint));
  }
  Insertion insert_on_face(Index face, const Vec3& p, VertexKind kind = VertexKind::steiner) {
    return insert(PointRequest::on_face(face, p, kind));
  }
  Insertion insert_in_volume(const Vec3& p, VertexKind kind = VertexKind::steiner) {
    return insert(PointRequest::in_volume(p, kind));
  }
  // Inserts many points at once in BRIO/Hilbert order (much faster than one by one) and
  // returns their vertex ids in request order. The resulting mesh and records do not
  // depend on the order of `requests` except through vertex numbering. All checks are
  // made before anything is inserted (same errors as insert()), except that a point
  // equal to an existing vertex is detected by the 3D mesh: the others are then
  // inserted and recorded, and MeshingError names the duplicate. Plc vertices of the
  // batch are inserted first, as a batch of their own, so that the batch's segment
  // points may have them as endpoints (the checks of the other points then follow).
  std::vector<Index> insert_batch(std::span<const PointRequest> requests);
  // The point a request denotes (a Plc vertex; a + t (b - a) for a segment owner, computed
  // from the Plc endpoints exactly as insertion does; `point` otherwise).
  Vec3 request_point(const PointRequest& r) const;

  // --- Vertices ------------------------------------------------------------------------
  std::size_t num_vertices() const { return records_.size(); }
  const VertexRecord& vertex(Index v) const { return records_[v]; }
  Vec3 point(Index v) const { return delaunay_.point(v); }
  // The mesh vertex of Plc vertex pv, or kNoIndex while it is not inserted.
  Index mesh_vertex(Index plc_vertex) const { return plc_to_mesh_[plc_vertex]; }
  // True for vertices owned by a Plc vertex (input vertices and box corners): the
  // paper's "input points", the endpoints that make a subsegment an end segment.
  bool is_plc_vertex(Index v) const { return records_[v].owner.dim == FeatureDim::vertex; }

  // Delaunay neighbours of v in the 3D mesh (finite, sorted).
  void neighbors(Index v, std::vector<Index>& out) const { delaunay_.neighbors(v, out); }
  // The vertices that would become Delaunay neighbours of p if it were inserted (the
  // vertices of its conflict region; nothing is modified). Safe to call concurrently.
  void prospective_neighbors(const Vec3& p, std::vector<Index>& out,
                             Index hint = kNoIndex) const;
  // Current feature size N(v): the distance from v to its nearest Delaunay neighbour,
  // i.e. to the nearest other vertex (the paper's Definition 2: the distance to the
  // second nearest point of P' counting v itself -- the same number for a vertex).
  double current_feature_size(Index v) const;

  // --- Segment chains ------------------------------------------------------------------
  // Mesh vertices of segment s's endpoints a and b (kNoIndex before Step 0).
  Index segment_start(Index s) const { return plc_to_mesh_[plc_.segment(s).a]; }
  Index segment_end(Index s) const { return plc_to_mesh_[plc_.segment(s).b]; }
  // The vertex after v along segment s (towards b), or kNoIndex when v is b. v must be
  // a vertex of s's chain (its endpoints or a vertex owned by s). O(1).
  Index next_on_segment(Index s, Index v) const;
  // The vertex before v along s (towards a), or kNoIndex when v is a. O(1).
  Index prev_on_segment(Index s, Index v) const;
  // The parameter of chain vertex v along s (0 at a, 1 at b).
  double parameter(Index s, Index v) const;
  // Number of vertices strictly inside segment s.
  std::size_t num_interior_vertices(Index s) const { return chains_[s].count; }
  // True when s.a and s.b are consecutive on s.segment's chain (the subsegment still
  // exists). O(1).
  bool is_subsegment(const Subsegment& s) const {
    return s.a != kNoIndex && next_on_segment(s.segment, s.a) == s.b;
  }
  // The subsegments of segment s, in chain order (cleared first).
  void subsegments(Index s, std::vector<Subsegment>& out) const;
  // The subsegments having v as an endpoint (appended): two for a vertex inside a
  // segment, one per incident segment for a Plc vertex, none otherwise.
  void subsegments_at(Index v, std::vector<Subsegment>& out) const;
  // The subsegment of segment s that has Plc vertex endpoint `plc_vertex` (a or b of s).
  Subsegment end_subsegment(Index s, Index plc_vertex) const;
  // End segment (Definition 1): at least one endpoint is a Plc vertex.
  bool is_end(const Subsegment& s) const { return is_plc_vertex(s.a) || is_plc_vertex(s.b); }
  double length(const Subsegment& s) const { return (point(s.b) - point(s.a)).norm(); }

  // --- Witnesses (Definition 3), O(1) from owners and Plc incidence --------------------
  // p is a 1-feature-size witness for subsegment s: p lies on an input vertex or input
  // segment that is disjoint from s (the subsegment, as the paper defines it: a point on
  // a segment meeting s's segment at an input vertex witnesses the subsegments away from
  // that vertex, and an input vertex witnesses every subsegment not ending at it).
  bool is_fs1_witness(Index p, const Subsegment& s) const;
  // p is a local-feature-size witness for s: p lies on an input feature disjoint from
  // some input feature containing s (s's segment, or a face containing that segment).
  bool is_lfs_witness(Index p, const Subsegment& s) const;

  // --- Faces ---------------------------------------------------------------------------
  const FaceRecord& face_record(Index f) const { return faces_[f]; }
  // The face meshes (modules/face_meshes.hpp), one per input face, box faces included:
  // built as soon as every Plc vertex is in the 3D mesh (Step 0), then updated by every
  // insertion. Face triangles incident to a vertex: face_meshes().triangles_at; whether
  // a point lies inside a face: face_meshes().position; a face triangle's face: its
  // FaceTriangleRef::face.
  const FaceMeshes& face_meshes() const { return face_meshes_; }

  // --- Collar (Step 2c and Step 3; modules/collar.hpp) ----------------------------------
  const CollarRecords& collar() const { return collar_; }
  // Records where the collar is placed (Step 2c's policy): one flag per Plc segment and
  // per Plc vertex (std::invalid_argument on other sizes).
  void set_collar_placement(std::vector<std::uint8_t> collared_segments,
                            std::vector<std::uint8_t> collared_vertices);
  // Adds a collar piece (see CollarPiece) whose vertices are all in the store already and
  // lie on piece.face (collar points owned by the face, chain vertices of its segments, its
  // Plc vertices). Each chain edge becomes an interior constraint of the face mesh;
  // piece.disks, when empty, is set to the chain edges' diametral disks. Throws
  // MeshingError naming the face and the vertices when a chain edge cannot be a
  // constraint (it would cross one), and std::invalid_argument on a malformed piece.
  // Returns the piece id.
  Index add_collar_piece(CollarPiece piece);
  // The point split_collar_segment(s) inserts: the midpoint of a strip's collar segment;
  // for a sector, the point of its circle (centre base_a, the piece's radius) halfway in
  // angle between the segment's endpoints (the arc midpoint).
  Vec3 collar_split_point(const CollarSegmentRef& s) const;
  // Splits collar segment s at collar_split_point(s): inserts the point (owner: the
  // piece's face, kind collar) into the 3D mesh and into the face mesh as the split of the
  // chain edge's constraint, updates the piece's chain and gives the two children their
  // protecting disks (child_disk). Same errors as insert(); nothing is modified on error.
  Insertion split_collar_segment(const CollarSegmentRef& s);

  // Step 2c's practical variant ("a blank copy of the input PLC plus all segment
  // vertices", Rand & Walkington Section 5): discards every vertex owned by a face or the
  // volume except the box points (VertexKind::box) and rebuilds the 3D mesh and the face
  // meshes from the others. Vertex ids are renumbered densely, kept vertices in their old
  // order; records keep their stage. Requires empty collar records (std::logic_error).
  void discard_face_and_volume_vertices();

  // --- Removal (the coarsening stage, stages/stage_coarsen.hpp) ------------------------
  // Removes v, a Steiner vertex owned by the volume (VertexKind::steiner), from the 3D
  // mesh (Delaunay3::remove: afterwards the tets are those of a fresh Delaunay
  // tetrahedralization of the other points). No chain, face record or face mesh holds
  // such a vertex and every simplex not incident to it stays Delaunay, so each subsegment
  // and face triangle stays a mesh edge and triangle. v's id slot and record stay
  // (is_removed(v) becomes true; later insertions get new ids). Throws
  // std::invalid_argument, changing nothing, for any other vertex or a removed one.
  void remove_volume_vertex(Index v);
  // Moves v, a Steiner vertex owned by the volume, to p (Delaunay3::move: afterwards the
  // tets are those of a fresh Delaunay tetrahedralization of the moved point set). The
  // caller checks that the mesh still conforms (the point may encroach); moving it back
  // restores the mesh exactly. Same std::invalid_argument as remove_volume_vertex, and
  // Delaunay3::move's for a point equal to another vertex.
  void move_volume_vertex(Index v, const Vec3& p);
  bool is_removed(Index v) const { return delaunay_.is_removed(v); }
  // Vertices that exist: num_vertices() (id slots) less the removed ones.
  std::size_t num_alive_vertices() const { return delaunay_.num_alive_vertices(); }

  // --- Checks --------------------------------------------------------------------------
  // Throws std::logic_error saying what is wrong: the 3D mesh is not valid
  // (Delaunay3::is_valid), a record or a chain is inconsistent (order by t, owners,
  // counts, links), a face list is, or a face mesh is invalid (FaceMeshes::check).
  void check_invariants() const;

 private:
  Insertion insert_impl(const PointRequest& request, const Delaunay3::ConflictRegion* region);
  struct Chain {
    Index first = kNoIndex;  // first vertex strictly inside (kNoIndex: none)
    Index last = kNoIndex;
    std::size_t count = 0;
  };
  struct SegmentSlot {  // where a new segment point goes: between `prev` and `next`
    Index prev = kNoIndex, next = kNoIndex;
  };

  void check_limit(std::size_t adding) const;
  // std::invalid_argument naming `what` unless v is an alive Steiner vertex of the volume.
  void check_volume_steiner(Index v, const char* what) const;
  void check_request(const PointRequest& r) const;
  SegmentSlot find_slot(Index s, double t, Index hint) const;
  void check_slot(Index s, double t, const Vec3& p, const SegmentSlot& slot) const;
  void record(Index v, const PointRequest& r);
  void link(Index s, Index v, const SegmentSlot& slot);
  // Puts vertices [first, num_vertices()) into the face meshes (building them once every
  // Plc vertex is inserted).
  void update_face_meshes(Index first);

  Plc plc_;
  Delaunay3 delaunay_;
  std::vector<VertexRecord> records_;
  std::vector<Index> plc_to_mesh_;
  std::vector<Chain> chains_;
  std::vector<Index> chain_prev_, chain_next_;  // per vertex, for segment-owned vertices
  std::vector<FaceRecord> faces_;
  FaceMeshes face_meshes_;
  CollarRecords collar_;
  Index plc_vertices_inserted_ = 0;
  std::vector<std::string> stage_names_{std::string()};
  std::uint8_t current_stage_ = 0;
  std::size_t vertex_limit_ = 0;
};

}  // namespace sharpmesh
