#include "sharpmesh/stages/stage1a_groom.hpp"

#include "sharpmesh/modules/mesh_store.hpp"

namespace sharpmesh {

bool Stage1aGroom::visits(const MeshStore& store, Index segment) const {
  return !store.plc().segment(segment).box;
}

void Stage1aGroom::points_for(const MeshStore& store, Index s,
                              std::vector<PointRequest>& out) const {
  const PlcSegment& seg = store.plc().segment(s);
  const double len = (store.plc().point(seg.b) - store.plc().point(seg.a)).norm();
  // N(q) <= |ab| (the other endpoint is a mesh vertex), so N(a)/3 + N(b)/3 <= 2|ab|/3:
  // the two points are distinct and in order.
  const double ta = store.current_feature_size(store.segment_start(s)) / 3.0 / len;
  const double tb = 1.0 - store.current_feature_size(store.segment_end(s)) / 3.0 / len;
  out.push_back(PointRequest::on_segment(s, ta));
  out.push_back(PointRequest::on_segment(s, tb));
}

std::unique_ptr<Stage> make_stage1a() { return std::make_unique<Stage1aGroom>(); }

}  // namespace sharpmesh
