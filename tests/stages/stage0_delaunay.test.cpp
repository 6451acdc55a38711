// Step 0: the Delaunay tetrahedralization of the input points and the 26 box points.
#include "sharpmesh/stages/stage0_delaunay.hpp"

#include "stage_test_util.hpp"

#include <doctest/doctest.h>

using namespace sharpmesh;
using namespace sharpmesh::test;

namespace {

void check_stage0(const std::string& name) {
  CAPTURE(name);
  const Plc plc = load_plc(name);
  Pipeline p = run_until(plc, "0");
  const MeshStore& store = p.store();
  std::string why;
  CHECK_MESSAGE(store.delaunay().is_valid(&why), why);
  CHECK_NOTHROW(store.check_invariants());
  CHECK(store.num_vertices() == plc.num_input_points() + 26);
  std::size_t input = 0, corners = 0, mids = 0, centres = 0;
  for (Index v = 0; v < store.num_vertices(); ++v) {
    const VertexRecord& r = store.vertex(v);
    CHECK(store.stage_names()[r.stage] == "0");
    if (r.kind == VertexKind::input) {
      ++input;
      CHECK(r.owner.dim == FeatureDim::vertex);
      CHECK(store.point(v) == plc.point(r.owner.id));
    } else {
      REQUIRE(r.kind == VertexKind::box);
      if (r.owner.dim == FeatureDim::vertex) {
        ++corners;
        CHECK(plc.is_box_vertex(r.owner.id));
      } else if (r.owner.dim == FeatureDim::segment) {
        ++mids;
        CHECK(plc.segment(r.owner.id).box);
        CHECK(r.t == 0.5);
        const PlcSegment& s = plc.segment(r.owner.id);
        CHECK((store.point(v) - 0.5 * (plc.point(s.a) + plc.point(s.b))).norm() <=
              1e-15 * (plc.box_hi() - plc.box_lo()).norm());
      } else {
        REQUIRE(r.owner.dim == FeatureDim::face);
        ++centres;
        CHECK(plc.face(r.owner.id).box);
      }
    }
  }
  CHECK(input == plc.num_input_points());
  CHECK(corners == 8);
  CHECK(mids == 12);
  CHECK(centres == 6);
  // Every box segment now has two subsegments, every input segment one.
  for (Index s = 0; s < plc.num_segments(); ++s)
    CHECK(store.num_interior_vertices(s) == (plc.segment(s).box ? 1u : 0u));
  CHECK(p.reports()[0].counter("box points") == 26);
}

}  // namespace

TEST_CASE("after 0 the 3D mesh is valid and holds the input points plus 26 box points") {
  for (const std::string& name : small_generated()) check_stage0(name);
}

TEST_CASE("after 0 the 3D mesh is valid and holds the input points plus 26 box points (real inputs)"
          * doctest::test_suite("needs:corpus")) {
  for (const std::string& name : small_real()) check_stage0(name);
}

TEST_CASE("stage 0 refuses a store that already has vertices") {
  const Plc plc = load_plc("cube");
  Pipeline p = run_until(plc, "0");
  Stage0Delaunay again;
  PipelineOptions o;
  CHECK_THROWS_AS(again.run(p.store(), RunContext("0", o)), std::logic_error);
}
