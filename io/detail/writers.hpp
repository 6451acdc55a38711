// Internal to the writers (not installed): each format adds its files to a WriteSet.
// The mesh must have been validated; the bodies refer to it until the set is committed.
#pragma once

#include "sharpmesh/io/detail/write_set.hpp"
#include "sharpmesh/io/tet_mesh.hpp"

#include <string>

namespace sharpmesh::detail {

void add_tetgen(WriteSet& set, const TetMesh& mesh, const std::string& prefix);
void add_vtu(WriteSet& set, const TetMesh& mesh, const std::string& path);
void add_medit(WriteSet& set, const TetMesh& mesh, const std::string& path);
void add_gmsh(WriteSet& set, const TetMesh& mesh, const std::string& path);

}  // namespace sharpmesh::detail
