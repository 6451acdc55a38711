// Collar records and the store's collar operations (modules/collar.hpp, the "Collar"
// section of modules/mesh_store.hpp): pieces as face-mesh constraints, collar simplices,
// collar splits (midpoints of strips, arc midpoints of sectors with the tangent child
// disks of the paper's Figure 7), and Step 2c's rebuild from the segment vertices.
#include "sharpmesh/modules/collar.hpp"

#include "sharpmesh/kernels/constructions.hpp"
#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/mesh_store.hpp"

#include <doctest/doctest.h>
#include <gmpxx.h>

#include <algorithm>
#include <cmath>
#include <random>

using namespace sharpmesh;

namespace {

// The unit square face in z = 0 (vertices 0..3) inside the default box.
Plc square_plc() {
  PlcInput in;
  in.source = "collar-test";
  in.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  PlcInput::Facet f;
  f.polygons = {{0, 1, 2, 3}};
  in.facets = {f};
  return Plc::build(in);
}

Index input_face(const Plc& plc) {
  for (Index f = 0; f < plc.num_faces(); ++f)
    if (!plc.face(f).box) return f;
  FAIL("no input face");
  return kNoIndex;
}

void insert_plc_vertices(MeshStore& store) {
  std::vector<PointRequest> batch;
  for (Index v = 0; v < store.plc().num_points(); ++v) batch.push_back(PointRequest::plc_vertex(v));
  store.insert_batch(batch);
}

// A strip over subsegment (a, b) of the segment with collar points pa, pb.
Index add_bottom_strip(MeshStore& store, Index face, Index segment, Index a, Index b, Index pa,
                       Index pb) {
  CollarPiece p;
  p.kind = CollarPieceKind::strip;
  p.face = face;
  p.segment = segment;
  p.base_a = a;
  p.base_b = b;
  p.chain = {pa, pb};
  return store.add_collar_piece(p);
}

struct Fixture {
  MeshStore store{square_plc()};
  Index face = kNoIndex;
  Index bottom = kNoIndex, left = kNoIndex;  // segments (0,0)-(1,0) and (0,0)-(0,1)
  Index b25 = kNoIndex, b50 = kNoIndex, b75 = kNoIndex, l25 = kNoIndex;
  Index p25 = kNoIndex, p50 = kNoIndex, p75 = kNoIndex, arc = kNoIndex;

  Fixture() {
    const Plc& plc = store.plc();
    face = input_face(plc);
    bottom = plc.find_segment(0, 1);
    left = plc.find_segment(0, 3);
    REQUIRE(bottom != kNoIndex);
    REQUIRE(left != kNoIndex);
    insert_plc_vertices(store);
    REQUIRE(store.face_meshes().built());
    // The parameter runs from the segment's endpoint a (the smaller Plc id: vertex 0).
    b25 = store.insert_on_segment(bottom, 0.25).vertex;
    b50 = store.insert_on_segment(bottom, 0.5).vertex;
    b75 = store.insert_on_segment(bottom, 0.75).vertex;
    l25 = store.insert_on_segment(left, 0.25).vertex;
    p25 = store.insert_on_face(face, Vec3(0.25, 0.1, 0), VertexKind::collar).vertex;
    p50 = store.insert_on_face(face, Vec3(0.5, 0.1, 0), VertexKind::collar).vertex;
    p75 = store.insert_on_face(face, Vec3(0.75, 0.1, 0), VertexKind::collar).vertex;
    // On the circle of radius 0.25 about vertex 0, at height 0.1 (rule 2).
    arc = store.insert_on_face(face, Vec3(std::sqrt(0.0625 - 0.01), 0.1, 0), VertexKind::collar)
              .vertex;
  }

  Index add_strip(Index a, Index b, Index pa, Index pb) {
    return add_bottom_strip(store, face, bottom, a, b, pa, pb);
  }
  Index add_sector() {
    CollarPiece p;
    p.kind = CollarPieceKind::sector;
    p.face = face;
    p.base_a = store.mesh_vertex(0);
    p.radius = 0.25;
    p.chain = {b25, arc, l25};
    return store.add_collar_piece(p);
  }
};

// Exact: is p strictly inside the circle through a, b, c (2D, z ignored)? Sign of the
// incircle determinant over the rationals, oriented by orient2d.
bool exact_in_circumcircle(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p) {
  auto q = [](double x) { return mpq_class(x); };
  const mpq_class adx = q(a.x()) - q(p.x()), ady = q(a.y()) - q(p.y());
  const mpq_class bdx = q(b.x()) - q(p.x()), bdy = q(b.y()) - q(p.y());
  const mpq_class cdx = q(c.x()) - q(p.x()), cdy = q(c.y()) - q(p.y());
  const mpq_class det = (adx * adx + ady * ady) * (bdx * cdy - cdx * bdy) -
                        (bdx * bdx + bdy * bdy) * (adx * cdy - cdx * ady) +
                        (cdx * cdx + cdy * cdy) * (adx * bdy - bdx * ady);
  const mpq_class orient = (q(b.x()) - q(a.x())) * (q(c.y()) - q(a.y())) -
                           (q(b.y()) - q(a.y())) * (q(c.x()) - q(a.x()));
  return sgn(det) * sgn(orient) > 0;
}

}  // namespace

TEST_CASE("collar pieces become constraints of their face mesh and index their vertices") {
  Fixture fx;
  const Index s1 = fx.add_strip(fx.b25, fx.b50, fx.p25, fx.p50);
  const Index s2 = fx.add_strip(fx.b50, fx.b75, fx.p50, fx.p75);
  const Index sec = fx.add_sector();
  CHECK_NOTHROW(fx.store.check_invariants());
  const CollarRecords& c = fx.store.collar();
  CHECK(c.num_pieces() == 3);
  CHECK(c.num_collar_segments() == 4);
  const FaceTriangulation& ft = fx.store.face_meshes().mesh(fx.face);
  auto local = [&](Index v) { return ft.find_vertex(static_cast<FaceTriangulation::GlobalId>(v)); };
  FaceTriangulation::ConstraintInfo info;
  REQUIRE(ft.constraint_info(local(fx.p25), local(fx.p50), info));
  CHECK(info.tag == (kCollarConstraintTag | s1));
  REQUIRE(ft.constraint_info(local(fx.arc), local(fx.l25), info));
  CHECK(info.tag == (kCollarConstraintTag | sec));
  // p50 is shared by both strips, the sector centre belongs to the sector.
  const auto ps = c.pieces_of_vertex(fx.p50);
  CHECK(std::vector<Index>(ps.begin(), ps.end()) == std::vector<Index>{s1, s2});
  CHECK(c.pieces_of_vertex(fx.store.mesh_vertex(0)).size() == 1);
  CHECK(c.pieces_of_vertex(fx.store.mesh_vertex(2)).empty());
  // Collar simplices: the triangles tiling each piece.
  CHECK(c.collar_triangle_piece(fx.store, fx.b25, fx.b50, fx.p50) == s1);
  CHECK(c.collar_triangle_piece(fx.store, fx.p25, fx.p50, fx.b25) == s1);
  CHECK(c.collar_triangle_piece(fx.store, fx.store.mesh_vertex(0), fx.arc, fx.l25) == sec);
  CHECK(c.collar_triangle_piece(fx.store, fx.p25, fx.p50, fx.p75) == kNoIndex);
  // Across the common side (b50, p50) of the two strips, inside their union.
  CHECK(c.collar_triangle_piece(fx.store, fx.b25, fx.p75, fx.b75) == s1);
  // Every face-mesh triangle inside the face whose corners are one piece's vertices lies
  // inside that piece's polygon: its centroid is in the strip [0.25, 0.75] x [0, 0.1] or
  // in the sector of radius 0.25.
  std::size_t collar_triangles = 0;
  ft.for_each_inside_triangle([&](FaceTriangulation::TriangleId t) {
    const auto v = ft.vertices(t);
    const Index a = ft.global_id(v[0]), b = ft.global_id(v[1]), d = ft.global_id(v[2]);
    const Index piece = c.collar_triangle_piece(fx.store, a, b, d);
    if (piece == kNoIndex) return;
    ++collar_triangles;
    const Vec3 g = (fx.store.point(a) + fx.store.point(b) + fx.store.point(d)) / 3;
    if (piece == sec) CHECK(g.norm() < 0.25);
    else CHECK((g.y() > 0 && g.y() < 0.1 && g.x() > 0.25 && g.x() < 0.75));
  });
  CHECK(collar_triangles == 6);  // 2 per strip, 2 in the sector (two chords)
  // Collared subsegments need the placement.
  CHECK_FALSE(c.is_collar_subsegment(fx.store, fx.b25, fx.b50));
  std::vector<std::uint8_t> segs(fx.store.plc().num_segments(), 0), verts(fx.store.plc().num_points(), 0);
  segs[fx.bottom] = 1;
  verts[0] = verts[1] = 1;
  fx.store.set_collar_placement(segs, verts);
  CHECK(c.segment_collared(fx.bottom));
  CHECK_FALSE(c.segment_collared(fx.left));
  CHECK(c.vertex_collared(0));
  CHECK(c.is_collar_subsegment(fx.store, fx.b25, fx.b50));
  CHECK(c.is_collar_subsegment(fx.store, fx.b50, fx.b25));
  CHECK(c.is_collar_subsegment(fx.store, fx.store.mesh_vertex(0), fx.b25));
  CHECK_FALSE(c.is_collar_subsegment(fx.store, fx.b25, fx.b75));  // not consecutive
  // The end subsegment of the uncollared left segment at the collared vertex 0 bounds the
  // sector: protected too. Its end at the uncollared vertex 3 is not.
  CHECK(c.is_collar_subsegment(fx.store, fx.store.mesh_vertex(0), fx.l25));
  CHECK_FALSE(c.is_collar_subsegment(fx.store, fx.l25, fx.store.mesh_vertex(3)));
  CHECK_THROWS_AS(fx.store.set_collar_placement({1}, verts), std::invalid_argument);
}

TEST_CASE("malformed pieces are refused before anything changes") {
  Fixture fx;
  CollarPiece p;
  p.kind = CollarPieceKind::strip;
  p.face = fx.face;
  p.segment = fx.bottom;
  p.base_a = fx.b25;
  p.base_b = fx.b75;  // not a subsegment
  p.chain = {fx.p25, fx.p75};
  CHECK_THROWS_AS(fx.store.add_collar_piece(p), std::invalid_argument);
  p.base_b = fx.b50;
  p.chain = {fx.p25};
  CHECK_THROWS_AS(fx.store.add_collar_piece(p), std::invalid_argument);
  CollarPiece s;
  s.kind = CollarPieceKind::sector;
  s.face = fx.face;
  s.base_a = fx.b25;  // not a Plc vertex
  s.radius = 0.25;
  s.chain = {fx.b50, fx.p50};
  CHECK_THROWS_AS(fx.store.add_collar_piece(s), std::invalid_argument);
  CHECK(fx.store.collar().empty());
  CHECK_NOTHROW(fx.store.check_invariants());
}

TEST_CASE("a chord that would cross a constraint is a meshing error naming the face") {
  Fixture fx;
  fx.add_strip(fx.b25, fx.b50, fx.p25, fx.p50);
  CollarPiece p;
  p.kind = CollarPieceKind::strip;
  p.face = fx.face;
  p.segment = fx.bottom;
  p.base_a = fx.b50;
  p.base_b = fx.b75;
  p.chain = {fx.l25, fx.b50};  // (0, 0.25)-(0.5, 0) crosses the collar constraint p25-p50 at x = 0.3
  try {
    fx.store.add_collar_piece(p);
    FAIL("expected a MeshingError");
  } catch (const MeshingError& e) {
    CHECK(std::string(e.what()).find("face " + std::to_string(fx.face)) != std::string::npos);
  }
}

TEST_CASE("splitting a strip's collar segment: midpoint, diametral child disks") {
  Fixture fx;
  const Index s1 = fx.add_strip(fx.b25, fx.b50, fx.p25, fx.p50);
  const CollarSegmentRef seg{s1, 0};
  CHECK(fx.store.collar_split_point(seg).isApprox(Vec3(0.375, 0.1, 0)));
  const std::size_t n = fx.store.num_vertices();
  const Insertion ins = fx.store.split_collar_segment(seg);
  CHECK(ins.vertex == n);
  CHECK(fx.store.vertex(ins.vertex).kind == VertexKind::collar);
  CHECK(fx.store.vertex(ins.vertex).owner == FeatureRef{FeatureDim::face, fx.face});
  CHECK_FALSE(ins.new_neighbors.empty());
  const CollarPiece& p = fx.store.collar().piece(s1);
  CHECK(p.chain == std::vector<Index>{fx.p25, ins.vertex, fx.p50});
  REQUIRE(p.disks.size() == 2);
  CHECK(p.disks[0].center.isApprox(Vec3(0.3125, 0.1, 0)));
  CHECK(p.disks[0].radius == doctest::Approx(0.0625));
  CHECK(p.disks[1].center.isApprox(Vec3(0.4375, 0.1, 0)));
  CHECK_NOTHROW(fx.store.check_invariants());
  CHECK(fx.store.collar().collar_triangle_piece(fx.store, fx.p25, ins.vertex, fx.b25) == s1);
  // The new face triangles were reported for requeueing.
  CHECK_FALSE(fx.store.face_meshes().last_created().empty());
  CHECK_THROWS_AS(fx.store.split_collar_segment({s1, 2}), std::invalid_argument);
}

TEST_CASE("splitting a sector's chord: arc midpoint, child disks inside the parent (Fig. 7)") {
  Fixture fx;
  const Index sec = fx.add_sector();
  const Vec3 q0 = fx.store.point(fx.store.mesh_vertex(0));
  // Split the wide chord (arc -> l25) three times, always the first child.
  for (int round = 0; round < 3; ++round) {
    const CollarPiece before = fx.store.collar().piece(sec);
    const Index edge = static_cast<Index>(before.chain.size() - 2);
    const CollarDisk parent = before.disks[edge];
    const Vec3 x = fx.store.point(before.chain[edge]), y = fx.store.point(before.chain[edge + 1]);
    const Insertion ins = fx.store.split_collar_segment({sec, edge});
    const Vec3 m = fx.store.point(ins.vertex);
    CHECK((m - q0).norm() == doctest::Approx(0.25));
    // Halfway in angle.
    CHECK((m - x).norm() == doctest::Approx((m - y).norm()));
    const CollarPiece& after = fx.store.collar().piece(sec);
    REQUIRE(after.disks.size() == before.disks.size() + 1);
    for (int k = 0; k < 2; ++k) {
      const CollarDisk& d = after.disks[edge + k];
      const Vec3 end = k == 0 ? x : y;
      // Both endpoints on the child's circle, the child inside the parent.
      CHECK((end - d.center).norm() == doctest::Approx(d.radius));
      CHECK((m - d.center).norm() == doctest::Approx(d.radius));
      CHECK((d.center - parent.center).norm() + d.radius <= parent.radius * (1 + 1e-12));
    }
    CHECK_NOTHROW(fx.store.check_invariants());
  }
}

TEST_CASE("child_disk: tangent at x when the diametral disk sticks out of the parent") {
  // Parent: the diametral disk of the chord of a 90-degree arc of the unit circle.
  const Vec3 a(1, 0, 0), b(0, 1, 0);
  const CollarDisk parent = diametral_disk(a, b);
  const Vec3 m = Vec3(1, 1, 0).normalized();
  const CollarDisk d = child_disk(parent, a, m);
  CHECK((d.center - a).norm() == doctest::Approx(d.radius));
  CHECK((d.center - m).norm() == doctest::Approx(d.radius));
  CHECK((d.center - parent.center).norm() + d.radius <= parent.radius * (1 + 1e-12));
  // Its centre lies on the line from a to the parent's centre (tangency at a).
  CHECK(((d.center - a).normalized() - (parent.center - a).normalized()).norm() < 1e-12);
  // A child that fits keeps its diametral disk.
  const CollarDisk inner = child_disk(parent, a, 0.5 * (a + b));
  CHECK(inner.center.isApprox(0.75 * a + 0.25 * b));
}

TEST_CASE("in_disk projects onto the plane; in_triangle_circumball agrees with exact arithmetic") {
  const CollarDisk d{Vec3(0, 0, 0), 1};
  CHECK(in_disk(d, Vec3::UnitZ(), Vec3(0.5, 0.5, 7)));
  CHECK_FALSE(in_disk(d, Vec3::UnitZ(), Vec3(0.8, 0.8, 0)));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  int agree = 0, total = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3 a(u(rng), u(rng), 0), b(u(rng), u(rng), 0), c(u(rng), u(rng), 0), p(u(rng), u(rng), 0);
    // In the plane the circumball's section is the circumcircle; skip near-ties, where the
    // rounded centre may decide either way (the documented tolerance).
    const Vec3 o = circumcenter(a, b, c);
    const double r = (a - o).norm();
    if (std::abs((p - o).norm() - r) < 1e-9 * (1 + r)) continue;
    ++total;
    if (in_triangle_circumball(a, b, c, p) == exact_in_circumcircle(a, b, c, p)) ++agree;
  }
  CHECK(agree == total);
  // Off the plane: inside the sphere, not just the cylinder over the circle.
  const Vec3 a(1, 0, 0), b(-1, 0, 0), c(0, 1, 0);
  CHECK(in_triangle_circumball(a, b, c, Vec3(0, 0, 0.9)));
  CHECK_FALSE(in_triangle_circumball(a, b, c, Vec3(0, 0, 1.1)));
}

TEST_CASE("discard_face_and_volume_vertices keeps Plc, segment and box vertices with their stages") {
  MeshStore store(square_plc());
  const Plc& plc = store.plc();
  const Index face = input_face(plc);
  store.begin_stage("0");
  std::vector<PointRequest> batch;
  for (Index v = 0; v < plc.num_points(); ++v) batch.push_back(PointRequest::plc_vertex(v));
  Index box_face = kNoIndex;
  for (Index f = 0; f < plc.num_faces(); ++f)
    if (plc.face(f).box) box_face = f;
  const PlcFace& bf = plc.face(box_face);
  const Vec3 box_centre = 0.25 * (plc.point(bf.loops[0][0]) + plc.point(bf.loops[0][1]) +
                                  plc.point(bf.loops[0][2]) + plc.point(bf.loops[0][3]));
  batch.push_back(PointRequest::on_face(box_face, box_centre, VertexKind::box));
  store.insert_batch(batch);
  store.begin_stage("1a");
  const Index bottom = plc.find_segment(0, 1);
  store.insert_on_segment(bottom, 0.5);
  store.begin_stage("2b");
  store.insert_on_face(face, Vec3(0.5, 0.5, 0));
  store.insert_in_volume(Vec3(0.5, 0.5, 0.5));
  store.insert_on_segment(bottom, 0.25);
  const std::size_t before = store.num_vertices();
  store.set_vertex_limit(before + 3);
  store.discard_face_and_volume_vertices();
  CHECK(store.num_vertices() == before - 2);
  CHECK(store.vertex_limit() == before + 3);
  CHECK_NOTHROW(store.check_invariants());
  CHECK(store.face_record(face).vertices.empty());
  CHECK(store.face_record(box_face).vertices.size() == 1);
  CHECK(store.num_interior_vertices(bottom) == 2);
  // Stages survive the renumbering; the chain order too.
  const Index first = store.next_on_segment(bottom, store.segment_start(bottom));
  CHECK(store.parameter(bottom, first) == 0.25);
  CHECK(store.stage_names()[store.vertex(first).stage] == "2b");
  const Index second = store.next_on_segment(bottom, first);
  CHECK(store.stage_names()[store.vertex(second).stage] == "1a");
  CHECK(store.stage_names()[store.vertex(store.mesh_vertex(0)).stage] == "0");
  CHECK(store.current_stage() == "2b");
  for (Index v = 0; v < store.num_vertices(); ++v) {
    const FeatureDim d = store.vertex(v).owner.dim;
    CHECK((d == FeatureDim::vertex || d == FeatureDim::segment ||
           store.vertex(v).kind == VertexKind::box));
  }
}

namespace {

// Two adjacent strips over (0.25, 0.5) and (0.5, 0.75) of the square's bottom edge, with
// collar points p25 = (0.25, 0.1), pm = (0.5, hm), p75 = (0.75, 0.1): a peak at pm for
// hm > 0.1 (the union of the strips is convex), a valley for hm < 0.1 (reflex at pm).
struct TwoStrips {
  MeshStore store{square_plc()};
  Index face = kNoIndex, bottom = kNoIndex;
  Index b25 = kNoIndex, b50 = kNoIndex, b75 = kNoIndex;
  Index p25 = kNoIndex, pm = kNoIndex, p75 = kNoIndex;
  Index s1 = kNoIndex, s2 = kNoIndex;

  explicit TwoStrips(double hm) {
    const Plc& plc = store.plc();
    face = input_face(plc);
    bottom = plc.find_segment(0, 1);
    REQUIRE(bottom != kNoIndex);
    insert_plc_vertices(store);
    b25 = store.insert_on_segment(bottom, 0.25).vertex;
    b50 = store.insert_on_segment(bottom, 0.5).vertex;
    b75 = store.insert_on_segment(bottom, 0.75).vertex;
    p25 = store.insert_on_face(face, Vec3(0.25, 0.1, 0), VertexKind::collar).vertex;
    pm = store.insert_on_face(face, Vec3(0.5, hm, 0), VertexKind::collar).vertex;
    p75 = store.insert_on_face(face, Vec3(0.75, 0.1, 0), VertexKind::collar).vertex;
    s1 = add(b25, b50, p25, pm);
    s2 = add(b50, b75, pm, p75);
  }
  Index add(Index a, Index b, Index pa, Index pb) {
    return add_bottom_strip(store, face, bottom, a, b, pa, pb);
  }
  // Splits the two collar segments at pm `rounds` times each, so the chain points next to
  // pm close in on it (Step 3 does this near a collar point; docs/collar.md).
  void split_towards_peak(int rounds) {
    for (int r = 0; r < rounds; ++r) {
      const CollarPiece& a = store.collar().piece(s1);
      store.split_collar_segment({s1, static_cast<Index>(a.chain.size() - 2)});
      store.split_collar_segment({s2, 0});
    }
  }
  const FaceTriangulation& mesh() const { return store.face_meshes().mesh(face); }
  std::array<mpq_class, 2> local(Index v) const {
    const Vec2 q = mesh().to_local(store.point(v));
    return {mpq_class(q.x()), mpq_class(q.y())};
  }
};

using Q2 = std::array<mpq_class, 2>;

int exact_orient(const Q2& a, const Q2& b, const Q2& c) {
  return sgn((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
}

// Exact over the rationals: is p strictly inside the simple polygon `poly`? On an edge:
// no. Otherwise the crossing number of the ray to +x.
bool exact_strictly_inside(const std::vector<Q2>& poly, const Q2& p) {
  bool inside = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Q2& a = poly[i];
    const Q2& b = poly[j];
    if (exact_orient(a, b, p) == 0 && std::min(a[0], b[0]) <= p[0] && p[0] <= std::max(a[0], b[0]) &&
        std::min(a[1], b[1]) <= p[1] && p[1] <= std::max(a[1], b[1]))
      return false;
    if ((a[1] > p[1]) != (b[1] > p[1])) {
      const mpq_class x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
      if (p[0] < x) inside = !inside;
    }
  }
  return inside;
}

// The piece's polygon in the face frame, as in_piece_region reads it.
std::vector<Q2> piece_polygon(const TwoStrips& t, const CollarPiece& p) {
  std::vector<Q2> poly{t.local(p.base_a), t.local(p.base_b)};
  for (auto it = p.chain.rbegin(); it != p.chain.rend(); ++it) poly.push_back(t.local(*it));
  return poly;
}

// The union of the two strips: base b25, b50, b75, then the chains back.
std::vector<Q2> union_polygon(const TwoStrips& t) {
  std::vector<Q2> poly{t.local(t.b25), t.local(t.b50), t.local(t.b75)};
  const auto& c2 = t.store.collar().piece(t.s2).chain;
  const auto& c1 = t.store.collar().piece(t.s1).chain;
  for (auto it = c2.rbegin(); it != c2.rend(); ++it) poly.push_back(t.local(*it));
  for (auto it = c1.rbegin() + 1; it != c1.rend(); ++it) poly.push_back(t.local(*it));
  return poly;
}

// Every inside triangle of the face: a collar simplex iff its centroid (exact, rational)
// lies strictly inside the union of the strips. Returns how many collar simplices have
// corners of both strips only (across the common side).
int check_against_union(const TwoStrips& t) {
  const FaceTriangulation& ft = t.mesh();
  const std::vector<Q2> poly = union_polygon(t);
  const CollarRecords& c = t.store.collar();
  int across = 0, checked = 0;
  ft.for_each_inside_triangle([&](FaceTriangulation::TriangleId id) {
    const auto v = ft.vertices(id);
    std::array<Index, 3> g{};
    for (int i = 0; i < 3; ++i) g[i] = ft.global_id(v[i]);
    Q2 centroid{0, 0};
    for (Index x : g) {
      const Q2 q = t.local(x);
      centroid[0] += q[0] / 3;
      centroid[1] += q[1] / 3;
    }
    const bool in_union = exact_strictly_inside(poly, centroid);
    const Index piece = c.collar_triangle_piece(t.store, g[0], g[1], g[2]);
    CAPTURE(g[0]);
    CAPTURE(g[1]);
    CAPTURE(g[2]);
    CHECK(in_union == (piece != kNoIndex));
    ++checked;
    if (piece != kNoIndex) {
      int only1 = 0, only2 = 0;
      for (Index x : g) {
        const auto ps = c.pieces_of_vertex(x);
        const bool in1 = std::binary_search(ps.begin(), ps.end(), t.s1);
        const bool in2 = std::binary_search(ps.begin(), ps.end(), t.s2);
        only1 += in1 && !in2;
        only2 += in2 && !in1;
      }
      if (only1 > 0 && only2 > 0) ++across;
    }
  });
  CHECK(checked > 0);
  return across;
}

}  // namespace

TEST_CASE("collar simplices across the common side of two strips: exact against the union") {
  SUBCASE("a peak at the common collar point: the face mesh flips the common side") {
    TwoStrips t(0.2);
    CHECK(t.store.collar().next_strip(t.s1) == t.s2);
    CHECK(t.store.collar().previous_strip(t.s2) == t.s1);
    CHECK(t.store.collar().next_strip(t.s2) == kNoIndex);
    CHECK(check_against_union(t) == 0);  // no flip yet
    t.split_towards_peak(4);
    const FaceTriangulation& ft = t.mesh();
    auto lv = [&](Index v) { return ft.find_vertex(static_cast<FaceTriangulation::GlobalId>(v)); };
    // The common side (b50, pm) is no constraint, and the Delaunay face mesh flipped it.
    CHECK_FALSE(ft.is_edge(lv(t.b50), lv(t.pm)));
    CHECK(check_against_union(t) >= 1);
    CHECK_NOTHROW(t.store.check_invariants());
  }
  SUBCASE("a valley at the common collar point: the triangle in the notch is no collar simplex") {
    TwoStrips t(0.05);
    t.split_towards_peak(3);
    const CollarRecords& c = t.store.collar();
    const auto& c1 = c.piece(t.s1).chain;
    const Index x = c1[c1.size() - 2], y = c.piece(t.s2).chain[1];
    CHECK(c.collar_triangle_piece(t.store, x, t.pm, y) == kNoIndex);
    // The same corners in the other orientation, and a triangle across the side below.
    CHECK(c.collar_triangle_piece(t.store, y, t.pm, x) == kNoIndex);
    CHECK(c.collar_triangle_piece(t.store, t.b25, t.b50, t.pm) == t.s1);
    check_against_union(t);
  }
}

TEST_CASE("in_piece_region agrees with exact arithmetic near the piece's boundary") {
  TwoStrips t(0.2);
  t.split_towards_peak(2);
  Fixture fx;
  const Index sec = fx.add_sector();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(0, 1);
  auto nudge = [&](double x) {
    const int k = static_cast<int>(rng() % 5) - 2;  // -2..2 ulps
    for (int i = 0; i < std::abs(k); ++i) x = std::nextafter(x, k > 0 ? 2.0 : -2.0);
    return x;
  };
  int inside = 0, outside = 0;
  auto run = [&](const MeshStore& store, const CollarPiece& piece, const std::vector<Q2>& poly) {
    const FaceTriangulation& ft = store.face_meshes().mesh(piece.face);
    std::vector<Index> verts{piece.base_a};
    if (piece.base_b != kNoIndex) verts.push_back(piece.base_b);
    verts.insert(verts.end(), piece.chain.begin(), piece.chain.end());
    for (int trial = 0; trial < 4000; ++trial) {
      Vec3 p;
      const int mode = trial % 4;
      const Vec3 a = store.point(verts[rng() % verts.size()]);
      const Vec3 b = store.point(verts[rng() % verts.size()]);
      if (mode == 0) p = a;                                    // a vertex
      else if (mode == 1) p = a + unit(rng) * (b - a);         // on or near a side or diagonal
      else if (mode == 2) p = Vec3(nudge(a.x()), nudge(a.y()), 0);  // ulps off a vertex
      else p = Vec3(unit(rng) * 0.8, unit(rng) * 0.3, 0);      // anywhere around
      const Vec2 q = ft.to_local(p);
      const bool want = exact_strictly_inside(poly, {mpq_class(q.x()), mpq_class(q.y())});
      CAPTURE(p.transpose());
      CHECK(in_piece_region(store, piece, p) == want);
      (want ? inside : outside) += 1;
    }
  };
  for (Index s : {t.s1, t.s2}) {
    const CollarPiece& piece = t.store.collar().piece(s);
    run(t.store, piece, piece_polygon(t, piece));
  }
  const CollarPiece& sp = fx.store.collar().piece(sec);
  const FaceTriangulation& fft = fx.store.face_meshes().mesh(fx.face);
  std::vector<Q2> spoly;
  for (Index v : std::vector<Index>{sp.base_a, sp.chain[0], sp.chain[1], sp.chain[2]}) {
    const Vec2 q = fft.to_local(fx.store.point(v));
    spoly.push_back({mpq_class(q.x()), mpq_class(q.y())});
  }
  run(fx.store, sp, spoly);
  CHECK(inside > 500);
  CHECK(outside > 500);
}
