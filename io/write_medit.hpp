// Medit / INRIA .mesh (ASCII), as read by MMG, Medit, meshio and gmsh.
//
// Layout (docs/formats.md, "Output formats"):
//   MeshVersionFormatted 2      (double precision coordinates)
//   Dimension 3
//   Vertices    <n>, then "x y z ref"     ref = TetMesh::point_marker, or 0 without it
//   Edges       <k>, then "a b ref"       ref = TetMesh::Edge::marker
//   Triangles   <k>, then "a b c ref"     ref = TetMesh::Face::marker
//   Tetrahedra  <m>, then "a b c d ref"   ref = TetMesh::tet_region, or 0 without it
//   End
// Vertex references are 1-based; tetrahedra keep TetMesh's right-handed order (positive
// volume, as MMG expects). Sections without entries are left out. Coordinates use the
// shortest decimal form that reads back to the same double.
#pragma once

#include "sharpmesh/io/tet_mesh.hpp"

#include <ostream>
#include <string>

namespace sharpmesh {

// Writes the file's content to a stream. Validates the mesh first (std::invalid_argument);
// throws std::runtime_error when the stream fails.
void write_medit(std::ostream& os, const TetMesh& mesh);

// Writes PATH (conventionally PREFIX.mesh), atomically (io/write_mesh.hpp).
void write_medit(const TetMesh& mesh, const std::string& path);

}  // namespace sharpmesh
