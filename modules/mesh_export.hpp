// Reading the output's boundary entities off the store's 3D mesh: the mesh edges that
// are subsegments and the mesh triangles that lie on input faces. Writers (io/) and the
// tool turn these into their own formats; the store itself knows no file format.
#pragma once

#include "sharpmesh/modules/mesh_store.hpp"

#include <array>
#include <vector>

namespace sharpmesh {

struct MeshEdgeOnSegment {
  std::array<Index, 2> v{};
  Index segment = kNoIndex;
};

struct MeshTriangleOnFace {
  std::array<Index, 3> v{};
  Index face = kNoIndex;
};

// Every subsegment that is an edge of the 3D mesh (all of them once the mesh conforms;
// after Step 1a at least the end segments), in segment order.
std::vector<MeshEdgeOnSegment> mesh_subsegment_edges(const MeshStore& store);

// Every triangle of the 3D mesh lying on an input face: its three vertices lie on the
// face f (by their owners: a vertex of f, a segment of f, or f itself) and its centroid
// lies in f (in one of the Plc's triangles of f, tested in f's frame with exact 2D
// orientation on the projected coordinates). Box faces included. Before the mesh
// conforms (Step 3), a face is only partly covered by such triangles.
std::vector<MeshTriangleOnFace> mesh_face_triangles(const MeshStore& store);

}  // namespace sharpmesh
