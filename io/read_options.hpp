// Options of the input readers (read_input and the surface readers).
#pragma once

namespace sharpmesh {

struct ReadOptions {
  // Surface inputs (.off, .stl, .obj, .mesh): merge edge-adjacent, exactly coplanar faces
  // with the same marker into one facet whose polygons are the boundary loops of the
  // merged region (outer loop, hole loops with a hole point each). Interior edges and
  // vertices of a merged region disappear. Off: every input face is its own facet.
  // Either way identical vertices are welded and zero-area faces dropped.
  bool merge_coplanar = true;
};

}  // namespace sharpmesh
