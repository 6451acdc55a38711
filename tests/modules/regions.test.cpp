// Regions by flood fill across non-face triangles, the attribute convention (region and
// hole points, the exterior, unnamed regions), point location with the boundary rule, and
// encloses_volume.
#include "sharpmesh/modules/regions.hpp"
#include "sharpmesh/stages/default_pipeline.hpp"

#include <doctest/doctest.h>

#include "plc_fixture.hpp"

#include <algorithm>
#include <map>
#include <optional>
#include <string>

using namespace sharpmesh;
using sharpmesh::test::bipyramid;
using sharpmesh::test::unit_cube;

namespace {

// One triangle: encloses nothing.
PlcInput lone_triangle() {
  PlcInput in;
  in.source = "triangle";
  in.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  PlcInput::Facet f;
  f.polygons = {{0, 1, 2}};
  in.facets.push_back(f);
  return in;
}

Pipeline step0(const PlcInput& in) {
  MeshOptions o;
  o.box_margin = 2;
  o.pipeline.log_progress = false;
  Pipeline p = make_default_pipeline(Plc::build(in, o.plc_options()), o, "0");
  p.run();
  return p;
}

// Attribute of the tets having vertex set {a, b, c, d} (store ids), or a sentinel.
int attribute_of_tet(const MeshStore& store, const Regions& r, std::array<Index, 4> want) {
  std::sort(want.begin(), want.end());
  const Delaunay3& dt = store.delaunay();
  int found = -1000;
  dt.for_each_finite_tet([&](Delaunay3::TetId t) {
    std::array<Index, 4> q{dt.tet_vertex(t, 0), dt.tet_vertex(t, 1), dt.tet_vertex(t, 2),
                           dt.tet_vertex(t, 3)};
    std::sort(q.begin(), q.end());
    if (q == want) found = r.regions()[r.region_of_tet(t)].attribute;
  });
  return found;
}

const Vec3 kTopCentroid{0, 0, 0.5};
const Vec3 kBottomCentroid{0, 0, -0.5};

}  // namespace

TEST_CASE("a conforming bipyramid has three regions: the exterior (0) and two unnamed halves") {
  Pipeline p = step0(bipyramid(2));
  const MeshStore& store = p.store();
  const Regions r = compute_regions(store);
  REQUIRE(r.num_regions() == 3);
  CHECK(r.regions()[0].exterior);
  CHECK(r.regions()[0].attribute == 0);
  CHECK_FALSE(r.regions()[1].exterior);
  CHECK_FALSE(r.regions()[2].exterior);
  CHECK(r.regions()[1].num_tets == 1);
  CHECK(r.regions()[2].num_tets == 1);
  CHECK(r.regions()[0].num_tets + 2 == store.delaunay().num_finite_tets());
  // Unnamed regions: 1, 2 in index order; the index order is that of the smallest tet, so
  // the top tet {0,1,2,3} comes before the bottom one {0,1,2,4}.
  const Index b0 = store.mesh_vertex(0), b1 = store.mesh_vertex(1), b2 = store.mesh_vertex(2);
  const Index top = store.mesh_vertex(3), bottom = store.mesh_vertex(4);
  CHECK(attribute_of_tet(store, r, {b0, b1, b2, top}) == 1);
  CHECK(attribute_of_tet(store, r, {b0, b1, b2, bottom}) == 2);
  CHECK(r.encloses_volume());
  CHECK(r.num_dropped_tets() == r.regions()[0].num_tets);

  // tet_attributes follows for_each_finite_tet.
  const std::vector<int> attrs = r.tet_attributes(store.delaunay());
  REQUIRE(attrs.size() == store.delaunay().num_finite_tets());
  std::map<int, std::size_t> histogram;
  for (int a : attrs) ++histogram[a];
  CHECK(histogram[1] == 1);
  CHECK(histogram[2] == 1);
  CHECK(histogram[0] == r.regions()[0].num_tets);
}

TEST_CASE("region and hole points set the attributes") {
  SUBCASE("a region point names its region; the others follow the largest attribute") {
    PlcInput in = bipyramid(2);
    in.regions.push_back({kTopCentroid, 5.0, -1});
    Pipeline p = step0(in);
    const Regions r = compute_regions(p.store());
    const MeshStore& s = p.store();
    const Index b0 = s.mesh_vertex(0), b1 = s.mesh_vertex(1), b2 = s.mesh_vertex(2);
    CHECK(attribute_of_tet(s, r, {b0, b1, b2, s.mesh_vertex(3)}) == 5);
    CHECK(attribute_of_tet(s, r, {b0, b1, b2, s.mesh_vertex(4)}) == 6);
    CHECK(r.regions()[0].attribute == 0);
  }
  SUBCASE(
      "a hole point makes a hole, below every attribute; a region point in the exterior names it") {
    PlcInput in = bipyramid(2);
    in.volume_holes.push_back(kBottomCentroid);
    in.regions.push_back({Vec3(3, 3, 3), 3.0, -1});
    in.regions.push_back({kTopCentroid, -4.0, -1});
    Pipeline p = step0(in);
    const Regions r = compute_regions(p.store());
    const MeshStore& s = p.store();
    const Index b0 = s.mesh_vertex(0), b1 = s.mesh_vertex(1), b2 = s.mesh_vertex(2);
    CHECK(attribute_of_tet(s, r, {b0, b1, b2, s.mesh_vertex(3)}) == -4);
    CHECK(attribute_of_tet(s, r, {b0, b1, b2, s.mesh_vertex(4)}) == -5);
    CHECK(r.regions()[0].attribute == 3);
    CHECK(r.regions()[2].hole);
    CHECK(r.regions()[2].dropped());
    CHECK(r.encloses_volume());  // the top half is kept
    // dropped_tet_flags: exactly the tets of the exterior and the hole, per tet slot.
    const std::vector<char> flags = r.dropped_tet_flags(s.delaunay());
    REQUIRE(flags.size() == s.delaunay().num_tet_slots());
    std::size_t flagged = 0;
    s.delaunay().for_each_finite_tet([&](Delaunay3::TetId t) {
      CHECK(flags[t] == (r.regions()[r.region_of_tet(t)].dropped() ? 1 : 0));
      flagged += flags[t];
    });
    CHECK(flagged == r.num_dropped_tets());
    CHECK(flagged < s.delaunay().num_finite_tets());
  }
  SUBCASE("holes in both halves: nothing is left to keep") {
    PlcInput in = bipyramid(2);
    in.volume_holes = {kTopCentroid, kBottomCentroid};
    Pipeline p = step0(in);
    const Regions r = compute_regions(p.store());
    CHECK_FALSE(r.encloses_volume());
    CHECK(r.num_dropped_tets() == p.store().delaunay().num_finite_tets());
  }
  SUBCASE("a region point on the shared face goes to the region of smaller index (the top)") {
    PlcInput in = bipyramid(2);
    in.regions.push_back({Vec3(0, 0, 0), 9.0, -1});
    Pipeline p = step0(in);
    const Regions r = compute_regions(p.store());
    const MeshStore& s = p.store();
    CHECK(attribute_of_tet(
              s, r, {s.mesh_vertex(0), s.mesh_vertex(1), s.mesh_vertex(2), s.mesh_vertex(3)}) == 9);
    CHECK(attribute_of_tet(
              s, r, {s.mesh_vertex(0), s.mesh_vertex(1), s.mesh_vertex(2), s.mesh_vertex(4)}) ==
          10);
  }
}

TEST_CASE("an open PLC encloses no volume; a non-conforming mesh merges regions") {
  {
    Pipeline p = step0(lone_triangle());
    const Regions r = compute_regions(p.store());
    REQUIRE(r.num_regions() == 1);
    CHECK(r.regions()[0].exterior);
    CHECK_FALSE(r.encloses_volume());
  }
  {
    Pipeline p = step0(bipyramid(0.3));
    const Regions r = compute_regions(p.store());
    REQUIRE(r.num_regions() == 2);  // the base is not recovered: the halves are one region
    CHECK(r.regions()[1].num_tets == 3);
    CHECK(r.regions()[1].attribute == 1);
  }
}

TEST_CASE("RegionLocator on a conforming mesh answers with compute_regions' regions") {
  PlcInput in = bipyramid(2);
  in.volume_holes.push_back(kBottomCentroid);
  Pipeline p = step0(in);
  const RegionLocator loc(p.store());
  CHECK(loc.conforming());
  const int top = loc.region_of(kTopCentroid);
  const int bottom = loc.region_of(kBottomCentroid);
  REQUIRE(top > 0);
  REQUIRE(bottom > 0);
  CHECK(top != bottom);
  CHECK_FALSE(loc.is_exterior(kTopCentroid));
  CHECK(loc.is_exterior(kBottomCentroid));  // a hole
  CHECK(loc.region_of(Vec3(3, 0, 0)) == 0);
  CHECK(loc.is_exterior(Vec3(3, 0, 0)));
  CHECK(loc.region_of(Vec3(100, 0, 0)) == -1);  // outside the box
  CHECK(loc.is_exterior(Vec3(100, 0, 0)));
  // On the shared base (top and hole), on an edge (top and exterior): the interior wins.
  CHECK(loc.region_of(Vec3(0, 0, 0)) == top);
  CHECK_FALSE(loc.is_exterior(Vec3(0, 0, 0)));
  CHECK_FALSE(loc.is_exterior(Vec3(0.5, 0, 1)));  // midpoint of the edge (1,0,0)-(0,0,2)
  CHECK(loc.region_of(kTopCentroid, p.store().mesh_vertex(4)) ==
        top);  // a hint only starts the walk
}

TEST_CASE("RegionLocator on a non-conforming mesh: tets touching an input face are boundary tets") {
  // The flat bipyramid: its base is crossed by the apex-apex edge.
  PlcInput in = bipyramid(0.3);
  in.volume_holes.push_back(Vec3(0, 0, -0.1));
  Pipeline p = step0(in);
  const RegionLocator loc(p.store());
  CHECK_FALSE(loc.conforming());
  CHECK(loc.region_of(Vec3(0, 0, 0.1)) == RegionLocator::kBoundary);
  CHECK_FALSE(loc.is_exterior(Vec3(0, 0, 0.1)));
  CHECK_FALSE(loc.is_exterior(Vec3(0, 0, -0.1)));  // in the hole, but in boundary tets
  CHECK(loc.is_exterior(Vec3(100, 0, 0)));
  // The boundary tets are exactly those touching a face; the others answer by region.
  const std::vector<char> touching = tets_touching_input_faces(p.store());
  const Delaunay3& dt = p.store().delaunay();
  std::size_t boundary = 0;
  dt.for_each_finite_tet([&](Delaunay3::TetId t) {
    boundary += touching[t];
    const Index r = loc.regions().region_of_tet(t);
    CHECK((r == Regions::kNoRegion) == bool(touching[t]));
    const Vec3 c = (dt.point(dt.tet_vertex(t, 0)) + dt.point(dt.tet_vertex(t, 1)) +
                    dt.point(dt.tet_vertex(t, 2)) + dt.point(dt.tet_vertex(t, 3))) /
                   4.0;
    if (r == Regions::kNoRegion)
      CHECK_FALSE(loc.is_exterior(c));
    else
      CHECK(loc.is_exterior(c) == loc.regions().regions()[r].dropped());
  });
  CHECK(boundary >= 3);  // the three tets of the bipyramid at least
}

namespace {

Pipeline run_cube(const PlcInput& in, const std::string& until) {
  MeshOptions o;
  o.pipeline.log_progress = false;
  Pipeline p = make_default_pipeline(Plc::build(in, o.plc_options()), o, until);
  p.run();
  return p;
}

// Counts, over a 15^3 grid of the box, the points RegionLocator calls exterior inside and
// outside the open unit cube (a point on the cube's surface is skipped).
std::pair<int, int> exterior_points(const RegionLocator& loc, const Plc& plc) {
  int inside = 0, outside = 0;
  for (int i = 0; i < 15; ++i)
    for (int j = 0; j < 15; ++j)
      for (int k = 0; k < 15; ++k) {
        const Vec3 f((i + 0.5) / 15, (j + 0.5) / 15, (k + 0.5) / 15);
        const Vec3 p = plc.box_lo() + (plc.box_hi() - plc.box_lo()).cwiseProduct(f);
        const bool in_cube = (p.array() > 0).all() && (p.array() < 1).all();
        const bool on_cube = (p.array() >= 0).all() && (p.array() <= 1).all() && !in_cube;
        if (on_cube || !loc.is_exterior(p)) continue;
        (in_cube ? inside : outside)++;
      }
  return {inside, outside};
}

}  // namespace

TEST_CASE("RegionLocator is sound before the mesh conforms (the cube after Step 2c)") {
  Pipeline p = run_cube(unit_cube(), "2c");
  // The flood fill of compute_regions leaks through the faces not yet recovered ...
  const Regions merged = compute_regions(p.store());
  CHECK_FALSE(merged.encloses_volume());
  // ... the locator's does not: no point inside the cube is called exterior.
  const RegionLocator loc(p.store());
  CHECK_FALSE(loc.conforming());
  const auto [inside, outside] = exterior_points(loc, p.store().plc());
  CHECK(inside == 0);
  CHECK(outside >= 0);  // few: nearly every tet touches the cube before Step 3
}

TEST_CASE("RegionLocator after Step 3: the exterior and a hole are exterior, the rest is not") {
  PlcInput in = unit_cube();
  Pipeline p = run_cube(in, "3");
  const RegionLocator loc(p.store());
  CHECK(loc.conforming());
  CHECK_FALSE(loc.is_exterior(Vec3(0.5, 0.5, 0.5)));
  const auto [inside, outside] = exterior_points(loc, p.store().plc());
  CHECK(inside == 0);
  CHECK(outside ==
        15 * 15 * 15 - 13 * 13 * 13);  // every grid point outside the cube (13 per axis inside)
  in.volume_holes.push_back(Vec3(0.5, 0.5, 0.5));
  Pipeline q = run_cube(in, "3");
  const RegionLocator hole(q.store());
  CHECK(hole.is_exterior(Vec3(0.5, 0.5, 0.5)));
  CHECK(
      hole.regions().regions()[static_cast<std::size_t>(hole.region_of(Vec3(0.5, 0.5, 0.5)))].hole);
}

TEST_CASE("RegionLocator::tet_is_exterior: a snapshot tet's own region, as is_exterior at its centroid") {
  for (const char* until : {"2c", "3"}) {  // before and after the mesh conforms
    CAPTURE(until);
    Pipeline p = run_cube(unit_cube(), until);
    const MeshStore& store = p.store();
    const Delaunay3& d = store.delaunay();
    const RegionLocator loc(store);
    std::size_t same = 0, exterior = 0, tets = 0;
    d.for_each_finite_tet([&](Delaunay3::TetId t) {
      std::array<Index, 4> v;
      for (int i = 0; i < 4; ++i) v[i] = d.tet_vertex(t, i);
      std::sort(v.begin(), v.end());
      const std::optional<bool> x = loc.tet_is_exterior(t, v);
      REQUIRE(x.has_value());
      const Vec3 g = 0.25 * (store.point(v[0]) + store.point(v[1]) + store.point(v[2]) + store.point(v[3]));
      same += *x == loc.is_exterior(g, v[0]);
      exterior += *x;
      ++tets;
      // Another tet's vertices in this slot: no answer.
      std::array<Index, 4> w = v;
      w[3] = w[3] + 1 == store.num_vertices() ? w[3] - 1 : w[3] + 1;
      std::sort(w.begin(), w.end());
      if (w != v) CHECK_FALSE(loc.tet_is_exterior(t, w).has_value());
    });
    CHECK(tets > 0);
    CHECK(same == tets);  // no sliver here puts its rounded centroid in another tet
    if (std::string(until) == "3") CHECK(exterior > 0);
    CHECK_FALSE(loc.tet_is_exterior(static_cast<Delaunay3::TetId>(d.num_tet_slots()), {0, 1, 2, 3}));
  }
}
