#include "sharpmesh/modules/stage.hpp"

#include "sharpmesh/modules/mesh_store.hpp"

namespace sharpmesh {

RunContext::RunContext(std::string_view stage, const PipelineOptions& options,
                       ProgressObserver observer, std::size_t start_vertices)
    : stage_(stage),
      options_(options),
      observer_(std::move(observer)),
      start_(std::chrono::steady_clock::now()),
      start_vertices_(start_vertices),
      last_(start_) {}

void RunContext::progress(const MeshStore& store, std::size_t queue_length) const {
  if (!observer_) return;
  // Look at the clock only every 64 calls: the loops call this once per insertion.
  if ((calls_++ & 63u) != 0) return;
  const auto now = std::chrono::steady_clock::now();
  if (std::chrono::duration<double>(now - last_).count() < options_.progress_interval) return;
  last_ = now;
  ProgressInfo info;
  info.stage = stage_;
  info.vertices = store.num_alive_vertices();
  info.inserted = info.vertices >= start_vertices_ ? info.vertices - start_vertices_ : 0;
  info.queue = queue_length;
  info.seconds = std::chrono::duration<double>(now - start_).count();
  info.rate = info.seconds > 0 ? static_cast<double>(info.inserted) / info.seconds : 0;
  observer_(info);
}

}  // namespace sharpmesh
