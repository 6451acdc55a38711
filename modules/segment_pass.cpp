#include "sharpmesh/modules/segment_pass.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace sharpmesh {

StageReport SegmentPass::run(MeshStore& store, const RunContext& context) {
  const Index num_segments = store.plc().num_segments();
  std::vector<std::vector<PointRequest>> per_segment(num_segments);
  std::vector<char> visited(num_segments, 0);
  const MeshStore& view = store;
  tbb::parallel_for(tbb::blocked_range<Index>(0, num_segments, 16),
                    [&](const tbb::blocked_range<Index>& range) {
                      for (Index s = range.begin(); s != range.end(); ++s) {
                        if (!visits(view, s)) continue;
                        visited[s] = 1;
                        points_for(view, s, per_segment[s]);
                      }
                    });

  std::size_t total = 0;
  for (const auto& v : per_segment) total += v.size();
  std::vector<PointRequest> batch;
  batch.reserve(total);
  for (auto& v : per_segment) batch.insert(batch.end(), v.begin(), v.end());
  per_segment.clear();
  context.progress(store, batch.size());

  store.insert_batch(batch);

  StageReport rep;
  rep.inserted = batch.size();
  std::uint64_t n_visited = 0, on_input = 0, on_box = 0, on_face = 0, in_volume = 0;
  for (char c : visited) n_visited += c ? 1 : 0;
  for (const PointRequest& r : batch) {
    switch (r.owner.dim) {
      case FeatureDim::segment:
        (store.plc().segment(r.owner.id).box ? on_box : on_input) += 1;
        break;
      case FeatureDim::face: ++on_face; break;
      case FeatureDim::volume: ++in_volume; break;
      case FeatureDim::vertex: ++on_input; break;
    }
  }
  rep.add_counter("segments visited", n_visited);
  rep.add_counter("points on input segments", on_input);
  rep.add_counter("points on box segments", on_box);
  rep.add_counter("points on faces", on_face);
  rep.add_counter("points in the volume", in_volume);
  report(store, batch, rep);
  return rep;
}

}  // namespace sharpmesh
