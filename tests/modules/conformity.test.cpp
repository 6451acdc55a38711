// The conformity self-check on stores whose conformity is known: a tall bipyramid and a
// cube after Step 0 with the box far away (conforming), a flat bipyramid whose base face
// is crossed by the apex-apex edge (not conforming), and pipelines up to 2b whose
// subsegments are all mesh edges.
#include "sharpmesh/modules/conformity.hpp"
#include "sharpmesh/stages/default_pipeline.hpp"

#include <doctest/doctest.h>

#include "plc_fixture.hpp"

#include <algorithm>
#include <string>

using namespace sharpmesh;
using sharpmesh::test::bipyramid;
using sharpmesh::test::unit_cube;

namespace {

Pipeline run(const PlcInput& in, const std::string& until, double margin = 2) {
  MeshOptions o;
  o.box_margin = margin;
  o.pipeline.log_progress = false;
  Pipeline p = make_default_pipeline(Plc::build(in, o.plc_options()), o, until);
  p.run();
  return p;
}

}  // namespace

TEST_CASE("conforming stores pass") {
  for (const PlcInput& in : {bipyramid(2), unit_cube()}) {
    CAPTURE(in.source);
    Pipeline p = run(in, "0");
    const ConformityReport r = check_conformity(p.store());
    CHECK(r.conforms());
    CHECK(r.missing_subsegments == 0);
    CHECK(r.uncovered_faces == 0);
    CHECK(r.flat_tets_on_faces == 0);
    CHECK(r.mesh_checked);
    CHECK(r.mesh_valid);
    CHECK(r.num_faces == p.store().plc().num_faces());
    CHECK(r.max_area_deviation < 1e-12);
    // Every segment (box edges with their midpoints included) is counted.
    std::size_t subs = 0;
    for (Index s = 0; s < p.store().plc().num_segments(); ++s)
      subs += p.store().num_interior_vertices(s) + 1;
    CHECK(r.num_subsegments == subs);
    CHECK(r.summary().rfind("conformity: ok (", 0) == 0);
  }
}

TEST_CASE("a face crossed by a mesh edge is reported") {
  Pipeline p = run(bipyramid(0.3), "0");
  const Plc& plc = p.store().plc();
  const ConformityReport r = check_conformity(p.store());
  CHECK_FALSE(r.conforms());
  CHECK(r.missing_subsegments == 0);  // the base triangle's edges are hull edges of the five points
  REQUIRE(r.uncovered_faces == 1);
  REQUIRE(r.uncovered_examples.size() == 1);
  const auto& d = r.uncovered_examples[0];
  CHECK(plc.face(d.face).facet == 0);  // the base
  CHECK(d.triangles == 0);
  CHECK(d.uncovered_boundary == 3);
  CHECK(d.area_deviation == doctest::Approx(1.0));
  CHECK(r.flat_tets_on_faces == 0);
  CHECK(r.mesh_valid);
  const std::string s = r.summary();
  CHECK(s.rfind("conformity: FAILED", 0) == 0);
  CHECK(s.find("1 of " + std::to_string(plc.num_faces()) + " faces are not unions") !=
        std::string::npos);
  CHECK(s.find("face " + std::to_string(d.face) + ": 0 mesh triangles") != std::string::npos);
}

namespace {

// Subsegments that are not edges of the 3D mesh, counted directly.
std::size_t direct_missing(const MeshStore& store) {
  std::size_t missing = 0;
  std::vector<Subsegment> subs;
  std::vector<Index> nb;
  for (Index s = 0; s < store.plc().num_segments(); ++s) {
    store.subsegments(s, subs);
    for (const Subsegment& sub : subs) {
      store.neighbors(sub.a, nb);
      missing += std::find(nb.begin(), nb.end(), sub.b) == nb.end();
    }
  }
  return missing;
}

}  // namespace

TEST_CASE("without the validity check the report says so") {
  Pipeline p = run(unit_cube(), "0");
  ConformityOptions o;
  o.check_mesh_validity = false;
  const ConformityReport r = check_conformity(p.store(), o);
  CHECK_FALSE(r.mesh_checked);
  CHECK(r.conforms());
  CHECK(r.summary().find("validity of the 3D mesh not checked") != std::string::npos);
}

TEST_CASE("missing subsegments are counted as a direct look at the mesh finds them") {
  // With the default box margin (0.1) box points lie in the tall bipyramid's circumspheres;
  // on the cube after Step 2b, faces are refined but conformity needs Step 3.
  for (const char* until : {"0", "2b"}) {
    for (const PlcInput& in : {bipyramid(2), unit_cube()}) {
      CAPTURE(until);
      CAPTURE(in.source);
      Pipeline p = run(in, until, 0.1);
      const std::size_t missing = direct_missing(p.store());
      const ConformityReport r = check_conformity(p.store());
      CHECK(r.missing_subsegments == missing);
      CHECK(r.missing_examples.size() == std::min<std::size_t>(missing, 5));
      CHECK(r.mesh_valid);
      CHECK(r.conforms() == (missing == 0 && r.uncovered_faces == 0));
      if (missing > 0)
        CHECK(r.summary().find("subsegments are not edges of the 3D mesh") != std::string::npos);
      for (const Subsegment& s : r.missing_examples) CHECK(p.store().is_subsegment(s));
    }
  }
}
