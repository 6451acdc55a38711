// The coarsening stage (stages/stage_coarsen.hpp): it removes only Steiner vertices of the
// volume, the mesh stays valid, conforming Delaunay and within Theorem 4, no removal makes
// a tet flatter than the rule allows, every vertex it kept would break the rule if removed
// (the queue leaves none unweighed), and the result does not depend on the thread count.
#include "sharpmesh/stages/stage_coarsen.hpp"

#include "sharpmesh/io/to_tet_mesh.hpp"
#include "sharpmesh/kernels/constructions.hpp"
#include "sharpmesh/modules/conformity.hpp"
#include "sharpmesh/modules/quality_report.hpp"
#include "sharpmesh/stages/mesher.hpp"
#include "tests/stages/mesher_test_util.hpp"
#include "tools/gen/generators.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

using namespace sharpmesh;
using sharpmesh::test::quiet;

namespace {

const StageReport& stage_report(const Mesher& m, std::string_view name) {
  for (const StageReport& r : m.pipeline().reports())
    if (r.stage == name) return r;
  throw std::runtime_error("no stage " + std::string(name));
}

double flat(const MeshStore& s, const std::array<Index, 4>& v) {
  return smallest_dihedral_cosine(s.point(v[0]), s.point(v[1]), s.point(v[2]), s.point(v[3]));
}

// Would removing v be allowed by the stage's rule (kappa; the smallest angle of the new
// tets at least min(floor, the smallest of the tets they replace), compared by cosines)?
bool removable(const MeshStore& s, Index v, double kappa, double floor_degrees) {
  const Delaunay3& dt = s.delaunay();
  std::vector<std::array<Delaunay3::VertexId, 4>> fill;
  if (!dt.removal_fill(v, fill)) return false;
  double fill_flat = -1;
  for (const auto& t : fill) {
    if (!(radius_edge_ratio(s.point(t[0]), s.point(t[1]), s.point(t[2]), s.point(t[3])) <= kappa))
      return false;
    fill_flat = std::max(fill_flat, flat(s, {t[0], t[1], t[2], t[3]}));
  }
  if (fill_flat <= std::cos(floor_degrees * std::numbers::pi / 180)) return true;
  std::vector<Delaunay3::TetId> star;
  dt.incident_tets(v, star);
  double star_flat = -1;
  for (const auto t : star)
    star_flat = std::max(star_flat, flat(s, {dt.tet_vertex(t, 0), dt.tet_vertex(t, 1),
                                             dt.tet_vertex(t, 2), dt.tet_vertex(t, 3)}));
  return fill_flat <= star_flat;
}

MeshOptions coarsen_only() {
  MeshOptions o = quiet();
  o.slivers.enabled = false;  // the coarsening stage's result is the mesh
  return o;
}

}  // namespace

TEST_CASE("coarsening removes volume Steiner vertices only, and the mesh stays conforming Delaunay") {
  struct Case {
    PlcInput input;
    std::string name;
    bool removes;  // some vertex goes (measured; the L-shape's Step 3 leaves none to spare)
  };
  // A 15-degree needle (the paper's steps, a collar), the L-shape with a hole (Step 3
  // right after Step 0, the whole box) and a 4-degree slit cube (collar after 1b).
  for (const Case& c : {Case{gen::needle(15), "needle 15", true},
                        Case{gen::lshape_hole(), "lshape_hole", false},
                        Case{gen::cube_slit(4), "cube_slit 4", true}}) {
    CAPTURE(c.name);
    MeshOptions off = coarsen_only();
    off.coarsen.enabled = false;
    const Mesher before = mesh(c.input, off);
    const Mesher m = mesh(c.input, coarsen_only());
    const MeshStore& s = m.pipeline().store();
    const StageReport& r = m.pipeline().reports().back();
    REQUIRE(r.stage == "coarsen");
    CHECK(r.completed);
    const std::size_t removed = r.counter("removed");
    CHECK((removed > 0) == c.removes);
    CHECK(r.counter("candidates") >= removed);
    CHECK(s.num_alive_vertices() + removed == s.num_vertices());
    // The same Step 3 before it: the stage removes, and only volume Steiner vertices.
    REQUIRE(s.num_vertices() == before.pipeline().store().num_vertices());
    for (Index v = 0; v < s.num_vertices(); ++v) {
      if (!s.is_removed(v)) continue;
      CHECK(s.vertex(v).owner.dim == FeatureDim::volume);
      CHECK(s.vertex(v).kind == VertexKind::steiner);
    }
    CHECK_NOTHROW(s.check_invariants());
    const ConformityReport cr = check_conformity(s);
    INFO(cr.summary());
    CHECK(cr.conforms());
    const QualityReport q = test::mesher_quality(m, 2);
    CHECK(q.theorem4_holds());
    const QualityReport q0 = test::mesher_quality(before, 2);
    CHECK(q.min_dihedral >= std::min(q0.min_dihedral, 10.0) - 1e-9);
    // Every candidate left was weighed after its last neighbour went: removing it would
    // break the rule.
    std::size_t left = 0;
    for (Index v = 0; v < s.num_vertices(); ++v) {
      if (s.is_removed(v) || s.vertex(v).owner.dim != FeatureDim::volume ||
          s.vertex(v).kind != VertexKind::steiner)
        continue;
      ++left;
      CHECK_FALSE(removable(s, v, 2, 10));
    }
    CHECK(left + removed == r.counter("candidates"));
    // The mesh written leaves the removed vertices out and numbers the others densely.
    const TetMesh tm = to_tet_mesh(s);
    CHECK(tm.points.size() == s.num_alive_vertices());
    CHECK(tm.tets.size() == s.delaunay().num_finite_tets());
    for (const auto& t : tm.tets)
      for (const std::uint32_t v : t) CHECK(v < tm.points.size());
  }
}

TEST_CASE("coarsening gives the same mesh with one thread and with two") {
  auto run = [](int threads) {
    MeshOptions o = coarsen_only();
    o.pipeline.threads = threads;
    const Mesher m = mesh(gen::needle(15), o);
    const TetMesh t = to_tet_mesh(m.pipeline().store());
    return std::make_pair(t.points, t.tets);
  };
  const auto one = run(1), two = run(2);
  CHECK(one.first == two.first);
  CHECK(one.second == two.second);
}

TEST_CASE("coarsening then the sliver stage: both run by default, in that order, and the mesh conforms") {
  const Mesher m = mesh(gen::needle(15), quiet());
  const auto& reports = m.pipeline().reports();
  REQUIRE(reports.size() >= 3);
  CHECK(reports[reports.size() - 2].stage == "coarsen");
  CHECK(reports.back().stage == "slivers");
  CHECK(stage_report(m, "coarsen").counter("removed") > 0);
  CHECK(check_conformity(m.pipeline().store()).conforms());
  CHECK(test::mesher_quality(m, 2).theorem4_holds());
  // Left out when disabled, and by --until (the paper's steps only).
  MeshOptions o = quiet();
  o.coarsen.enabled = false;
  const Mesher off = mesh(gen::needle(15), o);
  for (const StageReport& r : off.pipeline().reports()) CHECK(r.stage != "coarsen");
  const Mesher until = mesh(gen::needle(15), quiet(), "3");
  CHECK(until.pipeline().reports().back().stage == "3");
}

TEST_CASE("the coarsening stage refuses dihedral floors out of range") {
  CoarsenOptions c;
  for (double a : {0.0, -1.0, 60.5, 1.0 / 0.0}) {
    c.min_dihedral = a;
    CHECK_THROWS_AS(make_coarsen_stage({}, c), InputError);
  }
  c.min_dihedral = 60;
  CHECK(make_coarsen_stage({}, c) != nullptr);
}
