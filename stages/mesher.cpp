#include "sharpmesh/stages/mesher.hpp"

#include "sharpmesh/modules/collar_check.hpp"
#include "sharpmesh/modules/enclosure.hpp"
#include "sharpmesh/modules/feature_gap.hpp"
#include "sharpmesh/modules/log.hpp"
#include "sharpmesh/stages/default_pipeline.hpp"
#include "sharpmesh/stages/stage0_delaunay.hpp"
#include "sharpmesh/stages/stage1a_groom.hpp"
#include "sharpmesh/stages/stage1b_fs1.hpp"
#include "sharpmesh/stages/stage2c_collar.hpp"
#include "sharpmesh/stages/stage3_quality.hpp"
#include "sharpmesh/stages/stage_coarsen.hpp"
#include "sharpmesh/stages/stage_slivers.hpp"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>
#include <stdexcept>
#include <utility>

namespace sharpmesh {
namespace {

std::string degrees(double a) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", a);
  return buf;
}

// Watches the insertions of the chain it ends; refines nothing.
class CascadeGuard : public RefinementLevel {
 public:
  explicit CascadeGuard(double min_distance) : min_distance_(min_distance) {}
  std::string_view name() const override { return "cascade guard"; }
  void initialize(const MeshStore&) override {}
  std::size_t queue_size() const override { return 0; }
  std::optional<Refinement> next(const MeshStore&) override { return std::nullopt; }
  void defer() override {}
  void inserted(const MeshStore& store, const Insertion& insertion) override {
    const Vec3 p = store.point(insertion.vertex);
    for (const Index q : insertion.new_neighbors) {
      const double d = (store.point(q) - p).norm();
      if (d < min_distance_) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "refinement cascade: vertex %u inserted %.3g from vertex %u, below the "
                      "guard's %.3g",
                      static_cast<unsigned>(insertion.vertex), d, static_cast<unsigned>(q),
                      min_distance_);
        throw CascadeError(buf);
      }
    }
  }

 private:
  double min_distance_;
};

}  // namespace

std::unique_ptr<RefinementLevel> make_cascade_guard(double min_distance) {
  return std::make_unique<CascadeGuard>(min_distance);
}

MeshPlan plan_mesh(const Plc& plc, const MeshOptions& options, std::string_view until) {
  validate(options);
  MeshPlan plan;
  const bool encloses = options.domain != Domain::box && enclosure(plc).encloses_volume();
  switch (options.domain) {
    case Domain::box:
      plan.domain_reason = "domain: the whole enclosing box (as asked)";
      break;
    case Domain::enclosed:
      if (!encloses)
        throw InputError(plc.source() +
                         ": the input encloses no volume (its faces bound no region), so a mesh "
                         "of the enclosed domain only (Domain::enclosed, --drop-exterior) is "
                         "refused before meshing");
      [[fallthrough]];
    case Domain::automatic:
      plan.domain_reason = encloses ? "domain: the volume the input encloses"
                                    : "domain: the whole enclosing box (the input encloses no volume)";
      break;
  }
  plan.domain_only = encloses;
  plan.box_margin = options.plc_options(plan.domain_only).box_margin;

  const double angle = plc.angles().min_overall();
  if (!until.empty()) {
    plan.strategy_reason = "strategy: the paper's steps (up to stage " + std::string(until) + ")";
  } else if (options.strategy == Strategy::paper) {
    plan.strategy_reason = "strategy: the paper's steps (as asked)";
  } else if (angle < options.lean.direct_angle) {
    plan.collar_after_1b = options.lean.collar_after_1b;
    plan.strategy_reason =
        std::string(plan.collar_after_1b ? "strategy: Steps 0, 1a, 1b, 2c, 3 where Lemma 7 then "
                                           "holds, else the paper's steps"
                                         : "strategy: the paper's steps") +
        " (smallest input angle " + degrees(angle) + " degrees, below " +
        degrees(options.lean.direct_angle) + ")";
  } else {
    plan.direct = true;
    plan.feature_gap = feature_gap(plc);
    plan.strategy_reason = "strategy: Step 3 right after Step 0 (smallest input angle " +
                           degrees(angle) + " degrees)";
  }
  return plan;
}

std::unique_ptr<Stage> make_lemma7_guard() {
  class Guard : public Stage {
   public:
    std::string_view name() const override { return "lemma 7"; }
    StageReport run(MeshStore& store, const RunContext&) override {
      const std::vector<CollarViolation> v = check_lemma7(store);
      if (!v.empty()) {
        std::string text = to_string(v);
        const std::size_t end = text.find('\n');
        if (end != std::string::npos) text.resize(end);
        throw CollarGuardError("Lemma 7 does not hold after Step 2c without 2a and 2b (" +
                               std::to_string(v.size()) + " violations; " + text + ")");
      }
      StageReport r;
      r.add_counter("violations", 0);
      return r;
    }
  };
  return std::make_unique<Guard>();
}

Pipeline make_planned_pipeline(Plc plc, const MeshPlan& plan, const MeshOptions& options,
                               std::string_view until) {
  MeshOptions o = options;
  o.quality.skip_exterior = o.quality.skip_exterior || plan.domain_only;
  const bool coarsen = o.coarsen.enabled && until.empty();
  const bool slivers = o.slivers.enabled && until.empty();
  if (plan.collar_after_1b && !plan.direct) {
    Pipeline p(std::move(plc), o.pipeline);
    p.add(make_stage0()).add(make_stage1a()).add(make_stage1b()).add(make_stage2c(o.collar));
    p.add(make_lemma7_guard()).add(make_stage3(o.quality));
    if (coarsen) p.add(make_coarsen_stage(o.quality, o.coarsen));
    if (slivers) p.add(make_sliver_stage(o.quality, o.slivers));
    return p;
  }
  if (!plan.direct) {
    Pipeline p = make_default_pipeline(std::move(plc), o, until);
    if (coarsen) p.add(make_coarsen_stage(o.quality, o.coarsen));
    if (slivers) p.add(make_sliver_stage(o.quality, o.slivers));
    return p;
  }
  Pipeline p(std::move(plc), o.pipeline);
  p.add(make_stage0());
  std::vector<std::unique_ptr<RefinementLevel>> levels = make_stage3_levels(o.quality);
  levels.push_back(make_cascade_guard(o.lean.cascade_fraction * plan.feature_gap));
  p.add(std::make_unique<RefinementStage>("3", std::move(levels)));
  if (coarsen) p.add(make_coarsen_stage(o.quality, o.coarsen));
  if (slivers) p.add(make_sliver_stage(o.quality, o.slivers));
  return p;
}

Mesher::Mesher(Plc plc, MeshPlan plan, MeshOptions options, std::string until)
    : plc_(std::move(plc)), plan_(std::move(plan)), options_(std::move(options)),
      until_(std::move(until)) {}

void Mesher::start(Attempt attempt) {
  MeshPlan p = plan_;
  p.direct = attempt == Attempt::direct;
  p.collar_after_1b = attempt == Attempt::collar_after_1b;
  MeshOptions o = options_;
  // An attempt that fails is replaced, not an error.
  o.pipeline.failure_is_error = attempt == Attempt::paper;
  pipeline_.emplace(make_planned_pipeline(plc_, p, o, until_));
  strategy_ = attempt == Attempt::direct            ? "direct"
              : attempt == Attempt::collar_after_1b ? "collar after 1b"
                                                    : "paper";
  if (prepare_) prepare_(*pipeline_);
}

void Mesher::run() {
  if (ran_) throw std::logic_error("Mesher::run: already run");
  ran_ = true;
  if (plan_.direct || plan_.collar_after_1b) {
    start(plan_.direct ? Attempt::direct : Attempt::collar_after_1b);
    try {
      pipeline_->run();
      return;
    } catch (const MeshingError& e) {
      fallback_reason_ = e.what();
      abandoned_.assign(pipeline_->reports().begin(), pipeline_->reports().end());
      logger()->info("{} gave up ({}); the paper's steps instead",
                     plan_.direct ? "Step 3 right after Step 0" : "Steps 0, 1a, 1b, 2c, 3",
                     fallback_reason_);
    }
  }
  start(Attempt::paper);
  pipeline_->run();
}

Mesher mesh(const PlcInput& input, const MeshOptions& options, std::string_view until) {
  Plc plc = Plc::build(input, options.plc_options());
  MeshPlan plan = plan_mesh(plc, options, until);
  if (plan.box_margin != options.plc_options().box_margin)
    plc = Plc::build(input, options.plc_options(plan.domain_only));
  Mesher m(std::move(plc), std::move(plan), options, std::string(until));
  m.run();
  return m;
}

}  // namespace sharpmesh
