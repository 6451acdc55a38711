// The store's face meshes: built after Step 0 for every face (box faces included), kept in
// step with every insertion, valid and constrained Delaunay after every stage, and the
// store's face queries.
#include "sharpmesh/modules/face_meshes.hpp"

#include "../stages/stage_test_util.hpp"
#include "sharpmesh/stages/stage0_delaunay.hpp"

#include <doctest/doctest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <set>

using namespace sharpmesh;
using namespace sharpmesh::test;

namespace {

// Face meshes consistent with the store, checked independently of FaceMeshes::check:
// every face mesh holds exactly the store vertices lying on its face, every subsegment
// of the face's segments is a constraint, is_valid (exact CDT), and the inside triangles
// cover the face's area.
void check_face_meshes(const MeshStore& store) {
  const Plc& plc = store.plc();
  const FaceMeshes& fm = store.face_meshes();
  REQUIRE(fm.built());
  REQUIRE(fm.size() == plc.num_faces());
  std::vector<std::size_t> expected(plc.num_faces(), 0);
  for (Index v = 0; v < store.num_vertices(); ++v) {
    const FeatureRef o = store.vertex(v).owner;
    std::vector<Index> faces;
    if (o.dim == FeatureDim::vertex) {
      for (Index f = 0; f < plc.num_faces(); ++f)
        if (std::binary_search(plc.face(f).vertices.begin(), plc.face(f).vertices.end(), o.id))
          faces.push_back(f);
    } else if (o.dim == FeatureDim::segment) {
      for (Index f = 0; f < plc.num_faces(); ++f) {
        const PlcFace& face = plc.face(f);
        if (std::count(face.boundary_segments.begin(), face.boundary_segments.end(), o.id) ||
            std::count(face.interior_segments.begin(), face.interior_segments.end(), o.id))
          faces.push_back(f);
      }
    } else if (o.dim == FeatureDim::face) {
      faces.push_back(o.id);
    }
    for (Index f : faces) {
      ++expected[f];
      CHECK(fm.mesh(f).find_vertex(static_cast<FaceTriangulation::GlobalId>(v)) !=
            FaceTriangulation::kNoVertex);
    }
  }
  for (Index f = 0; f < plc.num_faces(); ++f) {
    CAPTURE(f);
    const FaceTriangulation& ft = fm.mesh(f);
    std::string why;
    CHECK_MESSAGE(ft.is_valid(&why), why);
    CHECK(ft.num_vertices() == expected[f]);
    // Area of the inside triangles (in the frame) = area of the face's triangulation.
    double inside = 0, face = 0;
    ft.for_each_inside_triangle([&](FaceTriangulation::TriangleId t) {
      const auto v = ft.vertices(t);
      const Vec2 a = ft.point(v[0]), b = ft.point(v[1]), c = ft.point(v[2]);
      inside += 0.5 * ((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x());
    });
    for (const auto& t : plc.face_triangles(f))
      face += 0.5 * (plc.point(t[1]) - plc.point(t[0])).cross(plc.point(t[2]) - plc.point(t[0])).norm();
    CHECK(std::abs(inside - face) <= 1e-9 * face);
  }
  std::vector<Subsegment> subs;
  for (Index s = 0; s < plc.num_segments(); ++s) {
    store.subsegments(s, subs);
    for (Index f : plc.faces_of_segment(s)) {
      const FaceTriangulation& ft = fm.mesh(f);
      for (const Subsegment& sub : subs)
        CHECK(ft.is_constraint(ft.find_vertex(static_cast<FaceTriangulation::GlobalId>(sub.a)),
                               ft.find_vertex(static_cast<FaceTriangulation::GlobalId>(sub.b))));
    }
  }
  CHECK_NOTHROW(fm.check(store));
}

// The runner checks the store's invariants after every stage (quiet_options:
// check_invariants), which include FaceMeshes::check (is_valid: exact CDT, constraints,
// classification); the independent check runs after Step 0 and after 2b.

void check_face_meshes_after_stages(const std::string& name) {
  CAPTURE(name);
  const Plc plc = load_plc(name);
  for (const std::string until : {"0", "2b"}) {
    CAPTURE(until);
    Pipeline p = run_until(plc, until);
    check_face_meshes(p.store());
  }
}

}  // namespace

TEST_CASE("face meshes are valid and match the store after every stage") {
  for (const std::string name :
       {"pyramid", "cube", "wheel12", "lshape_hole", "coplanar_squares_1e-2", "tjunction"})
    check_face_meshes_after_stages(name);
}

TEST_CASE("face meshes are valid and match the store after every stage (real inputs)"
          * doctest::test_suite("needs:corpus")) {
  check_face_meshes_after_stages("real/example.poly");
}

TEST_CASE("face queries: incident triangles, position, owning face") {
  const Plc plc = load_plc("cube");
  Pipeline p = run_until(plc, "2a");
  const MeshStore& store = p.store();
  const FaceMeshes& fm = store.face_meshes();
  std::vector<FaceTriangleRef> tris;
  std::vector<Index> faces;
  for (Index v = 0; v < store.num_vertices(); ++v) {
    tris.clear();
    fm.triangles_at(store, v, tris);
    fm.faces_of_vertex(store, v, faces);
    if (store.vertex(v).owner.dim == FeatureDim::volume) {
      CHECK(tris.empty());
      continue;
    }
    CHECK(!tris.empty());
    for (const FaceTriangleRef& t : tris) {
      CHECK(fm.is_alive(t));
      CHECK(std::find(faces.begin(), faces.end(), t.face) != faces.end());
      const auto c = fm.corners(t);
      CHECK(std::find(c.begin(), c.end(), v) != c.end());
      for (Index u : c) CHECK(fm.on_face(store, u, t.face));
      // The triangle's centroid is inside its face.
      const Vec3 g = (store.point(c[0]) + store.point(c[1]) + store.point(c[2])) / 3;
      CHECK(fm.position(t.face, g) == FaceMeshes::FacePosition::inside);
    }
  }
  // A point outside a face of the cube, in its plane.
  for (Index f = 0; f < plc.num_faces(); ++f) {
    const PlcFace& face = plc.face(f);
    const Vec3 far = face.origin + 1e3 * (face.u + face.v) * (plc.box_hi() - plc.box_lo()).norm();
    CHECK(fm.position(f, far) == FaceMeshes::FacePosition::outside);
  }
}

TEST_CASE("a face point goes into its face mesh and the 3D mesh") {
  PlcInput in;
  in.source = "square";
  in.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  in.facets.push_back({{{0, 1, 2, 3}}, {}, 0, 0});
  const Plc plc = Plc::build(in, {});
  PipelineOptions o;
  o.log_progress = false;
  Pipeline p(plc, o);
  p.add(make_stage0());
  p.run();
  MeshStore& store = p.store();
  Index face = kNoIndex;
  for (Index f = 0; f < plc.num_faces(); ++f)
    if (!plc.face(f).box) face = f;
  REQUIRE(face != kNoIndex);
  const std::size_t before = store.face_meshes().mesh(face).num_vertices();
  const Insertion ins = store.insert_on_face(face, Vec3(0.3, 0.4, 0));
  const FaceTriangulation& ft = store.face_meshes().mesh(face);
  CHECK(ft.num_vertices() == before + 1);
  CHECK(ft.find_vertex(static_cast<FaceTriangulation::GlobalId>(ins.vertex)) !=
        FaceTriangulation::kNoVertex);
  CHECK(!store.face_meshes().last_created().empty());
  for (const auto& t : store.face_meshes().last_created()) CHECK(t.face == face);
  check_face_meshes(store);
}
