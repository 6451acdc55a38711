// The default pipeline: thread-count independence, the vertex limit, other compositions.
#include "sharpmesh/stages/default_pipeline.hpp"

#include "stage_test_util.hpp"
#include "sharpmesh/stages/stage0_delaunay.hpp"
#include "sharpmesh/stages/stage1a_groom.hpp"
#include "sharpmesh/stages/stage2a_split.hpp"

#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <array>
#include <set>

using namespace sharpmesh;
using namespace sharpmesh::test;

namespace {

struct Snapshot {
  std::vector<Vec3> points;
  std::vector<VertexRecord> records;
  std::set<std::array<Index, 4>> tets;
  std::vector<std::size_t> counts;  // vertices after each stage
};

Snapshot mesh_with_threads(const Plc& plc, int threads, int parts) {
  MeshOptions o = quiet_options(parts);
  o.pipeline.threads = threads;
  o.pipeline.check_invariants = false;
  Pipeline p = make_default_pipeline(plc, o, "2a");
  Snapshot snap;
  p.add_snapshot_observer(
      [&](const MeshStore& s, const StageReport&) { snap.counts.push_back(s.num_vertices()); });
  p.run();
  const MeshStore& store = p.store();
  for (Index v = 0; v < store.num_vertices(); ++v) {
    snap.points.push_back(store.point(v));
    snap.records.push_back(store.vertex(v));
  }
  store.delaunay().for_each_finite_tet([&](Delaunay3::TetId t) {
    std::array<Index, 4> q{};
    for (int i = 0; i < 4; ++i) q[i] = store.delaunay().tet_vertex(t, i);
    std::sort(q.begin(), q.end());
    snap.tets.insert(q);
  });
  return snap;
}

void check_thread_independence(const std::string& name) {
  CAPTURE(name);
  const Plc plc = load_plc(name);
  for (const int parts : {4, 2}) {
    Snapshot one, two;
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
      one = mesh_with_threads(plc, 1, parts);
    }
    {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
      two = mesh_with_threads(plc, 2, parts);
    }
    CHECK(one.counts == two.counts);
    REQUIRE(one.points.size() == two.points.size());
    bool same_points = true, same_records = true;
    for (std::size_t i = 0; i < one.points.size(); ++i) {
      same_points &= one.points[i] == two.points[i];
      const VertexRecord &x = one.records[i], &y = two.records[i];
      same_records &= x.owner == y.owner && x.kind == y.kind && x.stage == y.stage && x.t == y.t;
    }
    CHECK(same_points);
    CHECK(same_records);
    CHECK(one.tets == two.tets);
  }
}

}  // namespace

TEST_CASE("the same mesh with 1 and 2 threads") {
  for (const std::string name : {"wheel20", "fan"}) check_thread_independence(name);
}

TEST_CASE("the same mesh with 1 and 2 threads (real inputs)"
          * doctest::test_suite("needs:corpus")) {
  check_thread_independence("real/example.poly");
}

TEST_CASE("the vertex limit stops a stage with the documented error and a consistent mesh") {
  const Plc plc = load_plc("pyramid");
  // Step 0 gives 5 + 26 = 31 vertices, Step 1a 16 more (47); 1b needs more than 60.
  MeshOptions o = quiet_options();
  o.pipeline.max_vertices = 60;
  Pipeline p = make_default_pipeline(plc, o);
  p.run_until("1a");
  CHECK(p.store().num_vertices() == 47);
  try {
    p.run();
    FAIL("no VertexLimitError");
  } catch (const VertexLimitError& e) {
    const std::string what = e.what();
    CHECK(e.stage() == "1b");
    CHECK(e.limit() == 60);
    CHECK(what.find("stage 1b") != std::string::npos);
    CHECK(what.find("vertex limit of 60") != std::string::npos);
  }
  CHECK(p.done());
  REQUIRE(p.reports().size() == 3);
  CHECK_FALSE(p.reports()[2].completed);
  CHECK(p.store().num_vertices() <= 60);
  CHECK_NOTHROW(p.store().check_invariants());
  // A batch stage refuses the whole batch: 2a after 0 and 1a would need more than 60.
  Pipeline q(plc, o.pipeline);
  q.add(make_stage0()).add(make_stage1a()).add(make_stage2a(4));
  CHECK_THROWS_AS(q.run(), VertexLimitError);
  CHECK(q.store().num_vertices() == 47);
}

TEST_CASE("a pipeline without 1b runs: 0, 1a, 2a") {
  const Plc plc = load_plc("wheel12");
  PipelineOptions o;
  o.log_progress = false;
  o.check_invariants = true;
  Pipeline p(plc, o);
  p.add(make_stage0()).add(make_stage1a()).add(make_stage2a(2));
  p.run();
  REQUIRE(p.reports().size() == 3);
  std::size_t input_segments = 0;
  for (Index s = 0; s < plc.num_segments(); ++s) input_segments += plc.segment(s).box ? 0 : 1;
  // 1a: three subsegments per input segment; box segments have two each.
  CHECK(p.reports()[2].inserted == 3 * input_segments + 2 * 12);
  CHECK(p.store().num_vertices() == plc.num_input_points() + 26 + 2 * input_segments +
                                        3 * input_segments + 24);
}

TEST_CASE("--until names a default stage") {
  const Plc plc = load_plc("cube");
  CHECK(default_stage_names() == std::vector<std::string>{"0", "1a", "1b", "2a", "2b", "2c", "3"});
  CHECK_THROWS_AS(make_default_pipeline(plc, quiet_options(), "4"), InputError);
  CHECK_THROWS_AS(make_default_pipeline(plc, quiet_options(), "2"), InputError);
  Pipeline p = make_default_pipeline(plc, quiet_options(), "1a");
  CHECK(p.num_stages() == 2);
  CHECK(make_default_pipeline(plc, quiet_options()).num_stages() == 7);
  CHECK(make_default_pipeline(plc, quiet_options(), "2c").num_stages() == 6);
}
