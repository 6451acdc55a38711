// Meshing an input the way MeshOptions ask (docs/pipeline.md, "The domain" and
// "Strategies"): the one entry point the tool uses, and the simplest one for a program.
//
// Two decisions are made from the input alone, before any meshing:
//  - The domain (MeshOptions::domain). Where the input encloses volume
//    (modules/enclosure.hpp) Step 3 refines only the enclosed regions
//    (QualityOptions::skip_exterior) and the mesh to write is domain_mesh(); the
//    enclosing box is then only a container, set farther out (domain_box_margin). Where it
//    encloses none, the whole box is the domain, as in the paper.
//  - The strategy (MeshOptions::strategy). The paper's steps estimate the feature size and
//    lay a collar so that Step 3 terminates near small input angles; on an input without
//    them Ruppert's refinement terminates by itself, and those steps only add points. The
//    lean strategy therefore runs Step 3 right after Step 0 ("direct") when no input angle
//    is below LeanOptions::direct_angle, watched by a cascade guard (a point inserted far
//    closer to another vertex than the input's feature gap); if the guard fires, or the
//    attempt fails otherwise, the paper's steps run on a fresh store. Where an input angle
//    is small, it first runs Steps 0, 1a, 1b, 2c, 3 (LeanOptions::collar_after_1b), kept
//    where Lemma 7 holds after 2c, with the same fallback. Either way the mesh is
//    the Delaunay tetrahedralization of its points, conforming (checked after Step 3), with
//    every tet of ratio above kappa near a collar (none: no collar) -- Theorem 4.
#pragma once

#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/options.hpp"
#include "sharpmesh/modules/pipeline.hpp"
#include "sharpmesh/modules/refinement_stage.hpp"

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sharpmesh {

// A direct Step 3 cascaded: a point came closer to another vertex than the guard allows.
class CascadeError : public MeshingError {
 public:
  using MeshingError::MeshingError;
};

// Lemma 7 does not hold after a Step 2c built on the 1b segment vertices
// (LeanOptions::collar_after_1b): the paper's steps are needed.
class CollarGuardError : public MeshingError {
 public:
  using MeshingError::MeshingError;
};

// What is decided before meshing (plan_mesh).
struct MeshPlan {
  bool domain_only = false;  // refine and write the enclosed volume only
  bool direct = false;       // Step 3 right after Step 0 (the lean strategy's attempt)
  bool collar_after_1b = false;  // Steps 0, 1a, 1b, 2c, 3 first (LeanOptions::collar_after_1b)
  double box_margin = 0.1;   // the box margin the Plc must be built with
  double feature_gap = 0;    // modules/feature_gap.hpp (direct only)
  std::string domain_reason;    // one line each, for the tool's summary
  std::string strategy_reason;
};

// The decisions for `plc` (built with any box margin: the box plays no part in them).
// `until` (a default stage name, or empty) asks for the paper's steps up to that stage,
// so the plan is then never direct. Throws InputError for Domain::enclosed on an input that
// encloses no volume.
MeshPlan plan_mesh(const Plc& plc, const MeshOptions& options, std::string_view until = {});

// Called on each pipeline the Mesher builds, before it runs (to add observers).
using PipelinePreparer = std::function<void(Pipeline&)>;

// Runs a plan on a Plc. After run() -- also when it throws -- pipeline() holds the
// pipeline that made the mesh, or was making it (after a VertexLimitError its store holds
// the partial mesh).
class Mesher {
 public:
  // `plc` must be built with plan.box_margin (std::invalid_argument otherwise).
  Mesher(Plc plc, MeshPlan plan, MeshOptions options, std::string until = {});

  void set_preparer(PipelinePreparer prepare) { prepare_ = std::move(prepare); }
  // Runs the plan; a direct or collar-after-1b attempt that fails with a MeshingError is
  // abandoned (logged, its reports kept) and the paper's steps run on a fresh store. Throws what the pipeline
  // that makes the mesh throws. Once only (std::logic_error after).
  void run();

  const MeshPlan& plan() const { return plan_; }
  Pipeline& pipeline() { return *pipeline_; }
  const Pipeline& pipeline() const { return *pipeline_; }
  // "direct" (Step 3 after Step 0), "collar after 1b" (Steps 0, 1a, 1b, 2c, 3) or "paper"
  // (the paper's steps, perhaps up to a stage).
  const std::string& strategy() const { return strategy_; }
  // The reports of a direct attempt given up, and why; empty otherwise.
  const std::vector<StageReport>& abandoned() const { return abandoned_; }
  const std::string& fallback_reason() const { return fallback_reason_; }

 private:
  enum class Attempt { direct, collar_after_1b, paper };
  void start(Attempt attempt);
  Plc plc_;
  MeshPlan plan_;
  MeshOptions options_;
  std::string until_;
  PipelinePreparer prepare_;
  std::optional<Pipeline> pipeline_;
  std::string strategy_;
  std::vector<StageReport> abandoned_;
  std::string fallback_reason_;
  bool ran_ = false;
};

// plan_mesh, build the Plc with the plan's margin, and run a Mesher on `input`.
Mesher mesh(const PlcInput& input, const MeshOptions& options, std::string_view until = {});

// The pipeline the plan runs (without the direct attempt's fallback): [0, direct 3] or the
// paper's steps up to `until`, with skip_exterior set by the plan, and then the
// coarsening stage (stages/stage_coarsen.hpp) where MeshOptions::coarsen.enabled and the
// sliver stage (stages/stage_slivers.hpp) where MeshOptions::slivers.enabled, both only
// when `until` is empty. Step 3 of a direct pipeline carries the cascade guard
// (make_cascade_guard); a collar-after-1b pipeline is 0, 1a, 1b, 2c, the Lemma 7 guard
// (make_lemma7_guard), 3 (and the two stages after it).
Pipeline make_planned_pipeline(Plc plc, const MeshPlan& plan, const MeshOptions& options,
                               std::string_view until = {});

// A RefinementLevel that refines nothing and, told of an insertion whose vertex lies
// closer than `min_distance` to one of its new Delaunay neighbours (its nearest vertex is
// one), throws CascadeError. Put last in a chain, it watches every level's insertions.
std::unique_ptr<RefinementLevel> make_cascade_guard(double min_distance);

// A Stage ("lemma 7") that checks Lemma 7 on the store (check_lemma7) and throws
// CollarGuardError naming the first violation when it does not hold.
std::unique_ptr<Stage> make_lemma7_guard();

}  // namespace sharpmesh
