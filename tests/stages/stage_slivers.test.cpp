// The sliver stage (stages/stage_slivers.hpp): after it, no tet away from the collar has
// a dihedral angle below the threshold (unless the budget ran out, which the counters
// say), the mesh still conforms, and Theorem 4 still holds; the budget bounds the splits.
#include "sharpmesh/stages/stage_slivers.hpp"

#include "sharpmesh/modules/conformity.hpp"
#include "sharpmesh/modules/quality_report.hpp"
#include "sharpmesh/modules/regions.hpp"
#include "sharpmesh/stages/mesher.hpp"
#include "tests/stages/mesher_test_util.hpp"
#include "tools/gen/generators.hpp"

#include <doctest/doctest.h>

#include <string>
#include <vector>

using namespace sharpmesh;
using sharpmesh::test::quiet;

namespace {

QualityReport report(const Mesher& m, double kappa) { return test::mesher_quality(m, kappa); }

const StageReport& last_report(const Mesher& m) { return m.pipeline().reports().back(); }

}  // namespace

TEST_CASE("the sliver stage lifts every dihedral angle away from the collar above its threshold") {
  // A 15-degree needle (the paper's steps, a collar) and the L-shape with a hole (direct,
  // the whole box): both have tets below 10 degrees away from the collar after Step 3.
  struct Case {
    PlcInput input;
    std::string name;
  };
  for (const Case& c : {Case{gen::needle(15), "needle 15"}, Case{gen::lshape_hole(), "lshape_hole"}}) {
    CAPTURE(c.name);
    MeshOptions off = quiet();
    off.slivers.enabled = false;
    Mesher before = mesh(c.input, off);
    const QualityReport q0 = report(before, 2);
    REQUIRE(q0.small_dihedral_not_near_collar[2] > 0);  // something to do

    for (double angle : {5.0, 10.0}) {
      CAPTURE(angle);
      MeshOptions o = quiet();
      o.slivers.min_dihedral = angle;
      Mesher m = mesh(c.input, o);
      REQUIRE(last_report(m).stage == "slivers");
      CHECK(last_report(m).completed);
      CHECK(last_report(m).counter("insertions counted against the sliver budget") > 0);
      CHECK(last_report(m).counter("slivers left over the budget") == 0);
      CHECK(m.pipeline().store().num_vertices() > before.pipeline().store().num_vertices());
      const ConformityReport cr = check_conformity(m.pipeline().store());
      INFO(cr.summary());
      CHECK(cr.conforms());
      const QualityReport q = report(m, 2);
      CHECK(q.theorem4_holds());
      CHECK(q.min_dihedral_not_near_collar >= angle);
      CHECK(q.small_dihedral_not_near_collar[angle == 5.0 ? 1 : 2] == 0);
    }
  }
}

TEST_CASE("the sliver stage stops proposing slivers at its budget, and the mesh still conforms") {
  MeshOptions o = quiet();
  o.slivers.min_dihedral = 20;
  o.slivers.budget = 1e-9;  // 64 splits
  Mesher m = mesh(gen::needle(15), o);
  const StageReport& r = last_report(m);
  REQUIRE(r.stage == "slivers");
  CHECK(r.counter("sliver budget") == 64);
  // The proposal that reaches the budget may force a few lower-level splits more (22 with the
  // collar height jitter, measured).
  CHECK(r.counter("insertions counted against the sliver budget") >= 64);
  CHECK(r.counter("insertions counted against the sliver budget") < 64 + 32);
  CHECK(r.counter("slivers left over the budget") > 0);
  CHECK(check_conformity(m.pipeline().store()).conforms());
  CHECK(report(m, 2).theorem4_holds());
}

TEST_CASE("the sliver stage leaves a mesh without slivers alone, and is left out when disabled") {
  MeshOptions o = quiet();
  Mesher m = mesh(gen::cube(), o);
  CHECK(last_report(m).stage == "slivers");
  CHECK(last_report(m).counter("insertions counted against the sliver budget") == 0);
  CHECK(m.pipeline().store().num_vertices() == 34);  // the cube's 8 and the box's 26
  o.slivers.enabled = false;
  Mesher off = mesh(gen::cube(), o);
  CHECK(last_report(off).stage == "coarsen");
  // --until asks for the paper's steps only.
  Mesher until = mesh(gen::cube(), quiet(), "3");
  CHECK(last_report(until).stage == "3");
}

TEST_CASE("the sliver stage refuses thresholds and budgets out of range") {
  SliverOptions s;
  for (double a : {0.0, -1.0, 60.5, 1.0 / 0.0}) {
    s.min_dihedral = a;
    CHECK_THROWS_AS(make_sliver_stage({}, s), InputError);
  }
  s = {};
  for (double b : {0.0, -1.0, 1.0 / 0.0}) {
    s.budget = b;
    CHECK_THROWS_AS(make_sliver_stage({}, s), InputError);
  }
  s = {};
  s.min_dihedral = 60;
  CHECK(make_sliver_stage({}, s) != nullptr);
}

TEST_CASE("the sliver stage first moves volume vertices off slivers: only those move, the mesh conforms") {
  MeshOptions with = quiet();
  MeshOptions without = quiet();
  without.slivers.move = false;
  const Mesher m = mesh(gen::needle(15), with);
  const Mesher n = mesh(gen::needle(15), without);
  const StageReport& r = last_report(m);
  REQUIRE(r.stage == "slivers");
  CHECK(r.counter("sliver vertices moved") > 0);
  CHECK(r.counter("sliver vertices weighed for a move") >= r.counter("sliver vertices moved"));
  CHECK(last_report(n).counter("sliver vertices moved") == 0);
  const MeshStore& a = m.pipeline().store();
  const MeshStore& b = n.pipeline().store();
  CHECK(check_conformity(a).conforms());
  const QualityReport q = report(m, 2);
  CHECK(q.theorem4_holds());
  CHECK(q.min_dihedral_not_near_collar >= 10);
  // The vertices before the stage: the same in both runs but for moved volume vertices.
  std::size_t moved = 0;
  for (Index v = 0; v < a.num_vertices() && v < b.num_vertices(); ++v) {
    if (a.is_removed(v) || b.is_removed(v) || a.vertex(v).stage >= a.stage_names().size()) continue;
    if (a.stage_names()[a.vertex(v).stage] == "slivers") continue;  // inserted by the stage
    if (a.point(v) == b.point(v)) continue;
    ++moved;
    CHECK(a.vertex(v).owner.dim == FeatureDim::volume);
    CHECK(a.vertex(v).kind == VertexKind::steiner);
  }
  CHECK(moved > 0);
  CHECK(moved <= r.counter("sliver vertices moved"));
}
