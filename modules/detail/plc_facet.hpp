// One TetGen facet -> one Plc face (implementation detail of Plc::build).
//
// A facet is a list of polygons (1 vertex: an isolated point, 2: a segment, >= 3: a closed
// polygon) and hole points, all coplanar. Its region is the union of the bounded regions
// of the planar arrangement of its polygon edges, minus every region that contains a hole
// point. It is computed exactly in the projection that drops the largest component of the
// facet's normal: a constrained triangulation of the facet's vertices and edges (exact
// orient2d on input coordinates), whose triangles are grouped into the regions of the
// arrangement by flood fill across unconstrained edges.
#pragma once

#include "sharpmesh/modules/plc.hpp"

#include <array>
#include <optional>
#include <vector>

namespace sharpmesh::detail {

struct FacetFace {
  // All distinct edges of the facet's polygons (a < b), in polygon order. Each becomes a
  // Plc segment, whether or not it bounds or lies in the region.
  std::vector<std::array<Index, 2>> edges;
  bool has_face = false;  // false: the facet has no polygon of >= 3 vertices
  std::vector<std::vector<Index>> loops;
  std::vector<std::array<Index, 2>> boundary_edges;  // a < b
  std::vector<std::array<Index, 2>> interior_edges;  // a < b
  std::vector<Index> isolated_points;
  std::vector<Index> vertices;  // sorted
  std::vector<std::array<Index, 3>> triangles;
  Vec3 origin = Vec3::Zero(), u = Vec3::UnitX(), v = Vec3::UnitY(), normal = Vec3::UnitZ();
};

// Builds the face of facet `index` of `input` (whose points are already known finite and
// distinct, and whose polygon ids are in range). `planarity_tolerance` is absolute.
// Throws InputError naming the facet, its line, the vertices and the measured quantity.
// `scale_exponent`: the input's points are the file's times 2^scale_exponent (messages
// give lengths and points in the file's units).
FacetFace build_facet(const PlcInput& input, std::size_t index, double planarity_tolerance,
                      int scale_exponent = 0);

}  // namespace sharpmesh::detail
