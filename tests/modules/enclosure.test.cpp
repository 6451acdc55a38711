// Whether an input encloses volume, from the PLC alone (modules/enclosure.hpp): closed
// surfaces, nested and touching ones, fins and slits inside or on them enclose volume;
// open surfaces, fans, wheels, lone faces and segments do not; and the answer agrees with
// the regions of a conforming mesh.
#include "sharpmesh/modules/enclosure.hpp"

#include "sharpmesh/modules/mesh_export.hpp"
#include "sharpmesh/modules/regions.hpp"
#include "sharpmesh/stages/default_pipeline.hpp"
#include "tests/modules/plc_fixture.hpp"
#include "tests/test_inputs.hpp"
#include "tools/gen/generators.hpp"

#include <doctest/doctest.h>

#include <string>

using namespace sharpmesh;
using sharpmesh::test::InputBuilder;

TEST_CASE("the generated inputs: closed ones enclose volume, open ones do not") {
  for (const std::string name : {"pyramid", "cube", "nested_cubes", "tjunction", "needle",
                                 "cube_slit2deg", "cone"}) {
    CAPTURE(name);
    const Enclosure e = enclosure(Plc::build(gen::example(name)));
    CHECK(e.encloses_volume());
    CHECK(e.core > 0);
  }
  for (const std::string name : {"wheel12", "wheel20", "wheel20_nobase", "fan", "comb",
                                 "lshape_hole", "coplanar_squares_1e-2", "multiwheel"}) {
    CAPTURE(name);
    const Enclosure e = enclosure(Plc::build(gen::example(name)));
    CHECK_FALSE(e.encloses_volume());
    CHECK(e.triangles > 0);
    CHECK(e.core == 0);
  }
}

TEST_CASE("a fin inside a cube peels away, the cube stays") {
  // The T-junction's hanging face is a fin: its free edges peel it; the cube's six faces
  // (12 triangles, the top one split by the fin's top edge) are the core.
  const Enclosure e = enclosure(Plc::build(gen::tjunction()));
  CHECK(e.core >= 12);
  CHECK(e.core < e.triangles);
}

TEST_CASE("a box standing on half of a face encloses volume (the face's interior segment counts)") {
  // A 2x1 square in z = 0 with an interior segment at x = 1, and a unit box on its left
  // half made of four walls and a top: the left half of the square closes the box. Only
  // the interior segment splits the square's triangles there, so it must be an edge.
  InputBuilder b;
  const Index p00 = b.point(0, 0, 0), p10 = b.point(1, 0, 0), p20 = b.point(2, 0, 0);
  const Index p01 = b.point(0, 1, 0), p11 = b.point(1, 1, 0), p21 = b.point(2, 1, 0);
  const Index q00 = b.point(0, 0, 1), q10 = b.point(1, 0, 1), q01 = b.point(0, 1, 1),
              q11 = b.point(1, 1, 1);
  b.facet({{p00, p10, p20, p21, p11, p01}, {p10, p11}});
  b.facet({{p00, p10, q10, q00}});
  b.facet({{p10, p11, q11, q10}});
  b.facet({{p11, p01, q01, q11}});
  b.facet({{p01, p00, q00, q01}});
  b.facet({{q00, q10, q11, q01}});
  CHECK(enclosure(Plc::build(b.in)).encloses_volume());
  // Without its top the box is open.
  b.in.facets.pop_back();
  CHECK_FALSE(enclosure(Plc::build(b.in)).encloses_volume());
}

TEST_CASE("the PLC's answer agrees with the regions of the conforming mesh") {
  MeshOptions o;
  o.pipeline.log_progress = false;
  for (const std::string name : {"cube", "tjunction", "pyramid", "lshape_hole"}) {
    CAPTURE(name);
    const Plc plc = Plc::build(gen::example(name), o.plc_options());
    Pipeline p = make_default_pipeline(plc, o);
    p.run();
    const auto faces = mesh_face_triangles(p.store());
    CHECK(compute_regions(p.store(), faces).encloses_volume() == enclosure(plc).encloses_volume());
  }
}
