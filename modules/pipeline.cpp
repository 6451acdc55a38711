#include "sharpmesh/modules/pipeline.hpp"

#if defined(__unix__) || defined(__APPLE__)
#include <sys/resource.h>
#endif

#include "sharpmesh/modules/log.hpp"

#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <exception>
#include <stdexcept>

namespace sharpmesh {

namespace {

std::size_t peak_rss_bytes() {
#if defined(__unix__) || defined(__APPLE__)
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) != 0) return 0;
#if defined(__APPLE__)
  return static_cast<std::size_t>(usage.ru_maxrss);  // bytes on macOS
#else
  return static_cast<std::size_t>(usage.ru_maxrss) * 1024;  // kilobytes on Linux
#endif
#else
  return 0;
#endif
}

}  // namespace


namespace {

// The Plc, once check_meshable has accepted it (modules/plc.hpp).
Plc meshable(Plc plc) {
  check_meshable(plc);
  return plc;
}

}  // namespace

Pipeline::Pipeline(Plc plc, PipelineOptions options)
    : options_(options), store_(std::make_unique<MeshStore>(meshable(std::move(plc)))) {
  validate(options_);
  store_->set_vertex_limit(options_.max_vertices);
}

Pipeline::Pipeline(Pipeline&&) noexcept = default;
Pipeline& Pipeline::operator=(Pipeline&&) noexcept = default;
Pipeline::~Pipeline() = default;

Pipeline& Pipeline::add(std::unique_ptr<Stage> stage) {
  if (!stage) throw std::invalid_argument("Pipeline::add: null stage");
  if (find_stage(stage->name()) != stages_.size())
    throw std::invalid_argument("Pipeline::add: a stage named \"" + std::string(stage->name()) +
                                "\" is already in the pipeline");
  stages_.push_back(std::move(stage));
  return *this;
}

std::size_t Pipeline::find_stage(std::string_view name) const {
  for (std::size_t i = 0; i < stages_.size(); ++i)
    if (stages_[i]->name() == name) return i;
  return stages_.size();
}

void Pipeline::add_progress_observer(ProgressObserver observer) {
  if (observer) progress_observers_.push_back(std::move(observer));
}

void Pipeline::add_snapshot_observer(SnapshotObserver observer) {
  if (observer) snapshot_observers_.push_back(std::move(observer));
}

void Pipeline::progress(const ProgressInfo& info) const {
  if (options_.log_progress)
    logger()->info("stage {}: {} vertices (+{}), queue {}, {:.0f} vertices/s", info.stage,
                   info.vertices, info.inserted, info.queue, info.rate);
  for (const auto& o : progress_observers_) o(info);
}

const StageReport& Pipeline::step() {
  if (done()) throw std::logic_error("Pipeline::step: no stage left to run");
  Stage& stage = *stages_[next_++];
  const std::string name(stage.name());
  MeshStore& store = *store_;
  store.begin_stage(name);

  ProgressObserver observer;
  if (options_.log_progress || !progress_observers_.empty())
    observer = [this](const ProgressInfo& info) { progress(info); };
  const RunContext context(name, options_, std::move(observer), store.num_alive_vertices());

  const std::size_t vertices_before = store.num_vertices();
  const auto start = std::chrono::steady_clock::now();
  StageReport report;
  std::exception_ptr error;
  try {
    auto body = [&] { report = stage.run(store, context); };
    if (options_.threads > 0) {
      // More threads than cores only make TBB warn (it runs at most that many workers),
      // and arenas of 65537 and more threads crash inside it: the cores bound the arena.
      tbb::task_arena arena(std::min(options_.threads, tbb::info::default_concurrency()));
      arena.execute(body);
    } else {
      body();
    }
  } catch (const std::exception& e) {
    error = std::current_exception();
    report = stage.partial_report();
    report.completed = false;
    report.error = e.what();
    report.inserted = store.num_vertices() - vertices_before;
  }
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report.stage = name;
  report.vertices = store.num_alive_vertices();
  report.tets = store.delaunay().num_finite_tets();
  report.peak_rss_bytes = peak_rss_bytes();
  reports_.push_back(report);

  if (error) {
    failed_ = true;
    if (options_.log_progress)
      logger()->log(options_.failure_is_error ? spdlog::level::err : spdlog::level::info,
                    "stage {} failed after {:.2f} s with {} vertices: {}", name, report.seconds,
                    report.vertices, report.error);
    std::rethrow_exception(error);
  }
  if (options_.log_progress)
    logger()->info("stage {}: {} vertices (+{} inserted, {} rejected), {} tets, {:.3f} s", name,
                   report.vertices, report.inserted, report.rejected, report.tets,
                   report.seconds);
  if (options_.check_invariants) {
    try {
      store.check_invariants();
    } catch (...) {
      failed_ = true;
      throw;
    }
  }
  for (const auto& o : snapshot_observers_) o(store, reports_.back());
  return reports_.back();
}

void Pipeline::run() {
  while (!done()) step();
}

void Pipeline::run_until(std::string_view name) {
  const std::size_t i = find_stage(name);
  if (i == stages_.size())
    throw std::invalid_argument("Pipeline::run_until: no stage named \"" + std::string(name) + "\"");
  if (i < next_)
    throw std::invalid_argument("Pipeline::run_until: stage \"" + std::string(name) +
                                "\" has already run");
  while (!done() && next_ <= i) step();
}

}  // namespace sharpmesh
