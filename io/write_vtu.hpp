// VTK XML UnstructuredGrid (.vtu) for ParaView, VisIt, meshio and VTK.
//
// Layout (docs/formats.md, "Output formats"): XML header, file version 1.0,
// byte_order="LittleEndian", header_type="UInt64", every DataArray format="appended"
// into one <AppendedData encoding="raw"> block (each array: a UInt64 byte count, then the
// bytes; DataArray offsets count from the byte after the '_' marker). One piece, the
// tetrahedra only, cell type 10 (VTK_TETRA), vertices in TetMesh's right-handed order:
//  Points        Float64 x 3
//  Cells         connectivity Int64, offsets Int64, types UInt8
//  CellData      region Int32 (TetMesh::tet_region), quality Float64 (tet_quality)
//  PointData     owner_dim Int8, owner_id Int32, kind Int8, marker Int32
// Optional arrays are written only when the mesh has them. Coordinates are stored as the
// exact doubles.
#pragma once

#include "sharpmesh/io/tet_mesh.hpp"

#include <ostream>
#include <string>

namespace sharpmesh {

// Writes the file's content to a (binary-mode) stream. Validates the mesh first
// (std::invalid_argument); throws std::runtime_error when the stream fails.
void write_vtu(std::ostream& os, const TetMesh& mesh);

// Writes PATH (conventionally PREFIX.vtu), atomically (io/write_mesh.hpp).
void write_vtu(const TetMesh& mesh, const std::string& path);

}  // namespace sharpmesh
