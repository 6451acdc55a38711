#include "sharpmesh/stages/stage2a_split.hpp"

#include "sharpmesh/modules/mesh_store.hpp"

#include <stdexcept>

namespace sharpmesh {

Stage2aSplit::Stage2aSplit(int parts) : parts_(parts) {
  if (parts != 2 && parts != 4)
    throw std::invalid_argument("stage 2a: parts must be 2 or 4, got " + std::to_string(parts));
}

void Stage2aSplit::points_for(const MeshStore& store, Index s,
                              std::vector<PointRequest>& out) const {
  Index cur = store.segment_start(s);
  for (Index nxt = store.next_on_segment(s, cur); nxt != kNoIndex;
       cur = nxt, nxt = store.next_on_segment(s, cur)) {
    const double t0 = store.parameter(s, cur), t1 = store.parameter(s, nxt);
    for (int k = 1; k < parts_; ++k)
      out.push_back(PointRequest::on_segment(s, t0 + (t1 - t0) * k / parts_,
                                             VertexKind::steiner, cur));
  }
}

std::unique_ptr<Stage> make_stage2a(int parts) { return std::make_unique<Stage2aSplit>(parts); }

}  // namespace sharpmesh
