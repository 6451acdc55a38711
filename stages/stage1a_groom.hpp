// Step 1a (Rand & Walkington, Section 4): grooming. Every input segment is split at
// distance N(q)/3 from each of its endpoints q, N(q) being the distance from q to its
// nearest Delaunay neighbour in the mesh as the step starts (the Step 0 mesh). This makes
// every end segment conform: its diametral ball lies in the ball of radius N(q)/3 about
// q, which no other point reaches. Box segments are not groomed: their Step 0 midpoints
// already split them, and the paper's Table 1 count (5850 = 1582 + 2 x 2134) adds
// exactly two points per input segment.
#pragma once

#include "sharpmesh/modules/segment_pass.hpp"

#include <memory>

namespace sharpmesh {

class Stage1aGroom : public SegmentPass {
 public:
  std::string_view name() const override { return "1a"; }

 protected:
  bool visits(const MeshStore& store, Index segment) const override;
  void points_for(const MeshStore& store, Index segment,
                  std::vector<PointRequest>& out) const override;
};

std::unique_ptr<Stage> make_stage1a();

}  // namespace sharpmesh
