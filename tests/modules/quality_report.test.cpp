// quality_report: the counts against a brute-force pass over every tetrahedron and every
// collar simplex (so its bounding-volume search is shown to miss nothing).
#include "sharpmesh/modules/quality_report.hpp"

#include "sharpmesh/kernels/constructions.hpp"
#include "sharpmesh/kernels/face_triangulation.hpp"
#include "sharpmesh/modules/collar.hpp"
#include "tools/gen/generators.hpp"
#include "sharpmesh/stages/default_pipeline.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

using namespace sharpmesh;

namespace {

Plc input_plc(const std::string& name) { return Plc::build(gen::example(name), Plc::Options()); }

Pipeline run_until(const std::string& name, const std::string& until) {
  MeshOptions o;
  o.pipeline.log_progress = false;
  o.pipeline.check_invariants = false;
  Pipeline p = make_default_pipeline(input_plc(name), o, until);
  p.run();
  return p;
}

struct Brute {
  std::size_t tets = 0, bad = 0, near = 0;
  double worst = 0, worst_not_near = 0, min_dihedral = 180, max_dihedral = 0;
  double min_dihedral_not_near = 180;
  std::array<std::size_t, 3> small_near{}, small_not_near{};
};

// Every tetrahedron against every collar simplex.
Brute brute(const MeshStore& store, double kappa) {
  const Delaunay3& d = store.delaunay();
  const CollarRecords& collar = store.collar();
  std::vector<std::array<Index, 3>> triangles;
  const FaceMeshes& fm = store.face_meshes();
  for (Index f = 0; f < fm.size(); ++f)
    fm.mesh(f).for_each_inside_triangle([&](FaceTriangulation::TriangleId id) {
      const auto t = fm.corners({f, fm.mesh(f).handle(id)});
      if (collar.collar_triangle_piece(store, t[0], t[1], t[2]) != kNoIndex) triangles.push_back(t);
    });
  std::vector<std::array<Index, 2>> subsegments;
  std::vector<Subsegment> subs;
  auto collared_vertex = [&](Index v) {
    return store.is_plc_vertex(v) && collar.vertex_collared(store.vertex(v).owner.id);
  };
  for (Index s = 0; s < store.plc().num_segments(); ++s) {
    store.subsegments(s, subs);
    for (const Subsegment& x : subs)
      if (collar.segment_collared(s) || collared_vertex(x.a) || collared_vertex(x.b))
        subsegments.push_back({x.a, x.b});
  }
  Brute b;
  d.for_each_finite_tet([&](Delaunay3::TetId t) {
    std::array<Index, 4> v{d.tet_vertex(t, 0), d.tet_vertex(t, 1), d.tet_vertex(t, 2), d.tet_vertex(t, 3)};
    std::sort(v.begin(), v.end());
    const Vec3 p0 = d.point(v[0]), p1 = d.point(v[1]), p2 = d.point(v[2]), p3 = d.point(v[3]);
    ++b.tets;
    const double r = radius_edge_ratio(p0, p1, p2, p3);
    b.worst = std::max(b.worst, r);
    double smallest = 180;
    for (double a : dihedral_angles(p0, p1, p2, p3)) {
      b.min_dihedral = std::min(b.min_dihedral, a * 180 / std::numbers::pi);
      b.max_dihedral = std::max(b.max_dihedral, a * 180 / std::numbers::pi);
      smallest = std::min(smallest, a * 180 / std::numbers::pi);
    }
    const Vec3 o = tet_circumcenter(store, t);
    bool near = false;
    for (const auto& x : triangles)
      near = near || in_triangle_circumball(store.point(x[0]), store.point(x[1]), store.point(x[2]), o);
    for (const auto& x : subsegments)
      near = near || in_diametral_sphere(d.point_data(x[0]), d.point_data(x[1]), o.data()) == Sign::positive;
    if (r > kappa) {
      ++b.bad;
      if (near) ++b.near;
    }
    if (!near) b.worst_not_near = std::max(b.worst_not_near, r);
    if (!near) b.min_dihedral_not_near = std::min(b.min_dihedral_not_near, smallest);
    const double limits[3] = {1, 5, 10};
    for (int i = 0; i < 3; ++i)
      if (smallest < limits[i]) ++(near ? b.small_near : b.small_not_near)[i];
  });
  return b;
}

void check_against_brute(const MeshStore& store, double kappa) {
  const QualityReport q = quality_report(store, kappa);
  const Brute b = brute(store, kappa);
  CHECK(q.kappa == kappa);
  CHECK(q.tets == store.delaunay().num_finite_tets());
  CHECK(q.tets == b.tets);
  CHECK(q.worst_ratio == b.worst);
  CHECK(q.bad == b.bad);
  CHECK(q.near_collar == b.near);
  CHECK(q.worst_ratio_not_near_collar == b.worst_not_near);
  CHECK(q.min_dihedral == doctest::Approx(b.min_dihedral));
  CHECK(q.max_dihedral == doctest::Approx(b.max_dihedral));
  CHECK(q.min_dihedral_not_near_collar == doctest::Approx(b.min_dihedral_not_near));
  CHECK(q.small_dihedral_near_collar == b.small_near);
  CHECK(q.small_dihedral_not_near_collar == b.small_not_near);
  CHECK(q.theorem4_holds() == (b.near == b.bad));
}

}  // namespace

TEST_CASE("quality_report without a collar: counts as by brute force, nothing near the collar") {
  const Pipeline p = run_until("pyramid", "1a");
  for (double kappa : {2.0, 4.0, 8.0}) {
    CAPTURE(kappa);
    check_against_brute(p.store(), kappa);
    const QualityReport q = quality_report(p.store(), kappa);
    CHECK(q.collar_triangles == 0);
    CHECK(q.collar_subsegments == 0);
    CHECK(q.near_collar == 0);
    CHECK(q.worst_ratio_not_near_collar == q.worst_ratio);
    CHECK(q.bad > 0);  // Step 1a's mesh is far from quality
    CHECK_FALSE(q.theorem4_holds());
  }
}

TEST_CASE("quality_report finds every tetrahedron near a collared subsegment (brute force)") {
  Pipeline p = run_until("pyramid", "2a");
  MeshStore& store = p.store();
  const Plc& plc = store.plc();
  std::vector<std::uint8_t> segs(plc.num_segments(), 0), verts(plc.num_points(), 0);
  for (Index s = 0; s < plc.num_segments(); ++s) {
    if (plc.segment(s).box) continue;
    segs[s] = 1;
    verts[plc.segment(s).a] = verts[plc.segment(s).b] = 1;
  }
  store.set_collar_placement(segs, verts);
  // kappa 0.7 (the regular tetrahedron has 0.61): nearly every tetrahedron counts as bad,
  // so the ones next to the segments are among them.
  const QualityReport q = quality_report(store, 0.7);
  CHECK(q.collar_subsegments > 0);
  CHECK(q.near_collar > 0);
  CHECK(q.near_collar < q.bad);
  check_against_brute(store, 0.7);
  check_against_brute(store, 2.0);
}

TEST_CASE("quality_report after a real collar (Step 2c of a needle): small dihedral angles counted "
          "near and away from it as by brute force") {
  // A 30-degree needle: collared (below 90 degrees), small enough for the brute force.
  MeshOptions o;
  o.pipeline.log_progress = false;
  o.pipeline.check_invariants = false;
  Pipeline p = make_default_pipeline(Plc::build(gen::needle(30), Plc::Options()), o, "2c");
  p.run();
  const QualityReport q = quality_report(p.store(), 2.0);
  CHECK(q.collar_triangles > 0);
  // Step 2c's mesh is not a quality mesh: small angles on both sides of the collar.
  CHECK(q.small_dihedral_near_collar[2] > 0);
  CHECK(q.small_dihedral_not_near_collar[2] > 0);
  CHECK(q.min_dihedral_not_near_collar >= q.min_dihedral);
  for (std::size_t i = 1; i < 3; ++i) {
    CHECK(q.small_dihedral_near_collar[i - 1] <= q.small_dihedral_near_collar[i]);
    CHECK(q.small_dihedral_not_near_collar[i - 1] <= q.small_dihedral_not_near_collar[i]);
  }
  check_against_brute(p.store(), 2.0);
}

TEST_CASE("quality_report's JSON names every field") {
  const Pipeline p = run_until("cube", "0");
  const QualityReport q = quality_report(p.store(), 2.0);
  const std::string j = q.to_json();
  for (const char* key : {"\"kappa\": 2", "\"tets\": ", "\"collar_triangles\": 0", "\"collar_subsegments\": 0",
                          "\"worst_ratio\": ", "\"bad\": ", "\"near_collar\": 0",
                          "\"worst_ratio_not_near_collar\": ", "\"min_dihedral\": ", "\"max_dihedral\": ", "\"min_dihedral_not_near_collar\": ",
                          "\"small_dihedral_near_collar\": {\"below_1\": ",
                          "\"small_dihedral_not_near_collar\": {\"below_1\": ",
                          "\"theorem4\": "}) {
    CAPTURE(key);
    CHECK(j.find(key) != std::string::npos);
  }
  CHECK(j.front() == '{');
  CHECK(j.back() == '}');
  CHECK(j.find(q.theorem4_holds() ? "\"theorem4\": true" : "\"theorem4\": false") != std::string::npos);
}

TEST_CASE("quality_report refuses a kappa that is not positive and finite") {
  const Pipeline p = run_until("cube", "0");
  CHECK_THROWS_AS(quality_report(p.store(), 0.0), std::invalid_argument);
  CHECK_THROWS_AS(quality_report(p.store(), std::nan("")), std::invalid_argument);
  CHECK_THROWS_AS(quality_report(p.store(), HUGE_VAL), std::invalid_argument);
}
