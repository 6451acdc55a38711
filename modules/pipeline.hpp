// The pipeline runner: an ordered list of stages run on one MeshStore, with per-stage
// reports and observers (docs/architecture.md, "The pipeline": cross-cutting
// work belongs to the runner). Around every stage the runner, and only the runner:
// records the stage in the store (vertex records name the stage that inserted them),
// runs it inside a task arena of PipelineOptions::threads threads, times it, feeds the
// progress observers (and logs progress through sharpmesh::logger()), fills the mesh
// size into the report, checks the store's invariants when asked, and calls the
// snapshot observers.
#pragma once

#include "sharpmesh/modules/mesh_store.hpp"
#include "sharpmesh/modules/options.hpp"
#include "sharpmesh/modules/stage.hpp"

#include <functional>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

namespace sharpmesh {

// Called after each stage that completed, with the store and the stage's report.
using SnapshotObserver = std::function<void(const MeshStore&, const StageReport&)>;

class Pipeline {
 public:
  // The pipeline owns the store, which owns the Plc. Throws InputError (check_meshable,
  // modules/plc.hpp) when the Plc has features closer than double precision can separate.
  explicit Pipeline(Plc plc, PipelineOptions options = {});
  Pipeline(Pipeline&&) noexcept;
  Pipeline& operator=(Pipeline&&) noexcept;
  ~Pipeline();

  // Appends a stage (run after the ones already added). Stage names must be unique
  // (std::invalid_argument otherwise).
  Pipeline& add(std::unique_ptr<Stage> stage);

  std::size_t num_stages() const { return stages_.size(); }
  std::string_view stage_name(std::size_t i) const { return stages_[i]->name(); }
  // Index of the stage called `name`, or num_stages() when there is none.
  std::size_t find_stage(std::string_view name) const;

  // True when every stage has run (or the last one failed).
  bool done() const { return next_ >= stages_.size() || failed_; }
  // Runs the next stage and returns its report. Rethrows the stage's exception (after
  // recording an incomplete report); the pipeline is then done, and the store holds the
  // partial mesh. std::logic_error when done().
  const StageReport& step();
  // Runs every remaining stage.
  void run();
  // Runs the remaining stages up to and including the stage called `name`
  // (std::invalid_argument when there is none, or it has already run).
  void run_until(std::string_view name);

  MeshStore& store() { return *store_; }
  const MeshStore& store() const { return *store_; }
  const PipelineOptions& options() const { return options_; }
  // Reports of the stages run so far, in order (the last one incomplete if it failed).
  std::span<const StageReport> reports() const { return reports_; }

  void add_progress_observer(ProgressObserver observer);
  void add_snapshot_observer(SnapshotObserver observer);

 private:
  void progress(const ProgressInfo& info) const;

  PipelineOptions options_;
  std::unique_ptr<MeshStore> store_;
  std::vector<std::unique_ptr<Stage>> stages_;
  std::vector<StageReport> reports_;
  std::vector<ProgressObserver> progress_observers_;
  std::vector<SnapshotObserver> snapshot_observers_;
  std::size_t next_ = 0;
  bool failed_ = false;
};

}  // namespace sharpmesh
