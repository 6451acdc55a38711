// Step 1b (Rand & Walkington, Section 4): estimate the 1-feature size of every segment.
// A RefinementStage with one level, the subsegments (modules/subsegment_level.hpp):
// encroachment by a 1-feature-size witness p of s, a Delaunay neighbour of an endpoint
// q with |p - q| < |s|, or End Segment Balance; longest first; midpoint splits; all end
// segments at an input vertex split together. Establishes Lemma 4:
// |s| <= sqrt(2) fs_1(s) for every subsegment s.
#pragma once

#include "sharpmesh/modules/refinement_stage.hpp"
#include "sharpmesh/modules/subsegment_level.hpp"

#include <memory>

namespace sharpmesh {

// The options of the paper's Step 1b: 1-feature-size witnesses, balance, common length.
SubsegmentLevelOptions stage1b_level_options();

// RefinementStage "1b" with a SubsegmentLevel of these options (the paper's by default).
std::unique_ptr<Stage> make_stage1b(SubsegmentLevelOptions options = stage1b_level_options());

}  // namespace sharpmesh
