// Plc::build's normalisation of the input's scale and check_meshable (issue 15): an input
// outside [2^-64, 2^64) is scaled by an exact power of two to a size in [1, 2), so that
// validation and meshing see the same numbers at every scale, and the mesh, the .poly and
// the check go back to the input's coordinates exactly; features closer than double
// precision can separate are refused before meshing, naming them.
#include "sharpmesh/io/mesh_check.hpp"
#include "sharpmesh/io/read_tetgen.hpp"
#include "sharpmesh/io/to_tet_mesh.hpp"
#include "sharpmesh/io/write_poly.hpp"
#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/plc.hpp"
#include "sharpmesh/stages/default_pipeline.hpp"
#include "tools/gen/generators.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <sstream>
#include <string>

using namespace sharpmesh;

namespace {

PlcInput scaled(PlcInput in, int k) {
  for (auto& p : in.points)
    for (int i = 0; i < 3; ++i) p[i] = std::ldexp(p[i], k);
  for (auto& h : in.volume_holes)
    for (int i = 0; i < 3; ++i) h[i] = std::ldexp(h[i], k);
  return in;
}

std::string refusal(const PlcInput& in, const Plc::Options& o = {}) {
  try {
    Pipeline p(Plc::build(in, o));
    return {};
  } catch (const InputError& e) {
    return e.what();
  }
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// The pyramid plus a standalone segment from (0.5, 0.5, 0.4) of the given length.
PlcInput pyramid_with_segment(double length) {
  PlcInput in = gen::pyramid();
  const auto a = static_cast<std::uint32_t>(in.points.size());
  in.points.push_back({0.5, 0.5, 0.4});
  in.points.push_back({0.5, 0.5, 0.4 + length});
  in.segments.push_back({a, a + 1, 0, 17});
  return in;
}

}  // namespace

TEST_CASE("the scale exponent: 0 for ordinary sizes, else a size in [1, 2)") {
  const PlcInput pyramid = gen::pyramid();
  CHECK(Plc::build(pyramid).scale_exponent() == 0);
  CHECK(Plc::build(gen::wheel()).scale_exponent() == 0);
  CHECK(Plc::build(scaled(pyramid, 63)).scale_exponent() == 0);
  CHECK(Plc::build(scaled(pyramid, -64)).scale_exponent() == 0);
  CHECK(Plc::build(scaled(pyramid, 64)).scale_exponent() == -64);
  CHECK(Plc::build(scaled(pyramid, -65)).scale_exponent() == 65);
  CHECK(Plc::build(scaled(pyramid, -1000)).scale_exponent() == 1000);
  CHECK(Plc::build(scaled(pyramid, 1000)).scale_exponent() == -1000);
  // Not a power of two: the size 1e-300 (2^-996.6) goes to [1, 2).
  PlcInput tiny = pyramid;
  for (auto& p : tiny.points) p *= 1e-300;
  const Plc t = Plc::build(tiny);
  CHECK(t.scale_exponent() == 997);
  const double size = (t.input_hi() - t.input_lo()).maxCoeff();
  CHECK(size >= 1);
  CHECK(size < 2);
  // One point: its magnitude decides.
  PlcInput one;
  one.points = {{3e200, 0, 0}};
  CHECK(Plc::build(one).scale_exponent() == -ilogb(3e200));
}

TEST_CASE("the normalised Plc is the input times 2^k, exactly, and goes back exactly") {
  for (int k : {-1000, -300, 70, 900}) {
    CAPTURE(k);
    const PlcInput in = scaled(gen::pyramid(), k);
    const Plc plc = Plc::build(in);
    CHECK(plc.scale_exponent() == -k);
    const Plc unit = Plc::build(gen::pyramid());
    REQUIRE(plc.num_points() == unit.num_points());
    for (Index v = 0; v < plc.num_points(); ++v) {
      CHECK(plc.point(v) == unit.point(v));  // box corners included
      if (v < plc.num_input_points()) CHECK(plc.to_input(plc.point(v)) == in.points[v]);
    }
    for (Index f = 0; f < plc.num_faces(); ++f) CHECK(plc.face(f).origin == unit.face(f).origin);
    CHECK(plc.angles().min_overall() == unit.angles().min_overall());
    // The .poly is written in the input's coordinates and reads back to the same Plc.
    std::ostringstream poly;
    write_poly(plc, poly);
    const PlcInput back = parse_tetgen(poly.str(), "back.poly", TetgenFormat::poly);
    REQUIRE(back.points.size() == in.points.size());
    for (std::size_t v = 0; v < in.points.size(); ++v) CHECK(back.points[v] == in.points[v]);
  }
}

TEST_CASE("validation is the same at every scale, its messages in the input's units") {
  // A segment crossing the base of the pyramid: refused at the unit scale and at 2^-600,
  // where the exact predicates on the raw coordinates would underflow.
  PlcInput in = gen::pyramid();
  const auto a = static_cast<std::uint32_t>(in.points.size());
  in.points.push_back({0.3, 0.2, -0.5});
  in.points.push_back({0.3, 0.2, 0.5});
  in.segments.push_back({a, a + 1, 0, 9});
  for (int k : {0, -600, 600}) {
    CAPTURE(k);
    std::string what;
    try {
      Plc::build(scaled(in, k));
    } catch (const InputError& e) {
      what = e.what();
    }
    INFO(what);
    CHECK(contains(what, "intersects face 0"));
    // "near (0.3, 0.2, 0)" in the input's coordinates.
    std::ostringstream near;
    near << "near (" << std::ldexp(0.3, k);
    CHECK(contains(what, near.str().substr(0, 10)));
  }
}

TEST_CASE("a pipeline on the scaled pyramid meshes the unit pyramid, scaled bit for bit") {
  MeshOptions options;
  Pipeline unit = make_default_pipeline(Plc::build(gen::pyramid()), options, "2b");
  unit.run();
  const TetMesh unit_mesh = to_tet_mesh(unit.store());
  for (int k : {-332, 250}) {
    CAPTURE(k);
    const PlcInput in = scaled(gen::pyramid(), k);
    Pipeline p = make_default_pipeline(Plc::build(in), options, "2b");
    p.run();
    const TetMesh mesh = to_tet_mesh(p.store());
    REQUIRE(mesh.points.size() == unit_mesh.points.size());
    bool same = mesh.tets == unit_mesh.tets;
    for (std::size_t v = 0; v < mesh.points.size(); ++v)
      for (int i = 0; i < 3; ++i) same = same && mesh.points[v][i] == std::ldexp(unit_mesh.points[v][i], k);
    CHECK(same);
    // check_mesh takes the mesh in the input's coordinates, like the files.
    Plc::Options no_box;
    no_box.add_box = false;
    const CheckReport report = check_mesh(Plc::build(in, no_box), mesh);
    CHECK(report.triangulation.passed);
    CHECK(report.delaunay.passed);
  }
}

TEST_CASE("check_meshable refuses features closer than double precision can separate") {
  // A 1e-15 segment at 0.4 is 9 ulps of its coordinates (0.5): its first split rounds
  // onto an endpoint. 1e-14 (90 ulps) meshes.
  std::string what = refusal(pyramid_with_segment(1e-15));
  CHECK(contains(what, ":17: segment 8 from vertex 5 to vertex 6 is 9.99201e-16 long"));
  CHECK(contains(what, "closer than double precision can separate"));
  CHECK(refusal(pyramid_with_segment(1e-14)).empty());
  // A coordinate that is not 0 but below 2^-150: products of such numbers underflow.
  PlcInput in = gen::pyramid();
  in.points.push_back({0.5, 0.5, 1e-50});
  in.point_lines = {3, 4, 5, 6, 7, 8};
  what = refusal(in);
  CHECK(contains(what, ":8: vertex 5 (line 8)"));
  CHECK(contains(what, "coordinate 1e-50 is not 0"));
  // Plc::build alone accepts it: it is a valid PLC, only not one doubles can mesh.
  CHECK_NOTHROW(Plc::build(in));
  // The apex at 1e300 over a unit base: after scaling the base is below 2^-150.
  in = gen::pyramid();
  in.points[4].z() = 1e300;
  what = refusal(in);
  CHECK(contains(what, "too small beside the input's size"));
  // A box margin so small the box is within rounding of the input.
  Plc::Options o;
  o.box_margin = 1e-300;
  what = refusal(gen::pyramid(), o);
  CHECK(contains(what, "the enclosing box would be"));
  // Too large a margin is an option error.
  o.box_margin = 1e300;
  CHECK_THROWS_AS(Plc::build(gen::pyramid(), o), InputError);
}

TEST_CASE("a coordinate that would underflow when a huge input is scaled down is refused") {
  PlcInput in = gen::pyramid();
  for (auto& p : in.points) p *= 1e300;
  in.points.push_back({1e-300, 0.5e300, 0.5e300});  // 2^-996 x 1e-300 is subnormal
  std::string what;
  try {
    Plc::build(in);
  } catch (const InputError& e) {
    what = e.what();
  }
  CHECK(contains(what, "vertex 5"));
  CHECK(contains(what, "would underflow"));
}
