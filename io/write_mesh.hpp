// Writing an output mesh in several formats at once (the tool's --format list).
//
// Format names and the files they write (layouts in docs/formats.md, "Output formats"):
//   "node"  PREFIX.node, PREFIX.ele, PREFIX.face, PREFIX.edge  (TetGen, io/write_tetgen.hpp)
//   "vtu"   PREFIX.vtu                                         (VTK XML, io/write_vtu.hpp)
//   "mesh"  PREFIX.mesh                                        (Medit, io/write_medit.hpp)
//   "msh"   PREFIX.msh                                         (gmsh 4.1, io/write_gmsh.hpp)
//
// Failure safety (every file writer of io/ gives it): no target file is ever left
// half-written. Each file is written to a temporary file in the same directory, synced and
// renamed over the target (io/atomic_file.hpp). The files of one call (all formats asked
// for) form one set: every file's content is written completely before the first one is
// renamed into place, so a failure while writing — a full disk, a missing directory, an
// exception — leaves every earlier file of that name untouched and removes the
// temporaries. Only a failure of the last sync/rename steps themselves, after some files of
// the set were already renamed, can leave a mix of new and old files; the error is thrown
// all the same.
//
// Errors: a malformed TetMesh -> std::invalid_argument (validate(), before any file is
// touched); an unknown format name -> std::invalid_argument; a file that cannot be
// written (missing directory, permissions, disk full, a directory in the way) ->
// std::system_error, a std::runtime_error whose message names the file and the OS error.
#pragma once

#include "sharpmesh/io/tet_mesh.hpp"

#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace sharpmesh {

// The format names write_mesh accepts, in the order above.
std::span<const std::string_view> mesh_formats();

// The files write_mesh(mesh, prefix, formats) would write, in order (no file touched).
// Throws std::invalid_argument for an unknown format name.
std::vector<std::string> mesh_files(const std::string& prefix,
                                    const std::vector<std::string>& formats);

// Writes every format listed (duplicates count once; an empty list writes nothing) and
// returns the paths written, in the order of mesh_files().
std::vector<std::string> write_mesh(const TetMesh& mesh, const std::string& prefix,
                                    const std::vector<std::string>& formats);

}  // namespace sharpmesh
