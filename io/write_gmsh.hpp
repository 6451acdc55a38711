// gmsh MSH 4.1, ASCII (gmsh >= 4.2, meshio, and every MSH 4.1 reader).
//
// Layout (docs/formats.md, "Output formats"):
//  $MeshFormat     "4.1 0 8"
//  $PhysicalNames  one physical group per distinct value:
//                    dim 3 "region_<r>"  per region r (TetMesh::tet_region; 0 without it)
//                    dim 2 "face_<m>"    per face marker m (TetMesh::Face::marker)
//                    dim 1 "segment_<m>" per edge marker m (TetMesh::Edge::marker)
//                  Physical tags are 1, 2, ... per dimension in increasing order of the
//                  value, because gmsh needs positive tags; the name carries the value.
//  $Entities       one volume / surface / curve entity per physical group, entity tag =
//                  physical tag, bounding box of its elements, no bounding entities; one
//                  point entity (no physical group) per vertex that is in no element.
//  $Nodes          node tag = TetMesh point index + 1. Each node is classified on the
//                  entity of the lowest-dimensional element containing it (the first
//                  such edge, else face, else tet, in TetMesh order), blocks by entity.
//  $Elements       element tags 1, 2, ...: lines (type 1) per curve, then triangles
//                  (type 2) per surface, then tetrahedra (type 4, TetMesh's right-handed
//                  order, as gmsh expects) per volume.
// Coordinates use the shortest decimal form that reads back to the same double.
#pragma once

#include "sharpmesh/io/tet_mesh.hpp"

#include <ostream>
#include <string>

namespace sharpmesh {

// Writes the file's content to a stream. Validates the mesh first (std::invalid_argument);
// throws std::runtime_error when the stream fails.
void write_gmsh(std::ostream& os, const TetMesh& mesh);

// Writes PATH (conventionally PREFIX.msh), atomically (io/write_mesh.hpp).
void write_gmsh(const TetMesh& mesh, const std::string& path);

}  // namespace sharpmesh
