// Whether an input encloses volume, decided from the PLC alone, before any meshing: the
// tool and the default pipeline refine and write only the enclosed domain when there is
// one (the paper meshes its whole enclosing box; docs/pipeline.md, "The domain").
//
// The faces (box faces excluded), triangulated by Plc::face_triangles (constrained by
// their loops and interior segments, so every input segment in a face is a triangle
// edge), form a 2-complex K. The bounded components of the complement of K are as many as
// the rank of its second homology (Alexander duality). We peel K: a triangle with a free
// edge (an edge of no other remaining triangle) is removed, again and again. Each removal
// is an elementary collapse, which keeps the homotopy type; so if everything peels away,
// K collapses onto a graph, has no second homology, and encloses nothing. What remains,
// the core, has every edge in two or more triangles: closed surfaces, the interface
// faces between regions, fins between them. A core that encloses nothing (a contractible
// 2-complex without free edges, such as Bing's house) is possible in principle but not
// among the inputs meshed in practice; the refinement treats that case correctly anyway
// (QualityOptions::skip_exterior refines everything when no region is enclosed).
#pragma once

#include "sharpmesh/modules/plc.hpp"

#include <cstddef>

namespace sharpmesh {

struct Enclosure {
  std::size_t triangles = 0;  // face triangles of the input faces
  std::size_t core = 0;       // left after peeling
  bool encloses_volume() const { return core > 0; }
};

// Peels the input faces of `plc` (O(number of face triangles)).
Enclosure enclosure(const Plc& plc);

}  // namespace sharpmesh
