// Reading subsegment edges and face triangles off the 3D mesh.
#include "sharpmesh/modules/mesh_export.hpp"

#include <Eigen/Geometry>
#include <doctest/doctest.h>

#include <map>

using namespace sharpmesh;

namespace {

// The unit cube with a box far enough (margin 2) that no box point lies in the cube's
// circumsphere: after Step 0's points the cube's faces and the box's are unions of
// Delaunay triangles and every subsegment is an edge.
MeshStore cube_after_step0() {
  PlcInput in;
  in.source = "cube";
  in.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  const std::vector<std::vector<std::uint32_t>> quads = {
      {0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
  for (const auto& q : quads) {
    PlcInput::Facet f;
    f.polygons = {q};
    in.facets.push_back(f);
  }
  Plc::Options o;
  o.box_margin = 2;
  MeshStore store(Plc::build(in, o));
  const Plc& plc = store.plc();
  std::vector<PointRequest> batch;
  for (Index v = 0; v < plc.num_points(); ++v) batch.push_back(PointRequest::plc_vertex(v));
  for (Index s = 0; s < plc.num_segments(); ++s)
    if (plc.segment(s).box) batch.push_back(PointRequest::on_segment(s, 0.5, VertexKind::box));
  for (Index f = 0; f < plc.num_faces(); ++f)
    if (plc.face(f).box) {
      Vec3 c = Vec3::Zero();
      for (Index v : plc.face(f).vertices) c += plc.point(v);
      batch.push_back(PointRequest::on_face(f, c / 4, VertexKind::box));
    }
  store.insert_batch(batch);
  return store;
}

}  // namespace

TEST_CASE("every subsegment of a conforming mesh is reported as a mesh edge") {
  const MeshStore store = cube_after_step0();
  const auto edges = mesh_subsegment_edges(store);
  CHECK(edges.size() == 12 + 24);  // cube edges + two halves of every box edge
  for (const auto& e : edges) {
    CHECK(store.is_subsegment({e.segment, e.v[0], e.v[1]}));
  }
}

TEST_CASE("the triangles on each face cover it exactly when the mesh conforms") {
  const MeshStore store = cube_after_step0();
  const Plc& plc = store.plc();
  const auto tris = mesh_face_triangles(store);
  std::map<Index, double> area;
  std::map<Index, int> count;
  for (const auto& t : tris) {
    const Vec3 a = store.point(t.v[0]), b = store.point(t.v[1]), c = store.point(t.v[2]);
    area[t.face] += 0.5 * (b - a).cross(c - a).norm();
    ++count[t.face];
  }
  CHECK(area.size() == plc.num_faces());
  for (Index f = 0; f < plc.num_faces(); ++f) {
    CAPTURE(f);
    const PlcFace& face = plc.face(f);
    // Face area from the Plc's own triangulation of the face.
    double expected = 0;
    for (const auto& tri : plc.face_triangles(f))
      expected += 0.5 * (plc.point(tri[1]) - plc.point(tri[0])).cross(plc.point(tri[2]) - plc.point(tri[0])).norm();
    CHECK(area[f] == doctest::Approx(expected).epsilon(1e-12));
    CHECK(count[f] == (face.box ? 8 : 2));  // a 3x3 grid of box points; a cube square
  }
}
