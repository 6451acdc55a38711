// The Mesher (stages/mesher.hpp): the domain and strategy decided from the input, the
// direct Step 3 on inputs without small angles, the fallback to the paper's steps when the
// direct refinement cascades, and what each run guarantees: the mesh conforms, is
// Delaunay, and every tet above kappa is near a collar (Theorem 4).
#include "sharpmesh/stages/mesher.hpp"

#include "sharpmesh/io/to_tet_mesh.hpp"
#include "sharpmesh/modules/conformity.hpp"
#include "sharpmesh/modules/quality_report.hpp"
#include "sharpmesh/modules/regions.hpp"
#include "tests/stages/mesher_test_util.hpp"
#include "tools/gen/generators.hpp"

#include <doctest/doctest.h>
#include <tbb/global_control.h>

#include <string>

using namespace sharpmesh;
using sharpmesh::test::mesher_quality;
using sharpmesh::test::quiet;

namespace {

// The mesh of `m` conforms, is a valid Delaunay tetrahedralization, and satisfies
// Theorem 4 over the tets Step 3 refined (the domain's when domain_only).
void check_result(const Mesher& m, double kappa) {
  const MeshStore& store = m.pipeline().store();
  const ConformityReport c = check_conformity(store);
  INFO(c.summary());
  CHECK(c.conforms());
  CHECK(mesher_quality(m, kappa).theorem4_holds());
}

}  // namespace

TEST_CASE("plan: the domain where the input encloses volume, the box where it does not") {
  const MeshOptions o = quiet();
  const MeshPlan cube = plan_mesh(Plc::build(gen::cube()), o);
  CHECK(cube.domain_only);
  CHECK(cube.box_margin == o.domain_box_margin);
  const MeshPlan open = plan_mesh(Plc::build(gen::lshape_hole()), o);
  CHECK_FALSE(open.domain_only);
  CHECK(open.box_margin == o.box_margin);
  MeshOptions box = o;
  box.domain = Domain::box;
  CHECK_FALSE(plan_mesh(Plc::build(gen::cube()), box).domain_only);
  MeshOptions enclosed = o;
  enclosed.domain = Domain::enclosed;
  CHECK(plan_mesh(Plc::build(gen::cube()), enclosed).domain_only);
  CHECK_THROWS_AS(plan_mesh(Plc::build(gen::lshape_hole()), enclosed), InputError);
}

TEST_CASE("plan: Step 3 right after Step 0 only without small angles, for the lean strategy") {
  const MeshOptions o = quiet();
  for (const std::string name : {"cube", "nested_cubes", "tjunction", "lshape_hole"}) {
    CAPTURE(name);
    const MeshPlan p = plan_mesh(Plc::build(gen::example(name)), o);
    CHECK(p.direct);
    CHECK(p.feature_gap > 0);
  }
  // The pyramid's smallest angle, 48.2 degrees between segments, is above 45.
  CHECK(plan_mesh(Plc::build(gen::pyramid()), o).direct);
  for (const std::string name : {"needle", "cube_slit2deg", "wheel12", "cone"}) {
    CAPTURE(name);  // smallest angles 1, 2, 30 and 2.5 degrees
    CHECK_FALSE(plan_mesh(Plc::build(gen::example(name)), o).direct);
  }
  MeshOptions paper = o;
  paper.strategy = Strategy::paper;
  CHECK_FALSE(plan_mesh(Plc::build(gen::cube()), paper).direct);
  CHECK_FALSE(plan_mesh(Plc::build(gen::cube()), o, "2b").direct);
}

TEST_CASE("direct: the cube and the pyramid are their corners, the nested cubes and the "
          "T-junction stay small") {
  struct Row {
    const char* name;
    std::size_t max_vertices;
  };
  for (const Row r : {Row{"cube", 8}, Row{"pyramid", 5}, Row{"nested_cubes", 100},
                      Row{"tjunction", 40}}) {
    CAPTURE(std::string(r.name));
    Mesher m = mesh(gen::example(r.name), quiet());
    CHECK(m.strategy() == "direct");
    CHECK(m.abandoned().empty());
    const TetMesh out = domain_mesh(m.pipeline().store());
    CHECK(out.points.size() <= r.max_vertices);
    check_result(m, 2);
  }
}

TEST_CASE("a direct attempt that cascades gives way to the paper's steps, which conform") {
  // A tetrahedron with a 15 degree dihedral angle, tried directly (direct_angle 0): the
  // refinement cascades in the wedge (vertex 388 lands 0.0068 from vertex 363, below 1/32
  // of the feature gap 0.25), and the paper's steps mesh it.
  MeshOptions o = quiet();
  o.lean.direct_angle = 0;
  Mesher m = mesh(gen::needle(15), o);
  CHECK(m.strategy() == "paper");
  REQUIRE_FALSE(m.abandoned().empty());
  CHECK(m.abandoned().back().stage == "3");
  CHECK_FALSE(m.abandoned().back().completed);
  CHECK(m.fallback_reason().find("refinement cascade") != std::string::npos);
  // 0, 1a, 1b, 2a, 2b, 2c, 3 on a fresh store, coarsening and the sliver stage
  REQUIRE(m.pipeline().reports().size() == 9);
  CHECK(m.pipeline().reports().back().stage == "slivers");
  check_result(m, 2);
}

TEST_CASE("the cascade guard throws on an insertion too close to a neighbour, not otherwise") {
  MeshOptions o = quiet();
  o.lean.cascade_fraction = 1;
  for (const std::string name : {"cube", "nested_cubes"}) {
    CAPTURE(name);
    PlcInput in = gen::example(name);
    const MeshPlan plan = plan_mesh(Plc::build(in), o);
    REQUIRE(plan.direct);
    const Plc plc = Plc::build(in, o.plc_options(plan.domain_only));
    MeshPlan tight = plan;
    tight.feature_gap = 1e9;  // every insertion is closer than that to a neighbour
    Pipeline p = make_planned_pipeline(plc, tight, o);
    if (name == "cube")
      CHECK_NOTHROW(p.run());  // its 8 corners conform: Step 3 inserts nothing
    else
      CHECK_THROWS_AS(p.run(), CascadeError);
  }
}

TEST_CASE("the Mesher's result does not depend on the thread count") {
  for (const std::string name : {"nested_cubes", "tjunction"}) {
    CAPTURE(name);
    std::vector<TetMesh> out;
    for (const int threads : {1, 2}) {
      tbb::global_control c(tbb::global_control::max_allowed_parallelism, threads);
      MeshOptions o = quiet();
      o.pipeline.threads = threads;
      out.push_back(domain_mesh(mesh(gen::example(name), o).pipeline().store()));
    }
    CHECK(out[0].points == out[1].points);
    CHECK(out[0].tets.size() == out[1].tets.size());
  }
}

TEST_CASE("collar after 1b: Steps 0, 1a, 1b, 2c, 3 where Lemma 7 holds after 2c, fewer vertices") {
  MeshOptions o = quiet();
  o.lean.collar_after_1b = true;
  Mesher m = mesh(gen::example("cube_slit2deg"), o);
  CHECK(m.plan().collar_after_1b);
  CHECK(m.strategy() == "collar after 1b");
  CHECK(m.abandoned().empty());
  std::vector<std::string> stages;
  for (const StageReport& r : m.pipeline().reports()) stages.push_back(r.stage);
  CHECK(stages == std::vector<std::string>{"0", "1a", "1b", "2c", "lemma 7", "3", "coarsen", "slivers"});
  check_result(m, 2);
  MeshOptions off = quiet();
  off.lean.collar_after_1b = false;
  Mesher paper = mesh(gen::example("cube_slit2deg"), off);
  CHECK(paper.strategy() == "paper");
  // 2c on the 1b vertices: 281 against 711 (measured), and far fewer after Step 3.
  CHECK(3 * m.pipeline().store().num_vertices() < 2 * paper.pipeline().store().num_vertices());
}

TEST_CASE("collar after 1b gives way to the paper's steps where Lemma 7 fails without 2a and 2b") {
  // The 12-spoke wheel: end subsegments at the hub whose circumballs meet the disjoint
  // plane (2b's local-feature-size bound is what keeps them off it).
  MeshOptions o = quiet();
  o.lean.collar_after_1b = true;
  Mesher m = mesh(gen::example("wheel12"), o);
  CHECK(m.strategy() == "paper");
  REQUIRE_FALSE(m.abandoned().empty());
  CHECK(m.abandoned().back().stage == "lemma 7");
  CHECK_FALSE(m.abandoned().back().completed);
  CHECK(m.fallback_reason().find("Lemma 7 does not hold") != std::string::npos);
  CHECK(m.pipeline().reports().size() == 9);  // the paper's seven, coarsening, slivers
  check_result(m, 2);
  // On by default where the paper's steps run; never where the direct attempt runs.
  CHECK(plan_mesh(Plc::build(gen::example("wheel12")), quiet()).collar_after_1b);
  MeshOptions off = quiet();
  off.lean.collar_after_1b = false;
  CHECK_FALSE(plan_mesh(Plc::build(gen::example("wheel12")), off).collar_after_1b);
  CHECK_FALSE(plan_mesh(Plc::build(gen::cube()), o).collar_after_1b);
}
