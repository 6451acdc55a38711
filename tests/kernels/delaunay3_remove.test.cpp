// Tests of Delaunay3::remove and Delaunay3::move (kernels/delaunay3_remove.cpp): after
// every removal or motion the mesh is valid and its tets (vertex quadruples, infinite ones
// with the infinite vertex) are exactly those of a Delaunay3 built from scratch on the
// remaining points; random, grid (cospherical, coplanar), sphere and tiny inputs, hull and
// interior vertices, the "no tets yet" state, removed id slots in every query.
#include "sharpmesh/kernels/delaunay3.hpp"

#include <doctest/doctest.h>

#include "delaunay3_fixture.hpp"
#include "sharpmesh/kernels/predicates.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

using sharpmesh::Delaunay3;
using sharpmesh::Vec3;
using VertexId = Delaunay3::VertexId;
using TetId = Delaunay3::TetId;
using namespace sharpmesh::test;

namespace {

constexpr VertexId kInf = Delaunay3::kInfinite;

using Quad = std::array<VertexId, 4>;

// Every tet (infinite ones too) as a sorted quadruple of ids, mapped through `map`.
std::vector<Quad> quads(const Delaunay3& dt, const std::vector<VertexId>* map = nullptr) {
  std::vector<Quad> out;
  for (TetId t = 0; t < dt.num_tet_slots(); ++t) {
    if (!dt.is_alive(t)) continue;
    Quad q;
    for (int i = 0; i < 4; ++i) {
      const VertexId v = dt.tet_vertex(t, i);
      q[i] = v == kInf || map == nullptr ? v : (*map)[v];
    }
    std::sort(q.begin(), q.end());
    out.push_back(q);
  }
  std::sort(out.begin(), out.end());
  return out;
}

struct Fresh {
  std::vector<Quad> tets;  // in the ids of the mesh it was built from
  int dimension = -1;
};

// A Delaunay3 built from scratch on dt's alive vertices (points shuffled, so the insertion
// order differs), its tets mapped back to dt's ids.
Fresh fresh_of(const Delaunay3& dt, std::uint64_t seed = 7) {
  std::vector<Vec3> pts;
  std::vector<VertexId> orig;
  for (VertexId v = 0; v < dt.num_vertices(); ++v)
    if (!dt.is_removed(v)) {
      pts.push_back(dt.point(v));
      orig.push_back(v);
    }
  std::mt19937_64 rng(seed);
  for (std::size_t i = pts.size(); i > 1; --i) {
    const std::size_t j = rng() % i;
    std::swap(pts[i - 1], pts[j]);
    std::swap(orig[i - 1], orig[j]);
  }
  std::vector<VertexId> vof;
  const Delaunay3 f(pts, &vof);
  std::vector<VertexId> back(f.num_vertices(), Delaunay3::kNoVertex);
  for (std::size_t i = 0; i < pts.size(); ++i) back[vof[i]] = orig[i];
  return Fresh{quads(f, &back), f.dimension()};
}

// dt is valid and has exactly the tets of a fresh build of its alive points.
bool same_as_fresh(const Delaunay3& dt, std::string* why = nullptr) {
  const std::string valid = check_valid(dt);
  if (valid != "ok") {
    if (why != nullptr) *why = valid;
    return false;
  }
  const Fresh f = fresh_of(dt);
  if (f.dimension != dt.dimension()) {
    if (why != nullptr) *why = "dimension differs";
    return false;
  }
  if (quads(dt) != f.tets) {
    if (why != nullptr) *why = "tets differ from a fresh build";
    return false;
  }
  return true;
}

#define CHECK_FRESH(dt)                      \
  do {                                       \
    std::string why_;                        \
    const bool ok_ = same_as_fresh(dt, &why_); \
    INFO(why_);                              \
    CHECK(ok_);                              \
  } while (0)

std::vector<VertexId> hull_vertices(const Delaunay3& dt) {
  std::set<VertexId> s;
  for (TetId t = 0; t < dt.num_tet_slots(); ++t)
    if (dt.is_alive(t) && dt.is_infinite(t))
      for (int i = 0; i < 3; ++i) s.insert(dt.tet_vertex(t, i));
  return {s.begin(), s.end()};
}

// The finite tets of `after` that `before` does not have (sorted quadruples).
std::vector<Quad> created_tets(const Delaunay3& before, const Delaunay3& after) {
  std::vector<Quad> a = quads(after), b = quads(before), out;
  std::set_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(out));
  std::erase_if(out, [](const Quad& q) { return q[3] == kInf; });
  return out;
}

// removal_fill(v) on dt (unchanged by it) lists exactly the finite tets remove(v) creates
// in `removed`, each positively oriented.
void check_fill(const Delaunay3& dt, VertexId v, const Delaunay3& removed) {
  const auto before = quads(dt);
  std::vector<Quad> fill;
  const bool ok = dt.removal_fill(v, fill);
  CHECK(quads(dt) == before);
  if (removed.dimension() < 3) {
    CHECK_FALSE(ok);
    CHECK(fill.empty());
    return;
  }
  REQUIRE(ok);
  for (const Quad& q : fill)
    CHECK(sharpmesh::orient3d(dt.point_data(q[0]), dt.point_data(q[1]), dt.point_data(q[2]),
                              dt.point_data(q[3])) ==
          sharpmesh::Sign::positive);
  std::vector<Quad> sorted;
  for (Quad q : fill) {
    std::sort(q.begin(), q.end());
    sorted.push_back(q);
  }
  std::sort(sorted.begin(), sorted.end());
  CHECK(sorted == created_tets(dt, removed));
}

// Removes each vertex of `which` from a copy of dt (one at a time) and compares; also
// checks removal_fill against what the removal created.
void remove_each(const Delaunay3& dt, const std::vector<VertexId>& which) {
  for (VertexId v : which) {
    Delaunay3 d = dt;
    d.remove(v);
    INFO("removed vertex " << v);
    CHECK(d.is_removed(v));
    CHECK(d.num_removed() == 1);
    CHECK_FRESH(d);
    check_fill(dt, v, d);
  }
}

// Removes vertices in a random order until `keep` remain, comparing after every removal.
void remove_down_to(Delaunay3 d, std::size_t keep, std::uint64_t seed) {
  std::vector<VertexId> ids;
  for (VertexId v = 0; v < d.num_vertices(); ++v)
    if (!d.is_removed(v)) ids.push_back(v);
  std::mt19937_64 rng(seed);
  for (std::size_t i = ids.size(); i > 1; --i) std::swap(ids[i - 1], ids[rng() % i]);
  while (d.num_alive_vertices() > keep) {
    const VertexId v = ids.back();
    ids.pop_back();
    d.remove(v);
    INFO("removed vertex " << v << ", " << d.num_alive_vertices() << " left");
    CHECK_FRESH(d);
  }
}

}  // namespace

TEST_CASE("remove: random points, interior and hull vertices, one at a time") {
  const auto pts = random_points(300, 11);
  const Delaunay3 dt(pts);
  REQUIRE(check_valid(dt) == "ok");
  const auto hull = hull_vertices(dt);
  REQUIRE(hull.size() > 10);
  remove_each(dt, hull);  // every hull vertex: the star holds infinite tets
  std::vector<VertexId> interior;
  for (VertexId v = 0; v < dt.num_vertices(); v += 7)
    if (!std::binary_search(hull.begin(), hull.end(), v)) interior.push_back(v);
  remove_each(dt, interior);
}

TEST_CASE("remove: random sequences down to the empty mesh") {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const auto pts = random_points(60, 100 + seed);
    Delaunay3 dt(pts);
    remove_down_to(dt, 0, seed);
  }
  // Down to 4 points (the last 3D state), then 3 (no tets).
  Delaunay3 dt(random_points(12, 5));
  remove_down_to(dt, 4, 9);
  CHECK(dt.num_alive_vertices() == 12);  // remove_down_to works on a copy
}

TEST_CASE("remove: grid points (exactly cospherical and coplanar), every kind of vertex") {
  const auto pts = grid_points(5);
  std::vector<VertexId> vid;
  const Delaunay3 dt(pts, &vid);
  REQUIRE(check_valid(dt) == "ok");
  // Corner, edge, face, interior and centre vertices of the 5x5x5 grid.
  auto at = [&](int i, int j, int k) { return vid[static_cast<std::size_t>((i * 5 + j) * 5 + k)]; };
  remove_each(dt, {at(0, 0, 0), at(4, 4, 4), at(0, 2, 0), at(2, 0, 4), at(0, 2, 3), at(4, 1, 2),
                   at(1, 1, 1), at(2, 2, 2), at(3, 1, 2), at(1, 3, 3)});
  remove_down_to(dt, 0, 3);
  // A grid with a point on top of each face centre (flat links on the hull).
  auto pts2 = grid_points(3);
  pts2.emplace_back(1, 1, 2.5);
  pts2.emplace_back(1, -0.5, 1);
  const Delaunay3 d2(pts2);
  std::vector<VertexId> tops;  // batch ids are in BRIO order: find them by point
  for (VertexId v = 0; v < d2.num_vertices(); ++v)
    if (d2.point(v) == Vec3(1, 1, 2.5) || d2.point(v) == Vec3(1, -0.5, 1)) tops.push_back(v);
  REQUIRE(tops.size() == 2);
  remove_each(d2, tops);
  remove_down_to(d2, 0, 4);
}

TEST_CASE("remove: points on a sphere, its centre (a link of every point), lattice spheres") {
  auto pts = sphere_points(150, 3);
  pts.emplace_back(0, 0, 0);
  std::vector<VertexId> vid;
  const Delaunay3 dt(pts, &vid);
  // The centre's link is the whole sphere (150 vertices: beyond the dense edge table).
  remove_each(dt, {vid.back(), vid[0], vid[1], vid[2]});
  remove_down_to(dt, 0, 5);
  // Lattice sphere r^2 = 50 (exactly cospherical, with coplanar subsets) plus its centre.
  auto lat = lattice_sphere(50);
  lat.emplace_back(0, 0, 0);
  std::vector<VertexId> lid;
  const Delaunay3 dl(lat, &lid);
  REQUIRE(check_valid(dl) == "ok");
  remove_each(dl, {lid.back(), lid[0], lid[5], lid[17]});
  remove_down_to(dl, 0, 6);
}

TEST_CASE("remove: tiny meshes and the way back to the no-tets state") {
  // 5 points: removing any leaves a tetrahedron; removing two leaves 3 points (no tets).
  {
    const std::vector<Vec3> pts = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
    for (VertexId v = 0; v < 5; ++v) {
      Delaunay3 d;
      for (const Vec3& p : pts) d.insert(p);
      d.remove(v);
      CHECK_FRESH(d);
      CHECK(d.num_finite_tets() == 1);
      d.remove((v + 1) % 5);
      CHECK(d.dimension() == 2);
      CHECK(d.num_finite_tets() == 0);
      CHECK_FRESH(d);
      // Inserting again builds the mesh; the new vertex gets a new id.
      const auto r = d.insert(Vec3(0.3, 0.2, -1));
      CHECK(r.inserted);
      CHECK(r.vertex == 5);
      CHECK(d.dimension() == 3);
      CHECK_FRESH(d);
    }
  }
  // Pyramid: a coplanar base and one apex. Removing the apex leaves only a plane.
  {
    Delaunay3 d;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) d.insert(Vec3(i, j, 0));
    const VertexId apex = d.insert(Vec3(1, 1, 1)).vertex;
    REQUIRE(d.dimension() == 3);
    Delaunay3 e = d;
    e.remove(apex);
    CHECK(e.dimension() == 2);
    CHECK(e.num_alive_vertices() == 9);
    CHECK_FRESH(e);
    // A base vertex instead: still 3D.
    Delaunay3 f = d;
    f.remove(4);  // the centre of the base (coplanar link with the apex...)
    CHECK_FRESH(f);
    f.remove(0);
    CHECK_FRESH(f);
  }
  // A cube with a point just above the top face: its finite link is coplanar (the top
  // face), so the hole is refilled with infinite tets only.
  {
    Delaunay3 d;
    for (int i = 0; i <= 2; ++i)
      for (int j = 0; j <= 2; ++j)
        for (int k = 0; k <= 2; ++k) d.insert(Vec3(i, j, k));
    const VertexId top = d.insert(Vec3(1, 1, 2.25)).vertex;
    const VertexId top2 = d.insert(Vec3(0.5, 0.75, 2.5)).vertex;
    Delaunay3 e = d;
    e.remove(top);
    CHECK_FRESH(e);
    e.remove(top2);
    CHECK_FRESH(e);
    Delaunay3 f = d;
    f.remove(top2);
    CHECK_FRESH(f);
    f.remove(top);
    CHECK_FRESH(f);
  }
  // Removal in the no-tets state (collinear and coplanar points).
  {
    Delaunay3 d;
    for (int i = 0; i < 6; ++i) d.insert(Vec3(i, 2 * i, 0));
    CHECK(d.dimension() == 1);
    d.remove(0);
    d.remove(3);
    CHECK(d.dimension() == 1);
    CHECK(d.num_alive_vertices() == 4);
    CHECK_FRESH(d);
    d.insert(Vec3(0, 1, 0));
    CHECK(d.dimension() == 2);
    d.remove(1);
    d.remove(2);
    d.remove(4);
    d.remove(5);
    CHECK(d.dimension() == 0);  // the one point (0, 1, 0) left
    d.remove(6);
    CHECK(d.dimension() == -1);
    CHECK(d.num_alive_vertices() == 0);
    CHECK(check_valid(d) == "ok");
    for (const Vec3& p : random_points(8, 3)) d.insert(p);
    CHECK(d.num_vertices() == 15);
    CHECK_FRESH(d);
  }
}

TEST_CASE("remove: the same vertices removed from meshes built in different orders: same tets") {
  for (int kind = 0; kind < 3; ++kind) {
    std::vector<Vec3> pts = kind == 0 ? random_points(200, 21)
                            : kind == 1 ? grid_points(4)
                                        : lattice_sphere(26);
    if (kind == 2) pts.emplace_back(0, 0, 0);
    const Vec3 target = pts[pts.size() / 2];
    const Vec3 target2 = pts[3];
    using PKey = std::array<std::array<double, 3>, 4>;
    auto coord_tets = [](const Delaunay3& d) {
      std::set<PKey> s;
      for (TetId t = 0; t < d.num_tet_slots(); ++t) {
        if (!d.is_alive(t)) continue;
        PKey k;
        for (int i = 0; i < 4; ++i) {
          const VertexId v = d.tet_vertex(t, i);
          if (v == kInf) {
            k[i] = {INFINITY, INFINITY, INFINITY};
          } else {
            const Vec3 p = d.point(v);
            k[i] = {p[0], p[1], p[2]};
          }
        }
        std::sort(k.begin(), k.end());
        s.insert(k);
      }
      return s;
    };
    std::set<PKey> first;
    for (std::uint64_t order = 0; order < 4; ++order) {
      auto shuffled = pts;
      std::mt19937_64 rng(50 + order);
      for (std::size_t i = shuffled.size(); i > 1; --i)
        std::swap(shuffled[i - 1], shuffled[rng() % i]);
      Delaunay3 d;
      if (order % 2 == 0) {
        for (const Vec3& p : shuffled) d.insert(p);
      } else {
        d.insert(shuffled);
      }
      VertexId a = Delaunay3::kNoVertex, b = Delaunay3::kNoVertex;
      for (VertexId v = 0; v < d.num_vertices(); ++v) {
        if (d.point(v) == target) a = v;
        if (d.point(v) == target2) b = v;
      }
      REQUIRE(a != Delaunay3::kNoVertex);
      d.remove(a);
      d.remove(b);
      CHECK_FRESH(d);
      if (order == 0)
        first = coord_tets(d);
      else
        CHECK(coord_tets(d) == first);
    }
  }
}

TEST_CASE("move: random, across circumspheres, onto grid positions, hull changes") {
  SUBCASE("random points") {
    Delaunay3 d(random_points(200, 31));
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> u(-0.2, 1.2);
    for (int step = 0; step < 60; ++step) {
      const auto v = static_cast<VertexId>(rng() % d.num_vertices());
      Vec3 p = d.point(v);
      if (step % 3 == 0) {
        p += Vec3(1e-3 * u(rng), 1e-3 * u(rng), 1e-3 * u(rng));  // a small shift
      } else {
        p = Vec3(u(rng), u(rng), u(rng));  // anywhere, inside or outside the hull
      }
      d.move(v, p);
      CHECK(d.point(v) == p);
      INFO("step " << step);
      CHECK_FRESH(d);
    }
    CHECK(d.num_removed() == 0);
  }
  SUBCASE("grid: moves onto free grid positions (cospherical, coplanar configurations)") {
    auto pts = grid_points(4);
    std::vector<Vec3> kept;
    std::vector<Vec3> free_spots;
    for (std::size_t i = 0; i < pts.size(); ++i) (i % 3 == 0 ? free_spots : kept).push_back(pts[i]);
    Delaunay3 d(kept);
    std::mt19937_64 rng(8);
    for (int step = 0; step < 60; ++step) {
      const auto v = static_cast<VertexId>(rng() % d.num_vertices());
      const std::size_t s = rng() % free_spots.size();
      const Vec3 p = free_spots[s];
      free_spots[s] = d.point(v);
      d.move(v, p);
      INFO("step " << step);
      CHECK_FRESH(d);
    }
  }
  SUBCASE("a vertex moved out of the hull and back, through the hull plane") {
    Delaunay3 d;
    for (const Vec3& p : grid_points(3)) d.insert(p);
    REQUIRE(d.point(13) == Vec3(1, 1, 1));
    d.move(13, Vec3(1, 1, 5));  // the centre goes far out
    CHECK_FRESH(d);
    d.move(13, Vec3(1.5, 1, 2));  // into the top face's plane, between grid points
    CHECK_FRESH(d);
    d.move(13, Vec3(1, 1, 1));
    CHECK_FRESH(d);
    d.move(0, Vec3(-3, -3, -3));
    CHECK_FRESH(d);
  }
  SUBCASE("tiny: moves that make the set flat and 3D again") {
    Delaunay3 d;
    for (const Vec3& p : std::vector<Vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0}})
      d.insert(p);
    d.move(3, Vec3(2, 2, 0));  // all coplanar now
    CHECK(d.dimension() == 2);
    CHECK_FRESH(d);
    d.move(1, Vec3(1, 0, 0.5));  // 3D again
    CHECK(d.dimension() == 3);
    CHECK_FRESH(d);
    d.move(1, Vec3(1, 0, 0));  // flat again: moved into the plane of the others
    CHECK(d.dimension() == 2);
    d.move(4, Vec3(0.5, 0.5, -1));
    CHECK(d.dimension() == 3);
    CHECK_FRESH(d);
  }
}

TEST_CASE("move: a duplicate target is refused and changes nothing; same point is a no-op") {
  Delaunay3 d(random_points(50, 41));
  const auto before = quads(d);
  CHECK_THROWS_AS(d.move(3, d.point(7)), std::invalid_argument);
  CHECK(quads(d) == before);
  CHECK(check_valid(d) == "ok");
  d.move(3, d.point(3));
  CHECK(quads(d) == before);
  CHECK_THROWS_AS(d.move(3, Vec3(NAN, 0, 0)), std::invalid_argument);
  CHECK_THROWS_AS(d.move(3, Vec3(INFINITY, 0, 0)), std::invalid_argument);
  CHECK(quads(d) == before);
  // Moving onto a removed vertex's old point is fine.
  const Vec3 old = d.point(9);
  d.remove(9);
  d.move(3, old);
  CHECK_FRESH(d);
  // No-tets state: duplicates refused too.
  Delaunay3 flat;
  for (int i = 0; i < 5; ++i) flat.insert(Vec3(i, 0, 0));
  CHECK_THROWS_AS(flat.move(0, Vec3(4, 0, 0)), std::invalid_argument);
  CHECK(flat.point(0) == Vec3(0, 0, 0));
  flat.move(0, Vec3(9, 0, 0));
  CHECK(flat.dimension() == 1);
  CHECK_FRESH(flat);
}

TEST_CASE("remove / move refuse the infinite vertex, out-of-range and removed ids") {
  Delaunay3 d(random_points(20, 2));
  const auto before = quads(d);
  CHECK_THROWS_AS(d.remove(Delaunay3::kInfinite), std::invalid_argument);
  CHECK_THROWS_AS(d.remove(20), std::invalid_argument);
  CHECK_THROWS_AS(d.remove(Delaunay3::kNoVertex), std::invalid_argument);
  CHECK_THROWS_AS(d.move(Delaunay3::kInfinite, Vec3(0, 0, 0)), std::invalid_argument);
  CHECK_THROWS_AS(d.move(25, Vec3(0, 0, 0)), std::invalid_argument);
  CHECK(quads(d) == before);
  d.remove(4);
  CHECK_THROWS_AS(d.remove(4), std::invalid_argument);
  CHECK_THROWS_AS(d.move(4, Vec3(0.5, 0.5, 0.5)), std::invalid_argument);
  CHECK(d.num_removed() == 1);
  CHECK_FRESH(d);
  Delaunay3 empty;
  CHECK_THROWS_AS(empty.remove(0), std::invalid_argument);
}

TEST_CASE("queries, iteration, copies and re-insertion handle removed id slots") {
  const auto pts = random_points(120, 61);
  Delaunay3 d(pts);
  const auto hull = hull_vertices(d);
  std::vector<VertexId> gone = {hull[0], hull[1], 5, 17, 40, 41, 77};
  gone.erase(std::unique(gone.begin(), gone.end()), gone.end());
  for (VertexId v : gone)
    if (!d.is_removed(v)) d.remove(v);
  const std::size_t n_removed = d.num_removed();
  CHECK(d.num_vertices() == 120);
  CHECK(d.num_alive_vertices() == 120 - n_removed);
  CHECK_FRESH(d);
  std::vector<VertexId> nb;
  std::vector<TetId> inc;
  for (VertexId v : gone) {
    CHECK(d.is_removed(v));
    d.neighbors(v, nb, true);
    CHECK(nb.empty());
    d.incident_tets(v, inc, true);
    CHECK(inc.empty());
    CHECK(d.incident_tet(v) == Delaunay3::kNoTet);
    CHECK(d.find_edge(v, (v + 1) % 120) == Delaunay3::kNoTet);
  }
  // No alive vertex has a removed neighbour; edges never touch removed vertices, and the
  // edge count is that of a fresh build.
  std::size_t edges = 0;
  bool edge_ok = true;
  d.for_each_finite_edge([&](VertexId a, VertexId b) {
    ++edges;
    edge_ok = edge_ok && !d.is_removed(a) && !d.is_removed(b) &&
              d.find_edge(a, b) != Delaunay3::kNoTet;
  });
  CHECK(edge_ok);
  std::vector<Vec3> alive_pts;
  for (VertexId v = 0; v < d.num_vertices(); ++v)
    if (!d.is_removed(v)) alive_pts.push_back(d.point(v));
  const Delaunay3 f(alive_pts);
  std::size_t fresh_edges = 0;
  f.for_each_finite_edge([&](VertexId, VertexId) { ++fresh_edges; });
  CHECK(edges == fresh_edges);
  for (VertexId v = 0; v < d.num_vertices(); ++v) {
    if (d.is_removed(v)) continue;
    d.neighbors(v, nb, false);
    for (VertexId w : nb) CHECK(!d.is_removed(w));
  }
  // locate / conflict_region / insert with a removed vertex as the hint.
  const Vec3 q(0.5, 0.5, 0.5);
  const auto loc = d.locate(q, gone[2]);
  CHECK(loc.type == Delaunay3::LocateType::in_tet);
  Delaunay3::ConflictRegion region;
  d.conflict_region(q, gone[2], region);
  for (VertexId w : region.vertices) CHECK(!d.is_removed(w));
  // A removed vertex's point is no longer a vertex: locate says so, insert adds it anew.
  const Vec3 p5 = d.point(5);
  CHECK(d.locate(p5).type != Delaunay3::LocateType::on_vertex);
  const auto r = d.insert(p5, gone[3]);
  CHECK(r.inserted);
  CHECK(r.vertex == 120);
  CHECK(d.is_removed(5));
  CHECK_FRESH(d);
  // Copies and moves keep the removed slots.
  const Delaunay3 c = d;
  CHECK(c.num_removed() == d.num_removed());
  CHECK(c.is_removed(5));
  CHECK(quads(c) == quads(d));
  CHECK(check_valid(c) == "ok");
  Delaunay3 m = std::move(d);
  CHECK(m.num_removed() == c.num_removed());
  CHECK(m.is_removed(5));
  CHECK(check_valid(m) == "ok");
  Delaunay3 a;
  a = m;
  CHECK(a.num_removed() == m.num_removed());
  CHECK(quads(a) == quads(m));
  const auto ms = m.memory_stats();
  CHECK(ms.tet_slots == m.num_tet_slots());
  CHECK(ms.vertex_bytes == m.num_vertices() * (3 * sizeof(double) + sizeof(TetId) + 1));
  // Batch insertion into a mesh with removed slots (the last vertex removed first).
  a.remove(120);
  a.insert(random_points(300, 62));
  CHECK(a.num_vertices() == 421);
  CHECK_FRESH(a);
  // Parallel batch insertion (small rounds forced parallel) after removals, the last
  // vertex among the removed: same tets as a fresh build.
  {
    Delaunay3 par(random_points(3000, 63));
    for (VertexId v = 0; v < 3000; v += 3) par.remove(v);
    par.remove(2999);
    Delaunay3::Options o;
    o.threads = 2;
    o.parallel_round = 50;
    par.set_options(o);
    par.insert(random_points(6000, 64));
    CHECK(par.num_vertices() == 9000);
    CHECK_FRESH(par);
  }
  // Remove then re-insert the same point: the same tets (up to the new id).
  Delaunay3 b(pts);
  const auto orig = quads(b);
  b.remove(33);
  const VertexId again = b.insert(b.point(33)).vertex;  // point() keeps the coordinates
  std::vector<VertexId> map(b.num_vertices());
  for (VertexId v = 0; v < b.num_vertices(); ++v) map[v] = v;
  map[again] = 33;
  CHECK(quads(b, &map) == orig);
}

TEST_CASE("stress: a few thousand random removals, moves and insertions stay exact") {
  const auto t0 = std::chrono::steady_clock::now();
  // Lattice points on three concentric spheres (exactly cospherical sets, coplanar
  // circles) for kind 2.
  std::vector<Vec3> shells;
  for (int r2 : {50, 89, 101, 146, 194}) {  // 84 + 144 + 168 + 192 + 240 points
    const auto s = lattice_sphere(r2);
    shells.insert(shells.end(), s.begin(), s.end());
  }
  for (int kind = 0; kind < 3; ++kind) {
    // kind 0: random doubles; kind 1: points on a small integer grid (ties everywhere);
    // kind 2: points of the lattice spheres.
    std::mt19937_64 rng(1000 + kind);
    auto point = [&] {
      if (kind == 0) return Vec3(static_cast<double>(rng() >> 11) * 0x1p-53,
                                 static_cast<double>(rng() >> 11) * 0x1p-53,
                                 static_cast<double>(rng() >> 11) * 0x1p-53);
      if (kind == 2) return shells[rng() % shells.size()];
      return Vec3(static_cast<double>(rng() % 12), static_cast<double>(rng() % 12),
                  static_cast<double>(rng() % 12));
    };
    Delaunay3 d;
    for (int i = 0; i < 500; ++i) d.insert(point());
    std::size_t removes = 0, moves = 0, inserts = 0, refused = 0;
    for (int step = 1; step <= 3000; ++step) {
      const auto n = static_cast<VertexId>(d.num_vertices());
      VertexId v = static_cast<VertexId>(rng() % n);
      for (int tries = 0; tries < 64 && d.is_removed(v); ++tries)
        v = static_cast<VertexId>(rng() % n);
      const unsigned op = static_cast<unsigned>(rng() % 8);
      if (d.is_removed(v) || op < 2) {
        d.insert(point());
        ++inserts;
      } else if (op < 5 && d.num_alive_vertices() > 200) {
        d.remove(v);
        ++removes;
      } else {
        const Vec3 p = op == 7 && kind == 0 ? d.point(v) + Vec3(0.01, -0.02, 0.015) : point();
        try {
          d.move(v, p);
          ++moves;
        } catch (const std::invalid_argument&) {
          ++refused;  // p is another vertex's point (often so on the grid)
        }
      }
      if (step % 50 == 0) {
        INFO("kind " << kind << " step " << step);
        REQUIRE(check_valid(d) == "ok");
      }
      if (step % 250 == 0) {
        INFO("kind " << kind << " step " << step);
        CHECK_FRESH(d);
      }
    }
    MESSAGE("kind " << kind << ": " << removes << " removals, " << moves << " moves, " << inserts
                    << " insertions, " << refused << " duplicate moves refused");
    CHECK(removes > 600);
    CHECK(moves > 600);
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  MESSAGE("stress: " << s << " s");
}
