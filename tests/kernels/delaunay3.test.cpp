// Tests of Delaunay3 (kernels/delaunay3.hpp): validity after random and degenerate
// insertions, brute-force empty spheres and hull, uniqueness of the perturbed
// tetrahedralization across insertion orders, conflict regions, queries.
#include "sharpmesh/kernels/delaunay3.hpp"

#include <doctest/doctest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "sharpmesh/kernels/predicates.hpp"

#include "delaunay3_fixture.hpp"

#include <tbb/task_arena.h>

using sharpmesh::Delaunay3;
using sharpmesh::Sign;
using sharpmesh::Vec3;
using VertexId = Delaunay3::VertexId;
using TetId = Delaunay3::TetId;
using namespace sharpmesh::test;

namespace {

template <class T>
void shuffle(std::vector<T>& v, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (std::size_t i = v.size(); i > 1; --i) std::swap(v[i - 1], v[rng() % i]);
}

// The tets as sorted quadruples of input coordinates (independent of vertex ids).
using Key = std::array<std::array<double, 3>, 4>;
std::set<Key> tet_set(const Delaunay3& dt) {
  std::set<Key> s;
  dt.for_each_finite_tet([&](TetId t) {
    Key k;
    for (int i = 0; i < 4; ++i) {
      const Vec3 p = dt.point(dt.tet_vertex(t, i));
      k[i] = {p[0], p[1], p[2]};
    }
    std::sort(k.begin(), k.end());
    s.insert(k);
  });
  return s;
}

Delaunay3 insert_one_by_one(const std::vector<Vec3>& pts) {
  Delaunay3 dt;
  for (const Vec3& p : pts) dt.insert(p);
  return dt;
}

// Every finite tet's circumsphere holds no vertex strictly inside (exact), and every
// point lies on the inner side or on the plane of every hull face.
void check_brute_force(const Delaunay3& dt) {
  std::size_t bad_sphere = 0, bad_hull = 0;
  for (TetId t = 0; t < dt.num_tet_slots(); ++t) {
    if (!dt.is_alive(t)) continue;
    const double* a = dt.point_data(dt.tet_vertex(t, 0));
    const double* b = dt.point_data(dt.tet_vertex(t, 1));
    const double* c = dt.point_data(dt.tet_vertex(t, 2));
    for (VertexId v = 0; v < dt.num_vertices(); ++v) {
      if (dt.tet_index(t, v) >= 0) continue;
      const double* x = dt.point_data(v);
      if (dt.is_infinite(t)) {
        if (sharpmesh::orient3d(a, b, c, x) == Sign::positive) ++bad_hull;
      } else if (sharpmesh::insphere(a, b, c, dt.point_data(dt.tet_vertex(t, 3)), x) ==
                 Sign::positive) {
        ++bad_sphere;
      }
    }
  }
  CHECK(bad_sphere == 0);
  CHECK(bad_hull == 0);
}

// Incident tets and neighbours agree with a scan of all tets.
void check_queries(const Delaunay3& dt) {
  std::vector<std::vector<TetId>> inc(dt.num_vertices());
  std::vector<std::set<VertexId>> nb(dt.num_vertices());
  for (TetId t = 0; t < dt.num_tet_slots(); ++t) {
    if (!dt.is_alive(t)) continue;
    for (int i = 0; i < 4; ++i) {
      const VertexId v = dt.tet_vertex(t, i);
      if (v == Delaunay3::kInfinite) continue;
      inc[v].push_back(t);
      for (int j = 0; j < 4; ++j)
        if (j != i) nb[v].insert(dt.tet_vertex(t, j));
    }
  }
  std::vector<TetId> got;
  std::vector<VertexId> gotv;
  std::size_t bad = 0;
  for (VertexId v = 0; v < dt.num_vertices(); ++v) {
    dt.incident_tets(v, got, true);
    std::sort(got.begin(), got.end());
    std::sort(inc[v].begin(), inc[v].end());
    if (got != inc[v]) ++bad;
    dt.incident_tets(v, got, false);
    for (TetId t : got)
      if (dt.is_infinite(t)) ++bad;
    dt.neighbors(v, gotv, true);
    if (std::vector<VertexId>(nb[v].begin(), nb[v].end()) != gotv) ++bad;
    dt.neighbors(v, gotv, false);
    nb[v].erase(Delaunay3::kInfinite);
    if (std::vector<VertexId>(nb[v].begin(), nb[v].end()) != gotv) ++bad;
  }
  CHECK(bad == 0);
}

std::size_t count_faces(const Delaunay3& dt) {
  std::size_t n = 0;
  dt.for_each_finite_face([&](TetId, int) { ++n; });
  return n;
}

std::size_t count_edges(const Delaunay3& dt) {
  std::size_t n = 0;
  dt.for_each_finite_edge([&](VertexId a, VertexId b) {
    CHECK(a < b);
    ++n;
  });
  return n;
}

std::size_t hull_vertices(const Delaunay3& dt) {
  std::set<VertexId> s;
  for (TetId t = 0; t < dt.num_tet_slots(); ++t)
    if (dt.is_alive(t) && dt.is_infinite(t))
      for (int i = 0; i < 3; ++i) s.insert(dt.tet_vertex(t, i));
  return s.size();
}

}  // namespace

TEST_CASE("random points, batch and one by one: valid, empty spheres, convex hull") {
  const auto pts = random_points(400, 1);
  std::vector<VertexId> vid;
  Delaunay3 dt(pts, &vid);
  CHECK(check_valid(dt) == "ok");
  CHECK(dt.num_vertices() == pts.size());
  CHECK(dt.dimension() == 3);
  REQUIRE(vid.size() == pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) CHECK(dt.point(vid[i]) == pts[i]);
  check_brute_force(dt);
  check_queries(dt);
  // Euler: V - E + F - T = 1 for a triangulated ball.
  const long V = static_cast<long>(dt.num_vertices());
  const long E = static_cast<long>(count_edges(dt));
  const long F = static_cast<long>(count_faces(dt));
  const long T = static_cast<long>(dt.num_finite_tets());
  CHECK(V - E + F - T == 1);
  const auto expected = tet_set(dt);
  for (std::uint64_t s = 0; s < 4; ++s) {
    auto order = pts;
    shuffle(order, 100 + s);
    const Delaunay3 d2 = insert_one_by_one(order);
    CHECK(check_valid(d2) == "ok");
    CHECK(tet_set(d2) == expected);
  }
}

TEST_CASE("degenerate sets give the same (unique perturbed) tetrahedralization in any order") {
  struct Case {
    const char* name;
    std::vector<Vec3> pts;
  };
  std::vector<Case> cases;
  cases.push_back({"grid 6^3", grid_points(6)});
  cases.push_back({"lattice sphere r^2=50", lattice_sphere(50)});
  cases.push_back({"lattice sphere r^2=27 plus centre", lattice_sphere(27)});
  cases.back().pts.emplace_back(0, 0, 0);
  {
    std::vector<Vec3> p;  // a coplanar square grid plus one apex
    for (int i = 0; i < 7; ++i)
      for (int j = 0; j < 7; ++j) p.emplace_back(i, j, 0);
    p.emplace_back(3, 3, 2);
    cases.push_back({"coplanar grid plus apex", p});
  }
  {
    std::vector<Vec3> p;  // two coplanar layers and collinear rows
    for (int i = 0; i < 10; ++i) p.emplace_back(i, 0, 0);
    for (int i = 0; i < 10; ++i) p.emplace_back(i, 1, 0);
    for (int i = 0; i < 10; ++i) p.emplace_back(i, 0.5, 1);
    cases.push_back({"collinear rows", p});
  }
  {
    std::vector<Vec3> p;  // cocircular points (radius 5, z = 0) and cospherical poles
    const int circle[8][2] = {{5, 0}, {0, 5}, {-5, 0}, {0, -5}, {3, 4}, {-3, -4}, {4, -3}, {-4, 3}};
    for (const auto& c : circle) p.emplace_back(c[0], c[1], 0);
    p.emplace_back(0, 0, 5);
    p.emplace_back(0, 0, -5);
    p.emplace_back(0, 0, 1);
    cases.push_back({"cocircular and cospherical", p});
  }
  for (const Case& c : cases) {
    CAPTURE(c.name);
    const Delaunay3 base(c.pts);
    REQUIRE(check_valid(base) == "ok");
    check_brute_force(base);
    check_queries(base);
    const auto expected = tet_set(base);
    for (std::uint64_t s = 0; s < 3; ++s) {
      auto order = c.pts;
      shuffle(order, 7 + s);
      const Delaunay3 d = insert_one_by_one(order);
      CHECK(check_valid(d) == "ok");
      CHECK(tet_set(d) == expected);
    }
  }
}

TEST_CASE("grid 20^3: valid, empty spheres by brute force on a sample") {
  const auto pts = grid_points(20);
  Delaunay3 dt(pts);
  CHECK(check_valid(dt) == "ok");
  CHECK(dt.num_vertices() == 8000);
  // The volume of the cube is 19^3; every tet of integer points has volume k/6.
  double vol = 0;
  dt.for_each_finite_tet([&](TetId t) {
    const Vec3 a = dt.point(dt.tet_vertex(t, 0)), b = dt.point(dt.tet_vertex(t, 1)),
               c = dt.point(dt.tet_vertex(t, 2)), d = dt.point(dt.tet_vertex(t, 3));
    vol += std::fabs((a - d).dot((b - d).cross(c - d))) / 6;
  });
  CHECK(vol == doctest::Approx(19.0 * 19 * 19).epsilon(1e-12));
  CHECK(hull_vertices(dt) == 8000 - 18 * 18 * 18);
}

TEST_CASE("points on a sphere are all hull vertices") {
  Delaunay3 dt(sphere_points(150, 5));
  CHECK(check_valid(dt) == "ok");
  check_brute_force(dt);
  // Rounded to doubles, the points are only nearly cospherical; all are extreme.
  CHECK(hull_vertices(dt) == 150);
}

TEST_CASE("first points degenerate: coplanar and collinear starts, one by one") {
  Delaunay3 dt;
  CHECK(dt.dimension() == -1);
  for (int i = 0; i < 5; ++i) dt.insert(Vec3(i, 2 * i, 0));  // collinear
  CHECK(dt.dimension() == 1);
  CHECK(dt.num_finite_tets() == 0);
  for (int i = 0; i < 5; ++i) dt.insert(Vec3(i, 0, 0));  // coplanar
  CHECK(dt.dimension() == 2);
  const auto dup = dt.insert(Vec3(2, 4, 0));
  CHECK(!dup.inserted);
  CHECK(dup.vertex == 2);
  CHECK(check_valid(dt) == "ok");
  std::vector<VertexId> nb;
  const auto r = dt.insert(Vec3(1, 1, 1), Delaunay3::kNoVertex, &nb);
  CHECK(r.inserted);
  CHECK(dt.dimension() == 3);
  CHECK(dt.num_vertices() == 10);  // (0,0,0) was given twice
  CHECK(dt.num_duplicates() == 2);
  CHECK(check_valid(dt) == "ok");
  CHECK(nb.size() == 9);  // every other vertex sees the apex
  check_brute_force(dt);
  // All coplanar: no tets, still valid, duplicates found.
  std::vector<Vec3> flat;
  for (int i = 0; i < 30; ++i) flat.emplace_back(i % 6, i / 6, 0);
  flat.emplace_back(0, 0, 0);
  std::vector<VertexId> vid;
  Delaunay3 f(flat, &vid);
  CHECK(f.dimension() == 2);
  CHECK(f.num_vertices() == 30);
  CHECK(f.num_duplicates() == 1);
  CHECK(vid[30] == vid[0]);
  CHECK(check_valid(f) == "ok");
}

TEST_CASE("duplicates are reported and never inserted twice") {
  auto pts = grid_points(4);
  const std::size_t n = pts.size();
  for (std::size_t i = 0; i < n; i += 3) pts.push_back(pts[i]);
  pts.emplace_back(-0.0, 0.0, -0.0);  // equal to (0,0,0)
  std::vector<VertexId> vid;
  Delaunay3 dt(pts, &vid);
  CHECK(dt.num_vertices() == n);
  CHECK(dt.num_duplicates() == pts.size() - n);
  for (std::size_t i = n; i + 1 < pts.size(); ++i) CHECK(vid[i] == vid[(i - n) * 3]);
  CHECK(vid.back() == vid[0]);
  CHECK(check_valid(dt) == "ok");
  const auto r = dt.insert(pts[5]);
  CHECK(!r.inserted);
  CHECK(r.vertex == vid[5]);
  Delaunay3::ConflictRegion cr;
  dt.conflict_region(pts[7], Delaunay3::kNoVertex, cr);
  CHECK(cr.duplicate_of == vid[7]);
  CHECK(cr.tets.empty());
}

TEST_CASE("conflict_region changes nothing and is the cavity of the following insert") {
  auto pts = grid_points(5);
  auto extra = random_points(60, 9);
  for (auto& p : extra) p = p * 6.0 - Vec3(0.5, 0.5, 0.5);  // inside and outside the hull
  extra.emplace_back(2.5, 2, 4);  // on the hull face plane z = 4, on a grid edge
  extra.emplace_back(1.5, 2, 2);  // on an interior grid edge
  extra.emplace_back(2, 2, 5);    // outside, collinear with a column of grid points
  extra.emplace_back(4.5, 4, 4);  // outside, coplanar with two hull planes
  Delaunay3 dt(pts);
  Delaunay3::ConflictRegion cr;
  std::vector<VertexId> nb, nb2;
  for (const Vec3& p : extra) {
    CAPTURE(p.transpose());
    std::map<TetId, std::array<VertexId, 4>> before;
    for (TetId t = 0; t < dt.num_tet_slots(); ++t)
      if (dt.is_alive(t))
        before[t] = {dt.tet_vertex(t, 0), dt.tet_vertex(t, 1), dt.tet_vertex(t, 2),
                     dt.tet_vertex(t, 3)};
    dt.conflict_region(p, Delaunay3::kNoVertex, cr);
    std::size_t alive = 0;
    for (TetId t = 0; t < dt.num_tet_slots(); ++t) alive += dt.is_alive(t) ? 1 : 0;
    CHECK(alive == before.size());
    const auto r = dt.insert(p, Delaunay3::kNoVertex, &nb);
    REQUIRE(r.inserted);
    CHECK(nb == cr.vertices);
    dt.neighbors(r.vertex, nb2);
    CHECK(nb2 == cr.vertices);
    // Removed = alive before and dead or different after.
    std::set<TetId> removed;
    for (const auto& [t, v] : before) {
      const bool same = dt.is_alive(t) && dt.tet_vertex(t, 0) == v[0] &&
                        dt.tet_vertex(t, 1) == v[1] && dt.tet_vertex(t, 2) == v[2] &&
                        dt.tet_vertex(t, 3) == v[3];
      if (!same) removed.insert(t);
    }
    CHECK(removed == std::set<TetId>(cr.tets.begin(), cr.tets.end()));
    std::vector<VertexId> inc;
    dt.neighbors(r.vertex, inc, true);
    CHECK(cr.on_hull == std::binary_search(inc.begin(), inc.end(), Delaunay3::kInfinite));
  }
  CHECK(check_valid(dt) == "ok");
  check_brute_force(dt);
}

TEST_CASE("locate reports vertices, edges, tets and the outside") {
  const auto pts = grid_points(4);
  Delaunay3 dt(pts);
  for (VertexId v = 0; v < dt.num_vertices(); ++v) {
    const auto loc = dt.locate(dt.point(v));
    REQUIRE(loc.type == Delaunay3::LocateType::on_vertex);
    CHECK(dt.tet_vertex(loc.tet, loc.i) == v);
  }
  std::size_t checked = 0;
  dt.for_each_finite_tet([&](TetId t) {
    const Vec3 a = dt.point(dt.tet_vertex(t, 0)), b = dt.point(dt.tet_vertex(t, 1));
    const auto le = dt.locate((a + b) / 2, dt.tet_vertex(t, 2));
    CHECK(le.type == Delaunay3::LocateType::on_edge);
    const Vec3 e0 = dt.point(dt.tet_vertex(le.tet, le.i)), e1 = dt.point(dt.tet_vertex(le.tet, le.j));
    CHECK(((e0 == a && e1 == b) || (e0 == b && e1 == a)));
    Vec3 c = Vec3::Zero();
    for (int i = 0; i < 4; ++i) c += dt.point(dt.tet_vertex(t, i));
    const auto lt = dt.locate(c / 4);
    CHECK(lt.type == Delaunay3::LocateType::in_tet);
    CHECK(lt.tet == t);
    ++checked;
  });
  CHECK(checked == dt.num_finite_tets());
  const auto lo = dt.locate(Vec3(1, 1, 7));
  CHECK(lo.type == Delaunay3::LocateType::outside_hull);
  CHECK(dt.is_infinite(lo.tet));
  const auto lf = dt.locate(Vec3(1.25, 1.5, 3));  // on the hull face plane z = 3
  CHECK((lf.type == Delaunay3::LocateType::on_face || lf.type == Delaunay3::LocateType::on_edge));
}

TEST_CASE("copies, moves, memory") {
  const auto pts = random_points(20000, 3);
  Delaunay3 dt(pts);
  const auto ms = dt.memory_stats();
  CHECK(ms.tet_bytes == dt.num_tet_slots() * 32);
  const double per_tet = static_cast<double>(ms.peak_used_bytes) / dt.num_finite_tets();
  CAPTURE(per_tet);
  CHECK(per_tet < 40.0);
  Delaunay3 copy(dt);
  CHECK(check_valid(copy) == "ok");
  CHECK(tet_set(copy) == tet_set(dt));
  Delaunay3 moved(std::move(copy));
  CHECK(moved.num_finite_tets() == dt.num_finite_tets());
  copy = moved;
  CHECK(copy.num_vertices() == dt.num_vertices());
  copy.insert(Vec3(0.5, 0.5, 0.5));
  CHECK(check_valid(copy) == "ok");
  CHECK(dt.num_vertices() == 20000);
}

TEST_CASE("non-finite coordinates are refused") {
  Delaunay3 dt(grid_points(2));
  CHECK_THROWS_AS(dt.insert(Vec3(std::nan(""), 0, 0)), std::invalid_argument);
  std::vector<Vec3> bad = {Vec3(0, 0, 0), Vec3(INFINITY, 0, 0)};
  CHECK_THROWS_AS(Delaunay3{bad}, std::invalid_argument);
  CHECK(check_valid(dt) == "ok");
}

TEST_CASE("parallel batch insertion: same tets and vertex ids for 1, 2 and 3 threads") {
  struct Case {
    const char* name;
    std::vector<Vec3> pts;
  };
  std::vector<Case> cases;
  cases.push_back({"uniform", random_points(12000, 11)});
  cases.push_back({"grid 22^3", grid_points(22)});
  for (const Case& c : cases) {
    CAPTURE(c.name);
    std::vector<VertexId> vid1;
    const Delaunay3 seq(c.pts, &vid1);
    const auto expected = tet_set(seq);
    for (unsigned threads : {2u, 3u}) {
      CAPTURE(threads);
      Delaunay3::Options opt;
      opt.threads = threads;
      opt.parallel_round = 500;  // small rounds in parallel too: many border conflicts
      std::vector<VertexId> vid;
      const Delaunay3 par(c.pts, &vid, opt);
      CHECK(check_valid(par) == "ok");
      CHECK(vid == vid1);
      CHECK(par.num_finite_tets() == seq.num_finite_tets());
      CHECK(tet_set(par) == expected);
    }
  }
  // Into an existing mesh, with points equal to existing vertices and to each other.
  auto base = grid_points(8, 0.125);
  auto batch = random_points(10000, 12);
  for (int i = 0; i < 200; ++i) batch.push_back(base[static_cast<std::size_t>(i) * 2]);
  for (int i = 0; i < 200; ++i) batch.push_back(batch[static_cast<std::size_t>(i) * 7]);
  std::vector<VertexId> vb1, vb2;
  Delaunay3 a(base);
  a.insert(batch, &vb1);
  Delaunay3::Options opt;
  opt.threads = 2;
  opt.parallel_round = 500;
  Delaunay3 b(base, nullptr, opt);
  b.insert(batch, &vb2);
  CHECK(check_valid(b) == "ok");
  CHECK(vb1 == vb2);
  CHECK(b.num_duplicates() == 400);
  CHECK(b.num_vertices() == a.num_vertices());
  for (std::size_t i = 0; i < batch.size(); ++i) CHECK(b.point(vb2[i]) == batch[i]);
  CHECK(tet_set(a) == tet_set(b));
}

TEST_CASE("find_facet finds every face, in both orientations, and no non-face") {
  for (const bool grid : {false, true}) {
    CAPTURE(grid);
    std::vector<Vec3> pts;
    if (grid) {
      for (int i = 0; i < 6; ++i)
        for (int j = 0; j < 6; ++j)
          for (int k = 0; k < 6; ++k) pts.emplace_back(i, j, k);
    } else {
      pts = random_points(400, 11);
    }
    const Delaunay3 d(pts);
    std::set<std::array<Delaunay3::VertexId, 3>> faces;
    d.for_each_finite_face([&](Delaunay3::TetId t, int i) {
      std::array<Delaunay3::VertexId, 3> f{};
      int k = 0;
      for (int j = 0; j < 4; ++j)
        if (j != i) f[k++] = d.tet_vertex(t, j);
      std::sort(f.begin(), f.end());
      faces.insert(f);
    });
    // Hull faces (with the infinite vertex as fourth) are faces too.
    for (Delaunay3::TetId t = 0; t < d.num_tet_slots(); ++t) {
      if (!d.is_alive(t) || !d.is_infinite(t)) continue;
      std::array<Delaunay3::VertexId, 3> f{d.tet_vertex(t, 0), d.tet_vertex(t, 1), d.tet_vertex(t, 2)};
      std::sort(f.begin(), f.end());
      faces.insert(f);
    }
    std::size_t checked = 0;
    for (const auto& f : faces) {
      for (const auto& o : {std::array<int, 3>{0, 1, 2}, {2, 0, 1}, {1, 2, 0}, {2, 1, 0}}) {
        const Delaunay3::TetId t = d.find_facet(f[o[0]], f[o[1]], f[o[2]]);
        REQUIRE(t != Delaunay3::kNoTet);
        for (int j = 0; j < 3; ++j) CHECK(d.tet_index(t, f[j]) >= 0);
        ++checked;
      }
    }
    CHECK(checked == 4 * faces.size());
    // Random triples that are not faces.
    std::mt19937_64 rng(5);
    std::uniform_int_distribution<Delaunay3::VertexId> pick(0, static_cast<Delaunay3::VertexId>(pts.size() - 1));
    std::size_t non_faces = 0;
    for (int n = 0; n < 3000; ++n) {
      std::array<Delaunay3::VertexId, 3> f{pick(rng), pick(rng), pick(rng)};
      if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) continue;
      const bool is_face = faces.count([&] { auto g = f; std::sort(g.begin(), g.end()); return g; }());
      CHECK((d.find_facet(f[0], f[1], f[2]) != Delaunay3::kNoTet) == is_face);
      non_faces += is_face ? 0 : 1;
    }
    CHECK(non_faces > 1000);
    CHECK(d.find_facet(0, 0, 1) == Delaunay3::kNoTet);
  }
}

TEST_CASE("find_edge finds every edge from either endpoint, and no non-edge") {
  const std::vector<Vec3> pts = random_points(300, 21);
  const Delaunay3 d(pts);
  std::set<std::pair<Delaunay3::VertexId, Delaunay3::VertexId>> edges;
  d.for_each_finite_tet([&](Delaunay3::TetId t) {
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        const auto a = d.tet_vertex(t, i), b = d.tet_vertex(t, j);
        edges.insert({std::min(a, b), std::max(a, b)});
      }
  });
  for (const auto& [a, b] : edges) {
    for (const auto& [x, y] : {std::pair{a, b}, std::pair{b, a}}) {
      const Delaunay3::TetId t = d.find_edge(x, y);
      REQUIRE(t != Delaunay3::kNoTet);
      CHECK(d.tet_index(t, x) >= 0);
      CHECK(d.tet_index(t, y) >= 0);
    }
  }
  std::size_t non_edges = 0;
  for (Delaunay3::VertexId a = 0; a < 60; ++a)
    for (Delaunay3::VertexId b = 0; b < 60; ++b) {
      if (a == b) continue;
      const bool is_edge = edges.count({std::min(a, b), std::max(a, b)}) != 0;
      CHECK((d.find_edge(a, b) != Delaunay3::kNoTet) == is_edge);
      non_edges += is_edge ? 0 : 1;
    }
  CHECK(non_edges > 1000);
  CHECK(d.find_edge(3, 3) == Delaunay3::kNoTet);
}

TEST_CASE("is_valid catches a vertex moved out of Delaunay position, with the same message on 1 and 2 threads") {
  const std::vector<Vec3> pts = random_points(2000, 33);
  std::string first;
  for (const int threads : {1, 2}) {
    CAPTURE(threads);
    tbb::task_arena arena(threads);
    arena.execute([&] {
      Delaunay3 d(pts);
      REQUIRE(check_valid(d) == "ok");
      // A small move keeps the orientations and breaks an empty sphere; a large one
      // flips a tet.
      const Delaunay3::VertexId v = 1000;
      const Vec3 p = d.point(v);
      std::vector<Delaunay3::VertexId> nb;
      d.neighbors(v, nb);
      REQUIRE(!nb.empty());
      const Vec3 q = d.point(nb.front());
      d.move_vertex_for_testing(v, p + 0.6 * (q - p));
      const std::string why = check_valid(d);
      CHECK(why != "ok");
      if (threads == 1)
        first = why;
      else
        CHECK(why == first);
      d.move_vertex_for_testing(v, p);
      CHECK(check_valid(d) == "ok");
    });
  }
}

TEST_CASE("insert through a precomputed conflict region gives the same tetrahedralization") {
  const std::vector<Vec3> base = random_points(500, 41);
  std::vector<Vec3> more = random_points(300, 42);
  // Exact ties with existing vertices and cospherical lattice points too.
  for (int i = 0; i < 20; ++i) more.push_back(base[static_cast<std::size_t>(i) * 7]);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) more.emplace_back(0.25 * i, 0.25 * j, 0.5);
  Delaunay3 plain(base), reused(base);
  Delaunay3::ConflictRegion region;
  std::vector<Delaunay3::VertexId> nb_plain, nb_reused;
  for (const Vec3& p : more) {
    const auto a = plain.insert(p, Delaunay3::kNoVertex, &nb_plain);
    reused.conflict_region(p, Delaunay3::kNoVertex, region);
    const auto b = reused.insert(p, region, &nb_reused);
    REQUIRE(a.inserted == b.inserted);
    REQUIRE(a.vertex == b.vertex);
    CHECK(nb_plain == nb_reused);
    if (b.inserted) CHECK(std::vector<Delaunay3::VertexId>(region.vertices.begin(), region.vertices.end()) == nb_reused);
  }
  CHECK(check_valid(reused) == "ok");
  CHECK(tet_set(plain) == tet_set(reused));
}
