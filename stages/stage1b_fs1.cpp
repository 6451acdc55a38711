#include "sharpmesh/stages/stage1b_fs1.hpp"

namespace sharpmesh {

SubsegmentLevelOptions stage1b_level_options() {
  SubsegmentLevelOptions o;
  o.witnesses = WitnessRule::fs1;
  o.end_segment_balance = true;
  o.common_end_length = true;
  return o;
}

std::unique_ptr<Stage> make_stage1b(SubsegmentLevelOptions options) {
  std::vector<std::unique_ptr<RefinementLevel>> levels;
  levels.push_back(std::make_unique<SubsegmentLevel>(options));
  return std::make_unique<RefinementStage>("1b", std::move(levels));
}

}  // namespace sharpmesh
