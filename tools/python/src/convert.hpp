// Arrays in, arrays out: the PLC handed over by the Python side (sharpmesh/_api.py,
// _plc_arrays) as a PlcInput, a PlcInput as read() returns it, and a TetMesh as the
// arrays of a result. Every call here holds the GIL.
#pragma once

#include "sharpmesh/io/tet_mesh.hpp"
#include "sharpmesh/modules/plc.hpp"
#include "sharpmesh/modules/plc_input.hpp"

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

namespace sharpmesh::python {

// The dict's keys (the Python side has checked their shapes; they are checked again):
//   points (n, 3) float64; facets: an (m, k) int64 array (one polygon per facet) or a
//   list, per facet a list of 1-D int64 arrays (its polygons); facet_markers (m,) int64; facet_holes: a list of (h, 3) float64 arrays
//   (per facet) or None; segments (k, 2) int64; segment_markers (k,) int64; holes (h, 3)
//   float64; regions (r, 5) float64 (x, y, z, attribute, max_volume); source: str; and
//   optionally "lines" (read()'s: the file's own ids and lines of the features, for
//   messages, used where their sizes match the arrays).
// Throws InputError for ids that are negative or do not fit 32 bits, markers that do not
// fit an int, and arrays of the wrong shape.
PlcInput input_from_dict(const pybind11::dict& plc);

// The inverse, for read(): the same keys with "lines", plus "files" (every file the
// reader read).
pybind11::dict input_to_dict(const PlcInput& input);

// The arrays of a mesh: points, tets, tet_regions, boundary_faces, boundary_markers (the
// marker of the input face a triangle lies on), boundary_face_ids (the index of that face
// among the input's facets, -1 for the enclosing box's faces), edges, edge_markers,
// point_kinds, point_owner_dim, point_owner_id, point_markers.
pybind11::dict mesh_to_dict(const TetMesh& mesh, const Plc& plc);

}  // namespace sharpmesh::python
