// Writing a validated Plc as a TetGen .poly file (sharpmesh convert; see docs/formats.md).
//
// The file holds what sharpmesh would mesh, without the enclosing box (Plc::build adds
// the box again when the file is read back): the input points (1-based, coordinates with
// 17 significant digits, which round-trip exactly), one facet per face with its loops as
// polygons, its interior segments as 2-vertex polygons and its isolated points as
// 1-vertex polygons, a hole point strictly inside each hole loop (checked exactly),
// standalone segments as facets of one 2-vertex polygon, and the volume hole and region
// lists. Segment markers are not representable in .poly and are not written.
#pragma once

#include "sharpmesh/modules/plc.hpp"

#include <ostream>
#include <string>

namespace sharpmesh {

// Writes `plc` to `path` atomically (a temporary file renamed into place: a failure never
// leaves a half-written file over a good one). Throws std::system_error on I/O failure.
void write_poly(const Plc& plc, const std::string& path);

// Writes the same text to a stream.
void write_poly(const Plc& plc, std::ostream& out);

}  // namespace sharpmesh
