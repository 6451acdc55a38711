#include "sharpmesh/stages/stage0_delaunay.hpp"

#include "sharpmesh/modules/mesh_store.hpp"

#include <stdexcept>

namespace sharpmesh {

StageReport Stage0Delaunay::run(MeshStore& store, const RunContext& context) {
  if (store.num_vertices() != 0)
    throw std::logic_error("stage 0 must run on an empty store (it has " +
                           std::to_string(store.num_vertices()) + " vertices)");
  const Plc& plc = store.plc();
  std::vector<PointRequest> batch;
  batch.reserve(plc.num_points() + 18);
  for (Index v = 0; v < plc.num_points(); ++v) batch.push_back(PointRequest::plc_vertex(v));
  for (Index s = 0; s < plc.num_segments(); ++s)
    if (plc.segment(s).box) batch.push_back(PointRequest::on_segment(s, 0.5, VertexKind::box));
  for (Index f = 0; f < plc.num_faces(); ++f) {
    const PlcFace& face = plc.face(f);
    if (!face.box) continue;
    Vec3 c = Vec3::Zero();
    for (Index v : face.vertices) c += plc.point(v);
    c /= static_cast<double>(face.vertices.size());
    batch.push_back(PointRequest::on_face(f, c, VertexKind::box));
  }
  context.progress(store, batch.size());
  store.insert_batch(batch);

  StageReport report;
  report.inserted = batch.size();
  report.add_counter("input points", plc.num_input_points());
  report.add_counter("box points", batch.size() - plc.num_input_points());
  return report;
}

std::unique_ptr<Stage> make_stage0() { return std::make_unique<Stage0Delaunay>(); }

}  // namespace sharpmesh
