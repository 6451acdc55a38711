// Regions by flood fill across non-face triangles, the attribute convention (region and
// hole points, the exterior, unnamed regions), point location with the boundary rule, and
// encloses_volume.
#include "modules/regions.hpp"
#include "stages/default_pipeline.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <map>

using namespace sharpmesh;

namespace {

// A triangular bipyramid: base triangle (circumradius 1) at z = 0 as facet 0, apexes at
// z = +h (vertex 3) and -h (vertex 4). With h = 2 the two tets (base + apex) are
// Delaunay, so after Step 0 (box far away: margin 2) the mesh conforms; with h = 0.3 the
// Delaunay tetrahedralization of the five points is three tets around the apex-apex edge,
// the base is no union of mesh triangles and the two halves are one region.
PlcInput bipyramid(double h) {
  PlcInput in;
  in.source = "bipyramid";
  in.points = {{1, 0, 0}, {-0.5, 0.8660254037844386, 0}, {-0.5, -0.8660254037844386, 0},
               {0, 0, h}, {0, 0, -h}};
  const std::vector<std::vector<std::uint32_t>> tris = {
      {0, 1, 2}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}, {0, 1, 4}, {1, 2, 4}, {2, 0, 4}};
  for (const auto& t : tris) {
    PlcInput::Facet f;
    f.polygons = {t};
    in.facets.push_back(f);
  }
  return in;
}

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
    std::array<Index, 4> q{dt.tet_vertex(t, 0), dt.tet_vertex(t, 1), dt.tet_vertex(t, 2), dt.tet_vertex(t, 3)};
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
  SUBCASE("a hole point makes a hole, below every attribute; a region point in the exterior names it") {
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
    CHECK(attribute_of_tet(s, r, {s.mesh_vertex(0), s.mesh_vertex(1), s.mesh_vertex(2), s.mesh_vertex(3)}) == 9);
    CHECK(attribute_of_tet(s, r, {s.mesh_vertex(0), s.mesh_vertex(1), s.mesh_vertex(2), s.mesh_vertex(4)}) == 10);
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

TEST_CASE("RegionLocator answers by point location in its snapshot") {
  PlcInput in = bipyramid(2);
  in.volume_holes.push_back(kBottomCentroid);
  Pipeline p = step0(in);
  const RegionLocator loc(p.store());
  const Regions& r = loc.regions();
  const int top = loc.region_of(kTopCentroid);
  const int bottom = loc.region_of(kBottomCentroid);
  REQUIRE(top > 0);
  REQUIRE(bottom > 0);
  CHECK(top != bottom);
  CHECK_FALSE(loc.is_exterior(kTopCentroid));
  CHECK(loc.is_exterior(kBottomCentroid));  // a hole
  CHECK(r.regions()[static_cast<std::size_t>(bottom)].hole);
  CHECK(loc.region_of(Vec3(3, 0, 0)) == 0);
  CHECK(loc.is_exterior(Vec3(3, 0, 0)));
  CHECK(loc.region_of(Vec3(100, 0, 0)) == -1);  // outside the box
  CHECK(loc.is_exterior(Vec3(100, 0, 0)));
  // On the shared base face (top and hole), on a side face (top and exterior), at a
  // vertex: the interior region wins.
  CHECK(loc.region_of(Vec3(0, 0, 0)) == top);
  CHECK_FALSE(loc.is_exterior(Vec3(0, 0, 0)));
  CHECK_FALSE(loc.is_exterior(Vec3(0.5, 0, 1)));  // midpoint of the edge (1,0,0)-(0,0,2)
  CHECK(loc.region_of(Vec3(0, 0, 2)) == top);
  // The snapshot does not change with the store: a vertex hint is only where the walk starts.
  CHECK(loc.region_of(kTopCentroid, p.store().mesh_vertex(4)) == top);
}
