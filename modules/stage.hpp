// The Stage contract: one step of the algorithm, run by the Pipeline on the one
// MeshStore (docs/architecture.md, "Stages"; docs/pipeline.md).
//
// A stage inserts points only through the store, reports what it did in a StageReport,
// and calls RunContext::progress() now and then from its main loop. Everything that is
// the same for every stage -- timing, logging, the vertex limit, progress throttling,
// snapshots, invariant checks, the thread arena -- is the runner's, never the stage's.
#pragma once

#include "sharpmesh/modules/options.hpp"

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace sharpmesh {

class MeshStore;

// What a stage did. The stage fills `inserted`, `rejected` and `counters`; the runner
// fills the rest (name, the mesh size after the stage, the time, the outcome).
struct StageReport {
  std::string stage;           // Stage::name()
  std::size_t vertices = 0;    // finite vertices of the 3D mesh after the stage
  std::size_t tets = 0;        // finite tetrahedra of the 3D mesh after the stage
  std::size_t inserted = 0;    // vertices the stage inserted
  std::size_t rejected = 0;    // points the stage proposed but did not insert
  double seconds = 0;          // wall-clock time of the stage
  // Peak resident memory of the whole process at the end of the stage (getrusage's
  // ru_maxrss: a high-water mark since the process started, so it never decreases along
  // a pipeline); 0 where the platform does not report it.
  std::size_t peak_rss_bytes = 0;
  // Stage-specific counts, in a fixed order, e.g. {"witness splits", 123}.
  std::vector<std::pair<std::string, std::uint64_t>> counters;
  bool completed = true;       // false when the stage ended by an exception
  std::string error;           // its message, when not completed

  void add_counter(std::string name, std::uint64_t value) {
    counters.emplace_back(std::move(name), value);
  }
  // The counter of that name, or 0.
  std::uint64_t counter(std::string_view name) const {
    for (const auto& [n, v] : counters)
      if (n == name) return v;
    return 0;
  }
};

// A progress sample, handed to progress observers.
struct ProgressInfo {
  std::string_view stage;
  std::size_t vertices = 0;      // finite vertices now
  std::size_t inserted = 0;      // inserted by this stage so far
  std::size_t queue = 0;         // pending work (queue length), as the stage reports it
  double seconds = 0;            // since the stage started
  double rate = 0;               // inserted per second since the stage started
};

using ProgressObserver = std::function<void(const ProgressInfo&)>;

// What the runner hands to a running stage. Not thread-safe: call progress() from the
// stage's own thread (not from inside a parallel loop).
class RunContext {
 public:
  // start_vertices: the mesh size when the stage starts (for the "inserted" count).
  RunContext(std::string_view stage, const PipelineOptions& options,
             ProgressObserver observer = {}, std::size_t start_vertices = 0);

  std::string_view stage() const { return stage_; }
  const PipelineOptions& options() const { return options_; }

  // Reports progress; cheap enough to call once per loop iteration: the observer is
  // called at most once per options().progress_interval seconds.
  void progress(const MeshStore& store, std::size_t queue_length) const;

 private:
  std::string stage_;
  const PipelineOptions& options_;
  ProgressObserver observer_;
  std::chrono::steady_clock::time_point start_;
  std::size_t start_vertices_ = 0;
  mutable std::chrono::steady_clock::time_point last_;
  mutable std::uint32_t calls_ = 0;
};

// One step of the algorithm ("0", "1a", "1b", "2a", ..., or a user's own).
class Stage {
 public:
  virtual ~Stage() = default;
  virtual std::string_view name() const = 0;
  // Runs the step on the store. Throws MeshingError (e.g. VertexLimitError) when the
  // step cannot complete; the store is then left consistent (every insertion is whole).
  virtual StageReport run(MeshStore& store, const RunContext& context) = 0;
  // After run() threw: the counters the stage had gathered until then (the Pipeline
  // records them in the failed stage's report, so a run stopped at the vertex limit still
  // says what the stage was doing). Default: none.
  virtual StageReport partial_report() const { return {}; }
};

}  // namespace sharpmesh
