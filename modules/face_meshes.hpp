// The face meshes of the mesh-hierarchy store (Rand & Walkington, Section 4: "independent
// Delaunay meshes for each of the input features are maintained"; docs/architecture.md,
// "The mesh-hierarchy store"): one FaceTriangulation per input face, box faces included,
// in the face's own frame (PlcFace::origin, u, v). Each face mesh holds the face's Plc vertices, the chain
// vertices of its boundary and interior segments and the vertices constructed inside the
// face; its constraints are the subsegments of those segments (boundary segments as
// boundary constraints, interior segments as interior ones), tagged with the segment id;
// the face-mesh vertices carry the 3D mesh vertex id as their global id.
//
// The store owns the face meshes and keeps them in step with every insertion
// (MeshStore::insert / insert_batch): they are built once every Plc vertex is in the 3D
// mesh (Step 0), then a point on a segment splits that segment's constraint in every face
// mesh containing the segment, and a point constructed inside a face is inserted into that
// face's mesh, before the insertion returns (the paper's partial order).
#pragma once

#include "sharpmesh/kernels/face_triangulation.hpp"
#include "sharpmesh/modules/plc.hpp"

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace sharpmesh {

class MeshStore;

// A triangle of a face mesh: the face it belongs to and its (stable) handle there.
struct FaceTriangleRef {
  Index face = kNoIndex;
  FaceTriangulation::TriangleHandle handle;
  friend bool operator==(const FaceTriangleRef&, const FaceTriangleRef&) = default;
};

class FaceMeshes {
 public:
  using FacePosition = FaceTriangulation::FacePosition;

  // True once build() ran.
  bool built() const { return built_; }
  // Builds every face mesh from the store's current vertices and segment chains. Throws
  // MeshingError naming the face when a face cannot be triangulated in its frame
  // (constraints crossing after projection) or its loops do not bound a region.
  void build(const MeshStore& store);
  // Puts the store's new vertex v into the face meshes containing it (after the store
  // recorded and linked it); the triangles it creates are appended to last_created().
  // Throws MeshingError naming the face if the face mesh refuses the point.
  void inserted(const MeshStore& store, Index v);
  // Collar segments (MeshStore::add_collar_piece / split_collar_segment): makes edge
  // (a, b) of face f (store vertices of f's mesh) an interior constraint tagged `tag`;
  // throws MeshingError naming the face when it would cross a constraint (nothing
  // modified) or passes exactly through another vertex (the constraint is then a chain).
  void add_collar_constraint(const MeshStore& store, Index f, Index a, Index b,
                             std::uint32_t tag);
  // Splits the collar constraint (a, b) of face f at the new point p with global id v (the
  // store vertex it will be); its triangles are appended to last_created(). Throws
  // MeshingError naming the face when the split is impossible (nothing modified).
  void split_collar_constraint(const MeshStore& store, Index f, Index a, Index b,
                               const Vec3& p, Index v);
  // Empties last_created() (the store calls it when an insertion call begins).
  void clear_created() { last_created_.clear(); }

  std::size_t size() const { return meshes_.size(); }
  const FaceTriangulation& mesh(Index f) const { return meshes_[f]; }

  // The faces whose mesh contains store vertex v: the faces of a Plc vertex, the faces
  // containing a segment vertex's segment, a face vertex's face; none for the volume.
  void faces_of_vertex(const MeshStore& store, Index v, std::vector<Index>& out) const;
  // Whether store vertex v lies on face f (is a vertex of f's mesh). O(1).
  bool on_face(const MeshStore& store, Index v, Index f) const;
  // The triangles inside their face incident to store vertex v, over all its faces
  // (appended).
  void triangles_at(const MeshStore& store, Index v, std::vector<FaceTriangleRef>& out) const;
  // The triangles inside their face whose corners are store vertices a, b, c (in any
  // order), over the faces holding all three (appended; none when no face mesh has that
  // triangle). Costs one star of a in each such face.
  void find_triangles(const MeshStore& store, Index a, Index b, Index c,
                      std::vector<FaceTriangleRef>& out) const;
  // Exact position of p (projected into f's frame) relative to face f.
  FacePosition position(Index f, const Vec3& p) const { return meshes_[f].face_position(p); }
  bool is_alive(const FaceTriangleRef& t) const {
    return t.face < meshes_.size() && meshes_[t.face].is_alive(t.handle);
  }
  // Store vertex ids of a live triangle's corners.
  std::array<Index, 3> corners(const FaceTriangleRef& t) const;

  // The triangles inside their face created by the store's last insertion call
  // (MeshStore::insert or insert_batch), so refinement levels can queue them; some may
  // have been destroyed again by later points of the same batch (check is_alive).
  const std::vector<FaceTriangleRef>& last_created() const { return last_created_; }

  // Throws std::logic_error saying which face mesh is invalid (is_valid: orientation,
  // constrained Delaunay property, classification) or disagrees with the store (a
  // subsegment that is not a constraint, a vertex missing).
  void check(const MeshStore& store) const;

 private:
  void note_created(Index f, const FaceTriangulation::Changes& changes);
  // Face-mesh vertices of collar segment (a, b) of face f (std::logic_error if missing).
  std::pair<FaceTriangulation::VertexId, FaceTriangulation::VertexId> collar_ends(
      const MeshStore& store, Index f, Index a, Index b) const;

  bool built_ = false;
  std::vector<FaceTriangulation> meshes_;
  std::vector<FaceTriangleRef> last_created_;
  FaceTriangulation::Changes changes_;
};

}  // namespace sharpmesh
