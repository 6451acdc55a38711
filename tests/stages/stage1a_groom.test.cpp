// Step 1a: grooming at N(q)/3 from every input endpoint.
#include "sharpmesh/stages/stage1a_groom.hpp"

#include "stage_test_util.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <limits>

using namespace sharpmesh;
using namespace sharpmesh::test;

namespace {

// N(q) in the Step 0 mesh by brute force: the distance to the nearest other Step 0 point.
double step0_nearest(const MeshStore& store, Index q) {
  double best = std::numeric_limits<double>::infinity();
  for (Index v = 0; v < store.num_vertices(); ++v)
    if (v != q && store.stage_names()[store.vertex(v).stage] == "0")
      best = std::min(best, (store.point(v) - store.point(q)).norm());
  return best;
}

void check_groomed(const std::string& name) {
  CAPTURE(name);
  const Plc plc = load_plc(name);
  Pipeline p = run_until(plc, "1a");
  const MeshStore& store = p.store();
  std::vector<Index> nb;
  for (Index s = 0; s < plc.num_segments(); ++s) {
    if (plc.segment(s).box) continue;
    CAPTURE(s);
    REQUIRE(store.num_interior_vertices(s) == 2);
    for (Index pv : {plc.segment(s).a, plc.segment(s).b}) {
      const Subsegment e = store.end_subsegment(s, pv);
      const Index q = store.mesh_vertex(pv);
      const Index w = e.a == q ? e.b : e.a;
      CHECK(store.vertex(w).kind == VertexKind::steiner);
      CHECK(store.stage_names()[store.vertex(w).stage] == "1a");
      const double n0 = step0_nearest(store, q);
      CHECK(std::abs(store.length(e) - n0 / 3) <= kLemmaSlack * n0);
      store.neighbors(q, nb);
      CHECK_MESSAGE(std::binary_search(nb.begin(), nb.end(), w),
                    "end segment of segment " << s << " at vertex " << pv << " is not a mesh edge");
    }
  }
}

}  // namespace

TEST_CASE("after 1a each end segment has length N(q)/3 and is an edge of the 3D mesh") {
  for (const std::string& name : small_generated()) check_groomed(name);
}

TEST_CASE("after 1a each end segment has length N(q)/3 and is an edge of the 3D mesh (real inputs)"
          * doctest::test_suite("needs:corpus")) {
  for (const std::string& name : small_real()) check_groomed(name);
}

TEST_CASE("1a adds two points on every input segment and none on the box") {
  const Plc plc = load_plc("wheel20");
  Pipeline p = run_until(plc, "1a");
  std::size_t input_segments = 0;
  for (Index s = 0; s < plc.num_segments(); ++s) input_segments += plc.segment(s).box ? 0 : 1;
  const StageReport& r = p.reports()[1];
  CHECK(r.inserted == 2 * input_segments);
  CHECK(r.counter("points on input segments") == 2 * input_segments);
  CHECK(r.counter("points on box segments") == 0);
  CHECK(p.store().num_vertices() == plc.num_input_points() + 26 + 2 * input_segments);
}

TEST_CASE("1a on a hand-made PLC: segments at a sharp vertex are groomed at the same distance") {
  // Two segments from the origin at 5 degrees, and a third, disjoint one.
  PlcInput in;
  in.source = "hand-made";
  const double a = 5.0 * 3.14159265358979323846 / 180;
  in.points = {{0, 0, 0}, {1, 0, 0}, {std::cos(a), std::sin(a), 0}, {0, 0, 0.7}, {0.5, 0.5, 0.9}};
  in.segments = {{0, 1, 0, 0}, {0, 2, 0, 0}, {3, 4, 0, 0}};
  Plc::Options po;
  po.box_margin = 1.0;  // keep the box points farther than 0.7 from the origin
  const Plc plc = Plc::build(in, po);
  Pipeline p = run_until(plc, "1a");
  const MeshStore& store = p.store();
  const double l0 = store.length(store.end_subsegment(0, 0));
  const double l1 = store.length(store.end_subsegment(1, 0));
  CHECK(std::abs(l0 - l1) <= kLemmaSlack * l0);
  // N(origin) is the distance to the nearer of (1,0,0)/(cos,sin,0) and (0,0,0.7): 0.7.
  CHECK(std::abs(l0 - 0.7 / 3) <= kLemmaSlack);
}
