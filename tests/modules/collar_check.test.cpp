// The Lemma 7 / Lemma 8 checker (modules/collar_check.hpp): silent on a good collar, and
// each property reported when a store is made to break it.
#include "sharpmesh/modules/collar_check.hpp"

#include "sharpmesh/kernels/face_triangulation.hpp"
#include "sharpmesh/stages/default_pipeline.hpp"
#include "sharpmesh/stages/stage2c_collar.hpp"
#include "tools/gen/generators.hpp"

#include <Eigen/Geometry>
#include <doctest/doctest.h>

#include <algorithm>
#include <string>

using namespace sharpmesh;

namespace {

MeshOptions quiet() {
  MeshOptions o;
  o.pipeline.log_progress = false;
  o.pipeline.check_invariants = false;
  o.collar.policy = CollarPolicy::everywhere;
  return o;
}

// The pyramid through Step 2c (collar everywhere).
Pipeline pyramid_2c() {
  const Plc plc = Plc::build(gen::pyramid());
  const MeshOptions o = quiet();
  Pipeline p = make_default_pipeline(plc, o, "2b");
  p.add(make_stage2c(o.collar));
  p.run();
  return p;
}

std::size_t count(const std::vector<CollarViolation>& v, int property) {
  return static_cast<std::size_t>(std::count_if(
      v.begin(), v.end(), [&](const CollarViolation& x) { return x.property == property; }));
}

// The first strip piece and its subsegment's geometry.
struct StripInfo {
  Index piece = kNoIndex;
  Vec3 a, b, pa, pb;  // base and chain ends
};
StripInfo first_strip(const MeshStore& store) {
  for (Index i = 0; i < store.collar().num_pieces(); ++i) {
    const CollarPiece& p = store.collar().piece(i);
    if (p.kind != CollarPieceKind::strip) continue;
    return {i, store.point(p.base_a), store.point(p.base_b), store.point(p.chain.front()),
            store.point(p.chain.back())};
  }
  FAIL("no strip");
  return {};
}

}  // namespace

TEST_CASE("collar check: Lemma 7 and 8 hold on the pyramid's collar, its simplices are listed") {
  const Pipeline p = pyramid_2c();
  const MeshStore& store = p.store();
  CHECK(to_string(check_lemma7(store)).empty());
  CHECK(to_string(check_lemma8(store)).empty());
  CHECK(to_string(check_collar_pieces(store)).empty());
  const std::vector<CollarSimplex> simplices = collar_simplices(store);
  std::size_t edges = 0, triangles = 0;
  std::vector<std::size_t> per_piece(store.collar().num_pieces(), 0);
  for (const CollarSimplex& x : simplices) {
    if (x.dim == 1) {
      ++edges;
      CHECK(
          x.radius ==
          doctest::Approx(0.5 * (store.point(x.vertices[0]) - store.point(x.vertices[1])).norm()));
    } else {
      ++triangles;
      ++per_piece[x.piece];
      for (int k = 0; k < 3; ++k)
        CHECK((store.point(x.vertices[k]) - x.center).norm() ==
              doctest::Approx(x.radius).epsilon(1e-9));
    }
  }
  // Every subsegment of the 8 input segments is a collar subsegment; a strip is two
  // triangles, a sector one per chain edge (a fan from its input point).
  std::vector<Subsegment> subs;
  std::size_t expected_edges = 0;
  for (Index s = 0; s < store.plc().num_segments(); ++s)
    if (!store.plc().segment(s).box) {
      store.subsegments(s, subs);
      expected_edges += subs.size();
    }
  CHECK(edges == expected_edges);
  for (Index i = 0; i < store.collar().num_pieces(); ++i) {
    const CollarPiece& piece = store.collar().piece(i);
    CHECK(per_piece[i] == (piece.kind == CollarPieceKind::strip ? 2 : piece.chain.size() - 1));
  }
  CHECK(triangles > 0);
}

TEST_CASE(
    "collar check: a face point near a collared subsegment breaks (ii), (iii) and the tiling") {
  Pipeline p = pyramid_2c();
  MeshStore& store = p.store();
  const StripInfo s = first_strip(store);
  const CollarPiece piece = store.collar().piece(s.piece);
  // Just inside the strip, above the subsegment's midpoint: inside the subsegment's
  // diametral sphere, the collar segment's disk, and the strip.
  const Vec3 mid = 0.5 * (s.a + s.b), top = 0.5 * (s.pa + s.pb);
  const Index v = store.insert_on_face(piece.face, mid + 0.2 * (top - mid)).vertex;
  const std::vector<CollarViolation> lemma7 = check_lemma7(store);
  CHECK(count(lemma7, 2) >= 1);
  CHECK(count(lemma7, 3) >= 1);
  CHECK(count(lemma7, 1) == 0);
  for (const CollarViolation& x : lemma7) CHECK(x.vertex == v);
  CHECK(count(check_lemma8(store), 2) >= 1);  // protecting = diametral disks after 2c
  const std::vector<CollarViolation> tiling = check_collar_pieces(store);
  REQUIRE(tiling.size() >= 1);
  CHECK(tiling[0].what.find("piece " + std::to_string(s.piece)) != std::string::npos);
}

TEST_CASE("collar check: a volume point next to a collar triangle breaks (iii) only") {
  Pipeline p = pyramid_2c();
  MeshStore& store = p.store();
  // A sector triangle (a fan triangle at a base corner of the base face) and a point just
  // off its face, near its centroid, inside the pyramid.
  const std::vector<CollarSimplex> simplices = collar_simplices(store);
  const auto it = std::find_if(simplices.begin(), simplices.end(), [&](const CollarSimplex& x) {
    return x.dim == 2 && store.collar().piece(x.piece).kind == CollarPieceKind::sector &&
           store.plc().face(x.face).normal.cross(Vec3::UnitZ()).norm() < 1e-12;
  });
  REQUIRE(it != simplices.end());
  const Vec3 c =
      (store.point(it->vertices[0]) + store.point(it->vertices[1]) + store.point(it->vertices[2])) /
      3;
  const Index v = store.insert_in_volume(c + Vec3(0, 0, 0.01 * it->radius)).vertex;
  const std::vector<CollarViolation> lemma7 = check_lemma7(store);
  CHECK(count(lemma7, 3) >= 1);
  CHECK(count(lemma7, 1) + count(lemma7, 2) + count(lemma7, 4) == 0);
  for (const CollarViolation& x : lemma7) CHECK(x.vertex == v);
}

TEST_CASE("collar check: an acute chain and a ball reaching a disjoint face break (i) and (iv)") {
  // Two disjoint unit squares 0.1 apart; a hand-made sector at the bottom square's corner
  // whose chain turns back at an acute angle and whose triangles' balls reach the top one.
  PlcInput in;
  in.source = "two-squares";
  in.points = {{0, 0, 0},         {1, 0, 0},         {1, 1, 0},         {0, 1, 0},
               {0.25, 0.25, 0.1}, {1.25, 0.25, 0.1}, {1.25, 1.25, 0.1}, {0.25, 1.25, 0.1}};
  in.facets.push_back({{{0, 1, 2, 3}}, {}, 0, 0});
  in.facets.push_back({{{4, 5, 6, 7}}, {}, 0, 0});
  MeshOptions o = quiet();
  Pipeline p = make_default_pipeline(Plc::build(in, {}), o, "0");
  p.run();
  MeshStore& store = p.store();
  Index bottom = kNoIndex;
  for (Index f = 0; f < store.plc().num_faces(); ++f)
    if (!store.plc().face(f).box && store.plc().face_has_vertex(f, 0)) bottom = f;
  REQUIRE(bottom != kNoIndex);
  const Index a = store.insert_on_face(bottom, {0.45, 0.05, 0}, VertexKind::collar).vertex;
  const Index b = store.insert_on_face(bottom, {0.3, 0.3, 0}, VertexKind::collar).vertex;
  const Index c = store.insert_on_face(bottom, {0.5, 0.2, 0}, VertexKind::collar).vertex;
  CollarPiece piece;
  piece.kind = CollarPieceKind::sector;
  piece.face = bottom;
  piece.base_a = store.mesh_vertex(0);
  piece.radius = 0.45;
  piece.chain = {a, b, c};
  store.add_collar_piece(piece);
  const std::vector<CollarViolation> angles = check_collar_angles(store);
  REQUIRE(angles.size() == 1);
  CHECK(angles[0].property == 1);
  CHECK(angles[0].what.find("acute") != std::string::npos);
  const std::vector<CollarViolation> features = check_collar_disjoint_features(store);
  CHECK(count(features, 4) >= 1);
  CHECK(features[0].what.find("face") != std::string::npos);
  CHECK(count(check_lemma7(store), 4) == features.size());  // Lemma 7 includes (iv)
}
