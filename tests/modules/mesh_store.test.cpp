// MeshStore: insertion through the store (3D mesh, chains, records), chain queries,
// witnesses (Definition 3), N(v), batch insertion, the vertex limit, errors.
#include "sharpmesh/modules/mesh_store.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <set>

using namespace sharpmesh;

namespace {

// A triangle face (0,1,2) in z = 0 with its three segments, and a standalone segment
// (3,4) above it, disjoint from the face.
Plc small_plc() {
  PlcInput in;
  in.source = "store-test";
  in.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.2, 0.2, 1}, {0.8, 0.3, 1.2}};
  PlcInput::Facet f;
  f.polygons = {{0, 1, 2}};
  in.facets = {f};
  in.segments = {{3, 4, 0, 0}};
  return Plc::build(in);
}

Index segment_between(const Plc& plc, Index a, Index b) {
  const Index s = plc.find_segment(a, b);
  REQUIRE(s != kNoIndex);
  return s;
}

void insert_plc_vertices(MeshStore& store) {
  std::vector<PointRequest> batch;
  for (Index v = 0; v < store.plc().num_points(); ++v) batch.push_back(PointRequest::plc_vertex(v));
  store.insert_batch(batch);
}

// The mesh as a set of tets given by their vertex coordinates (independent of ids).
std::set<std::array<std::array<double, 3>, 4>> geometric_tets(const MeshStore& store) {
  std::set<std::array<std::array<double, 3>, 4>> out;
  store.delaunay().for_each_finite_tet([&](Delaunay3::TetId t) {
    std::array<std::array<double, 3>, 4> q{};
    for (int i = 0; i < 4; ++i) {
      const Vec3 p = store.point(store.delaunay().tet_vertex(t, i));
      q[i] = {p.x(), p.y(), p.z()};
    }
    std::sort(q.begin(), q.end());
    out.insert(q);
  });
  return out;
}

}  // namespace

TEST_CASE("Plc vertices are recorded with their kind and mapped both ways") {
  MeshStore store(small_plc());
  insert_plc_vertices(store);
  CHECK(store.num_vertices() == store.plc().num_points());
  for (Index pv = 0; pv < store.plc().num_points(); ++pv) {
    const Index v = store.mesh_vertex(pv);
    REQUIRE(v != kNoIndex);
    CHECK(store.vertex(v).owner == FeatureRef{FeatureDim::vertex, pv});
    CHECK(store.vertex(v).kind == (store.plc().is_box_vertex(pv) ? VertexKind::box : VertexKind::input));
    CHECK(store.point(v) == store.plc().point(pv));
    CHECK(store.is_plc_vertex(v));
  }
  CHECK_NOTHROW(store.check_invariants());
  CHECK_THROWS_AS(store.insert(PointRequest::plc_vertex(0)), std::logic_error);
}

TEST_CASE("a point on a segment goes into the 3D mesh and the chain; chain queries are O(1)") {
  MeshStore store(small_plc());
  insert_plc_vertices(store);
  const Plc& plc = store.plc();
  const Index s = segment_between(plc, 0, 1);
  const Index a = store.segment_start(s), b = store.segment_end(s);
  CHECK(store.next_on_segment(s, a) == b);
  CHECK(store.is_subsegment({s, a, b}));

  const Insertion m = store.insert_on_segment(s, 0.5);
  CHECK(store.vertex(m.vertex).owner == FeatureRef{FeatureDim::segment, s});
  CHECK(store.vertex(m.vertex).t == 0.5);
  const Vec3 pa = plc.point(plc.segment(s).a), pb = plc.point(plc.segment(s).b);
  CHECK(store.point(m.vertex) == pa + 0.5 * (pb - pa));
  CHECK_FALSE(store.is_subsegment({s, a, b}));
  CHECK(store.next_on_segment(s, a) == m.vertex);
  CHECK(store.next_on_segment(s, m.vertex) == b);
  CHECK(store.prev_on_segment(s, b) == m.vertex);
  CHECK(store.prev_on_segment(s, m.vertex) == a);
  CHECK(store.next_on_segment(s, b) == kNoIndex);
  CHECK(store.prev_on_segment(s, a) == kNoIndex);
  // Its new Delaunay neighbours are what the 3D mesh says they are.
  std::vector<Index> nb;
  store.neighbors(m.vertex, nb);
  CHECK(nb == m.new_neighbors);

  const Insertion q = store.insert_on_segment(s, 0.25, VertexKind::steiner, a);
  std::vector<Subsegment> subs;
  store.subsegments(s, subs);
  REQUIRE(subs.size() == 3);
  CHECK(subs[0] == Subsegment{s, a, q.vertex});
  CHECK(subs[1] == Subsegment{s, q.vertex, m.vertex});
  CHECK(subs[2] == Subsegment{s, m.vertex, b});
  CHECK(store.is_end(subs[0]));
  CHECK_FALSE(store.is_end(subs[1]));
  CHECK(store.is_end(subs[2]));
  CHECK(store.num_interior_vertices(s) == 2);
  CHECK(store.parameter(s, q.vertex) == 0.25);
  CHECK(store.end_subsegment(s, plc.segment(s).a) == subs[0]);
  CHECK(store.end_subsegment(s, plc.segment(s).b) == subs[2]);

  std::vector<Subsegment> at;
  store.subsegments_at(q.vertex, at);
  CHECK(at == std::vector<Subsegment>{subs[0], subs[1]});
  // At an input vertex: one subsegment per incident segment.
  at.clear();
  store.subsegments_at(a, at);
  CHECK(at.size() == plc.segments_at(plc.segment(s).a).size());
  CHECK(std::find(at.begin(), at.end(), subs[0]) != at.end());
  CHECK_NOTHROW(store.check_invariants());
}

TEST_CASE("bad segment points are refused with MeshingError and change nothing") {
  MeshStore store(small_plc());
  insert_plc_vertices(store);
  const Index s = segment_between(store.plc(), 0, 1);
  store.insert_on_segment(s, 0.5);
  const std::size_t n = store.num_vertices();
  CHECK_THROWS_AS(store.insert_on_segment(s, 0.5), MeshingError);  // not strictly between
  CHECK_THROWS_AS(store.insert_on_segment(s, 1.0), MeshingError);
  CHECK_THROWS_AS(store.insert_on_segment(s, 0.0), MeshingError);
  CHECK_THROWS_AS(store.insert_on_segment(s, std::nan("")), MeshingError);
  const std::vector<PointRequest> same{PointRequest::on_segment(s, 0.3), PointRequest::on_segment(s, 0.3)};
  CHECK_THROWS_AS(store.insert_batch(same), MeshingError);
  CHECK(store.num_vertices() == n);
  CHECK_NOTHROW(store.check_invariants());
  // A volume point equal to a vertex is a duplicate.
  CHECK_THROWS_AS(store.insert_in_volume(store.point(0)), MeshingError);
  CHECK(store.num_vertices() == n);
}

TEST_CASE("prospective neighbours are the neighbours an insertion then reports") {
  MeshStore store(small_plc());
  insert_plc_vertices(store);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.05, 1.2);
  for (int i = 0; i < 50; ++i) {
    const Vec3 p(u(rng), u(rng), u(rng));
    std::vector<Index> prospective;
    store.prospective_neighbors(p, prospective);
    const std::size_t before = store.num_vertices();
    const Insertion ins = store.insert_in_volume(p);
    CHECK(store.num_vertices() == before + 1);
    CHECK(ins.new_neighbors == prospective);
    CHECK(store.vertex(ins.vertex).owner.dim == FeatureDim::volume);
  }
  CHECK_NOTHROW(store.check_invariants());
}

TEST_CASE("N(v) is the distance to the nearest other vertex") {
  MeshStore store(small_plc());
  insert_plc_vertices(store);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 100; ++i) store.insert_in_volume(Vec3(u(rng), u(rng), u(rng)));
  for (Index v = 0; v < store.num_vertices(); ++v) {
    double best = std::numeric_limits<double>::infinity();
    for (Index w = 0; w < store.num_vertices(); ++w)
      if (w != v) best = std::min(best, (store.point(w) - store.point(v)).norm());
    CHECK(store.current_feature_size(v) == doctest::Approx(best).epsilon(1e-15));
  }
}

TEST_CASE("witnesses follow Definition 3 from owners and incidence") {
  MeshStore store(small_plc());
  insert_plc_vertices(store);
  const Plc& plc = store.plc();
  const Index s01 = segment_between(plc, 0, 1), s12 = segment_between(plc, 1, 2),
              s34 = segment_between(plc, 3, 4);
  // Chain on s01: 0 -- x -- y -- 1, so (x, y) is non-end and away from both vertices.
  const Index x = store.insert_on_segment(s01, 0.3).vertex;
  const Index y = store.insert_on_segment(s01, 0.6).vertex;
  const Index on12 = store.insert_on_segment(s12, 0.5).vertex;
  const Index on34 = store.insert_on_segment(s34, 0.5).vertex;
  const Index face_pt = store.insert_on_face(plc.faces_of_segment(s01)[0], Vec3(0.2, 0.2, 0)).vertex;
  const Index vol = store.insert_in_volume(Vec3(0.5, 0.5, 0.5)).vertex;
  const Index v0 = store.mesh_vertex(0), v1 = store.mesh_vertex(1), v2 = store.mesh_vertex(2),
              v3 = store.mesh_vertex(3);
  const Subsegment end0{s01, v0, x}, mid{s01, x, y}, end1{s01, y, v1};

  // A point on a segment meeting s01 at vertex 1 witnesses the subsegments away from 1.
  CHECK(store.is_fs1_witness(on12, end0));
  CHECK(store.is_fs1_witness(on12, mid));
  CHECK_FALSE(store.is_fs1_witness(on12, end1));
  // Input vertex 1 witnesses every subsegment not ending at it; vertex 2 all of them.
  CHECK(store.is_fs1_witness(v1, mid));
  CHECK(store.is_fs1_witness(v1, end0));
  CHECK_FALSE(store.is_fs1_witness(v1, end1));
  CHECK(store.is_fs1_witness(v2, end1));
  // A point on a disjoint segment witnesses all; points on s01 itself, in the face or in
  // the volume none.
  CHECK(store.is_fs1_witness(on34, end0));
  CHECK_FALSE(store.is_fs1_witness(y, end0));
  CHECK_FALSE(store.is_fs1_witness(face_pt, mid));
  CHECK_FALSE(store.is_fs1_witness(vol, mid));

  // lfs witnesses: a feature disjoint from s01 or from the face containing it.
  CHECK(store.is_lfs_witness(v3, mid));       // vertex 3 is disjoint from both
  CHECK(store.is_lfs_witness(on34, end1));
  CHECK(store.is_lfs_witness(v2, mid));       // vertex 2 is disjoint from s01
  CHECK_FALSE(store.is_lfs_witness(on12, mid));  // s12 meets s01 and lies in the face
  CHECK_FALSE(store.is_lfs_witness(face_pt, mid));
  CHECK_FALSE(store.is_lfs_witness(vol, mid));
  const Subsegment on_standalone{s34, v3, on34};
  CHECK(store.is_lfs_witness(face_pt, on_standalone));  // the face is disjoint from s34
}

TEST_CASE("batch insertion gives the same mesh and chains as one-by-one insertion") {
  std::vector<PointRequest> requests;
  const Plc plc = small_plc();
  const Index s01 = segment_between(plc, 0, 1), s34 = segment_between(plc, 3, 4);
  for (int k = 1; k < 10; ++k) requests.push_back(PointRequest::on_segment(s01, k / 10.0));
  for (int k = 7; k >= 1; --k) requests.push_back(PointRequest::on_segment(s34, k / 8.0));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 40; ++i) requests.push_back(PointRequest::in_volume(Vec3(u(rng), u(rng), u(rng))));
  requests.push_back(PointRequest::on_face(plc.faces_of_segment(s01)[0], Vec3(0.3, 0.3, 0), VertexKind::collar));

  MeshStore one(plc), batch(plc);
  insert_plc_vertices(one);
  insert_plc_vertices(batch);
  for (const PointRequest& r : requests) one.insert(r);
  const std::vector<Index> ids = batch.insert_batch(requests);
  REQUIRE(ids.size() == requests.size());
  for (std::size_t i = 0; i < requests.size(); ++i)
    CHECK(batch.vertex(ids[i]).owner == requests[i].owner);
  CHECK(geometric_tets(one) == geometric_tets(batch));
  for (const Index s : {s01, s34}) {
    std::vector<Subsegment> x, y;
    one.subsegments(s, x);
    batch.subsegments(s, y);
    REQUIRE(x.size() == y.size());
    for (std::size_t i = 0; i < x.size(); ++i) {
      CHECK(one.point(x[i].a) == batch.point(y[i].a));
      CHECK(one.point(x[i].b) == batch.point(y[i].b));
    }
  }
  const Index f = plc.faces_of_segment(s01)[0];
  CHECK(batch.face_record(f).vertices.size() == 1);
  CHECK(batch.face_record(f).collar_vertices.size() == 1);
  CHECK_NOTHROW(one.check_invariants());
  CHECK_NOTHROW(batch.check_invariants());
}

TEST_CASE("a duplicate in a batch is reported after the rest was inserted consistently") {
  MeshStore store(small_plc());
  insert_plc_vertices(store);
  const std::size_t n = store.num_vertices();
  const std::vector<PointRequest> batch{PointRequest::in_volume(Vec3(0.5, 0.5, 0.5)),
                                        PointRequest::in_volume(store.point(2)),
                                        PointRequest::in_volume(Vec3(0.4, 0.1, 0.3))};
  CHECK_THROWS_AS(store.insert_batch(batch), MeshingError);
  CHECK(store.num_vertices() == n + 2);
  CHECK_NOTHROW(store.check_invariants());
}

TEST_CASE("the vertex limit refuses an insertion before anything changes") {
  MeshStore store(small_plc());
  insert_plc_vertices(store);
  store.begin_stage("x");
  const std::size_t n = store.num_vertices();
  store.set_vertex_limit(n + 1);
  const std::vector<PointRequest> two{PointRequest::in_volume(Vec3(0.5, 0.5, 0.5)),
                                      PointRequest::in_volume(Vec3(0.4, 0.1, 0.3))};
  CHECK_THROWS_AS(store.insert_batch(two), VertexLimitError);
  CHECK(store.num_vertices() == n);
  CHECK_NOTHROW(store.insert_in_volume(Vec3(0.5, 0.5, 0.5)));
  try {
    store.insert_in_volume(Vec3(0.4, 0.1, 0.3));
    FAIL("no VertexLimitError");
  } catch (const VertexLimitError& e) {
    CHECK(e.stage() == "x");
    CHECK(e.limit() == n + 1);
    CHECK(std::string(e.what()).find("stage x: vertex limit of " + std::to_string(n + 1)) == 0);
  }
  CHECK(store.num_vertices() == n + 1);
  CHECK(store.stage_names()[store.vertex(static_cast<Index>(n)).stage] == "x");
}

TEST_CASE("only volume Steiner vertices can be removed; the mesh is then a fresh one of the rest") {
  MeshStore store(small_plc());
  insert_plc_vertices(store);
  const Index face_v = store.insert_on_face(0, Vec3(0.3, 0.3, 0)).vertex;
  const Index seg_v = store.insert_on_segment(segment_between(store.plc(), 3, 4), 0.5).vertex;
  const Index vol = store.insert_in_volume(Vec3(0.5, 0.5, 0.5)).vertex;
  const Index vol2 = store.insert_in_volume(Vec3(0.4, 0.1, 0.3)).vertex;
  const std::size_t n = store.num_vertices();
  for (const Index v : {store.mesh_vertex(0), face_v, seg_v, static_cast<Index>(n)})
    CHECK_THROWS_AS(store.remove_volume_vertex(v), std::invalid_argument);
  CHECK(store.num_alive_vertices() == n);
  store.remove_volume_vertex(vol);
  CHECK(store.is_removed(vol));
  CHECK_FALSE(store.is_removed(vol2));
  CHECK(store.num_vertices() == n);
  CHECK(store.num_alive_vertices() == n - 1);
  CHECK_THROWS_AS(store.remove_volume_vertex(vol), std::invalid_argument);
  CHECK_NOTHROW(store.check_invariants());
  // The same tets as a store that never had the vertex.
  MeshStore fresh(small_plc());
  insert_plc_vertices(fresh);
  fresh.insert_on_face(0, Vec3(0.3, 0.3, 0));
  fresh.insert_on_segment(segment_between(fresh.plc(), 3, 4), 0.5);
  fresh.insert_in_volume(Vec3(0.4, 0.1, 0.3));
  CHECK(geometric_tets(store) == geometric_tets(fresh));
  // The vertex limit counts the vertices that exist.
  store.set_vertex_limit(n);
  CHECK_NOTHROW(store.insert_in_volume(Vec3(0.6, 0.2, 0.4)));
  CHECK_THROWS_AS(store.insert_in_volume(Vec3(0.1, 0.6, 0.4)), VertexLimitError);
}
