// The output mesh that the writers take (io/write_*.hpp): a plain snapshot of a
// tetrahedral mesh with the markers and vertex records sharpmesh reports, independent of
// the mesh-hierarchy store that produces it.
//
// Conventions shared by every field and every writer:
//  - Vertex ids are 0-based indices into `points`. Each file format's own index base is
//    applied by its writer (1-based in all four formats written).
//  - Tetrahedra are right-handed: for tets[i] = {a, b, c, d} the signed volume
//    det[b-a, c-a, d-a] / 6 is positive, i.e. d lies on the side of the plane abc toward
//    which the normal (b-a) x (c-a) points. In the predicates' (Shewchuk's) convention
//    this is orient3d(a, b, c, d) == Sign::negative. It is the ordering TetGen writes in
//    .ele files and the one VTK (cell type 10), gmsh (element type 4) and Medit expect,
//    so every writer writes the vertices of a tet in the order stored here.
//  - Optional arrays may be empty; an empty optional array is not written. When not
//    empty, an array has exactly one entry per point (point_*) or per tet (tet_*).
//  - Markers (tet_region, Face::marker, Edge::marker, point_marker) are written verbatim
//    where the format stores an integer per entity; their meaning is the producer's (see
//    each field). gmsh needs positive physical tags and maps them (io/write_gmsh.hpp).
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace sharpmesh {

struct TetMesh {
  // How a vertex came to be (the mesh-hierarchy store's vertex kind).
  enum class PointKind : std::int8_t {
    input = 0,    // a point of the input PLC
    box = 1,      // one of the points of the enclosing box
    steiner = 2,  // inserted by refinement (segment, face or volume Steiner point)
    collar = 3,   // a collar point (Step 2c and the collar splits of Step 3)
  };

  // A boundary triangle: a triangle of the mesh lying on an input face.
  struct Face {
    std::array<std::uint32_t, 3> v{};
    int marker = 0;  // the id of the input face containing the triangle
  };

  // A mesh edge lying on an input segment (a subsegment).
  struct Edge {
    std::array<std::uint32_t, 2> v{};
    int marker = 0;  // the id of the input segment containing the edge
  };

  std::vector<Eigen::Vector3d> points;  // vertex coordinates, all finite

  // Tetrahedra as vertex quadruples, right-handed (see above), four distinct vertices.
  std::vector<std::array<std::uint32_t, 4>> tets;

  // Optional, one per tet: region id (the flood-fill region, or the attribute of the
  // input region point that lies in it).
  std::vector<int> tet_region;
  // Optional, one per tet: radius-edge ratio (circumradius / shortest edge length).
  std::vector<double> tet_quality;

  std::vector<Face> faces;  // boundary triangles (may be empty)
  std::vector<Edge> edges;  // subsegments (may be empty)

  // Optional, one per point, both or neither: the vertex's owner, the lowest-dimensional
  // input feature containing it. owner_dim is 0 (input vertex), 1 (segment), 2 (face) or
  // 3 (volume); owner_id is that feature's id in its own numbering (vertex, segment or
  // face id), or -1 for owner_dim 3.
  std::vector<std::int8_t> point_owner_dim;
  std::vector<std::int32_t> point_owner_id;
  // Optional, one per point: how the vertex was created.
  std::vector<PointKind> point_kind;
  // Optional, one per point: TetGen-style boundary marker of the vertex, i.e. the marker
  // of its owner feature (the input vertex, segment or face marker), 0 in the volume.
  // Written as the .node boundary marker column and the Medit vertex reference.
  std::vector<int> point_marker;
};

// Checks what every writer relies on and throws std::invalid_argument naming the first
// offending entity: optional arrays of the wrong length (or owner_dim without owner_id),
// vertex ids out of range or repeated within a tet, face or edge, non-finite coordinates,
// owner_dim outside 0..3, point_kind outside the enumeration. Orientation is not
// checked (the writers do not need it; they never reorder vertices).
void validate(const TetMesh& mesh);

}  // namespace sharpmesh
