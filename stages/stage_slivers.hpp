// The sliver stage (after Step 3 and coarsening; not one of the paper's steps). First, with
// SliverOptions::move, each Steiner vertex of the volume at a sliver is moved off it where
// the point stays inside its old star, out of every collar simplex's circumball, every
// subsegment and face triangle at its new neighbours stays a mesh simplex, and every tet
// that changed is within kappa and less flat than the old star's flattest (a rejected move
// is undone exactly). Then Step 3's levels again,
// with the tetrahedra level also splitting slivers -- tets of ratio <= kappa with a
// dihedral angle below SliverOptions::min_dihedral (QualityOptions::sliver_angle) -- at
// their circumcenter, through the same chain: a circumcenter that encroaches a subsegment
// or a face triangle splits those instead, one in the circumball of a collar simplex is
// rejected (slivers near the collar stay, as Theorem 4's bad tets do), one outside the
// domain is skipped. Every insertion is a Step 3 insertion, so the mesh stays the
// conforming Delaunay tetrahedralization of its points with Theorem 4 holding; the stage
// only removes flat tets the quality bound does not see (a sliver's four nearly
// cocircular vertices give it a small radius-edge ratio). Splitting slivers has no
// termination proof: the stage stops proposing them once it has inserted
// SliverOptions::budget x the vertices at its start + 64 vertices (then drains the lower
// levels, as ever).
#pragma once

#include "sharpmesh/modules/options.hpp"
#include "sharpmesh/modules/stage.hpp"

#include <memory>

namespace sharpmesh {

// RefinementStage "slivers" with make_stage3_levels(quality) but the tet level's
// sliver_angle = slivers.min_dihedral; its budget is fixed when the stage starts. Throws
// InputError for options that validate(MeshOptions) refuses.
std::unique_ptr<Stage> make_sliver_stage(const QualityOptions& quality = {},
                                         const SliverOptions& slivers = {});

}  // namespace sharpmesh
