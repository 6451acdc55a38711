#include "sharpmesh/stages/stage_slivers.hpp"

#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/mesh_store.hpp"
#include "sharpmesh/modules/refinement_stage.hpp"
#include "sharpmesh/stages/stage3_quality.hpp"

#include <cmath>
#include <optional>
#include <string>

namespace sharpmesh {

namespace {

class SliverStage : public Stage {
 public:
  SliverStage(const QualityOptions& quality, const SliverOptions& slivers)
      : quality_(quality), slivers_(slivers) {}
  std::string_view name() const override { return "slivers"; }

  StageReport run(MeshStore& store, const RunContext& context) override {
    QualityOptions q = quality_;
    q.sliver_angle = slivers_.min_dihedral;
    q.sliver_budget = static_cast<std::size_t>(
        std::floor(slivers_.budget * static_cast<double>(store.num_alive_vertices()))) + 64;
    stage_.emplace("slivers", make_stage3_levels(q));
    StageReport report = stage_->run(store, context);
    report.add_counter("sliver budget", q.sliver_budget);
    return report;
  }
  StageReport partial_report() const override {
    return stage_ ? stage_->partial_report() : StageReport{};
  }

 private:
  QualityOptions quality_;
  SliverOptions slivers_;
  std::optional<RefinementStage> stage_;
};

}  // namespace

std::unique_ptr<Stage> make_sliver_stage(const QualityOptions& quality, const SliverOptions& slivers) {
  MeshOptions check;
  check.quality = quality;
  check.slivers = slivers;
  validate(check);
  return std::make_unique<SliverStage>(quality, slivers);
}

}  // namespace sharpmesh
