// The coarsening stage "coarsen" (after Step 3, before the sliver stage; not one of the
// paper's steps): removes Steiner vertices of the volume that Step 3 no longer needs.
//
// A candidate is a vertex Step 3 (or the sliver stage of an earlier run of the pipeline)
// inserted in the volume: owner the volume, kind steiner -- never an input vertex, a box
// point, a segment or face vertex, or a collar point. Removing it (MeshStore::
// remove_volume_vertex) leaves every simplex not incident to it Delaunay, and no
// subsegment or face triangle is incident to it, so the mesh stays the conforming
// Delaunay tetrahedralization of its points; and a removal only empties diametral balls,
// so no subsegment or face triangle becomes encroached. A removal is made only when every
// tet that would fill the hole (Delaunay3::removal_fill, computed exactly as the removal
// does) has radius-edge ratio <= kappa and the smallest dihedral angle among them is at
// least min(CoarsenOptions::min_dihedral, the smallest among the tets it replaces): the
// tets a removal creates satisfy Theorem 4's bound whether near the collar or not, and
// coarsening makes no slivers. The hole of a vertex inside one region is in that region,
// so the domain's tets stay the domain's.
//
// Order: candidates by decreasing vertex id (the last Step 3 insertions first: the
// circumcenters of the smallest tets); when a vertex goes, its candidate neighbours that
// had been kept are weighed again. Each weighing is exact and sequential, so the result
// does not depend on the number of threads. Terminates: every round removes a vertex or
// empties the queue, and a vertex re-enters it only after a neighbour's removal.
//
// Counters: "candidates", "removed", "kept (quality)", "kept (dihedral)", "weighings".
#pragma once

#include "sharpmesh/modules/options.hpp"
#include "sharpmesh/modules/stage.hpp"

#include <memory>

namespace sharpmesh {

// Throws InputError for options that validate(MeshOptions) refuses.
std::unique_ptr<Stage> make_coarsen_stage(const QualityOptions& quality = {},
                                          const CoarsenOptions& coarsen = {});

}  // namespace sharpmesh
