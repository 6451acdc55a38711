// Step 2a (Rand & Walkington, Section 4): split every subsegment into `parts` equal
// parts -- 4 in the paper's algorithm, which gives Lemma 5 (|s| <= fs_1(s) / (2 sqrt 2),
// except for the non-end pieces of a former end segment, whose 1-mesh feature size can
// be much smaller than the parent's 1-local feature size), or 2, the practical variant of
// its Section 5. Box segments are split too: they take part in every refinement step.
#pragma once

#include "sharpmesh/modules/segment_pass.hpp"

#include <memory>

namespace sharpmesh {

class Stage2aSplit : public SegmentPass {
 public:
  // parts: 2 or 4 (std::invalid_argument otherwise).
  explicit Stage2aSplit(int parts = 4);
  std::string_view name() const override { return "2a"; }
  int parts() const { return parts_; }

 protected:
  void points_for(const MeshStore& store, Index segment,
                  std::vector<PointRequest>& out) const override;

 private:
  int parts_;
};

std::unique_ptr<Stage> make_stage2a(int parts = 4);

}  // namespace sharpmesh
