// Step 3: quality refinement away from the collar. Without a collar (pipelines 0..2b + 3)
// Step 3 is Ruppert/Shewchuk refinement: it must terminate on inputs without small angles
// with every tetrahedron within kappa and a conforming mesh, and on a sharp input it either
// terminates or stops at the vertex limit with VertexLimitError.
#include "sharpmesh/stages/stage3_quality.hpp"
#include "sharpmesh/modules/collar_check.hpp"
#include "sharpmesh/stages/stage2c_collar.hpp"

#include <chrono>

#include "sharpmesh/kernels/constructions.hpp"
#include "sharpmesh/modules/mesh_export.hpp"
#include "sharpmesh/modules/quality_report.hpp"
#include "stage_test_util.hpp"
#include "tools/gen/generators.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

using namespace sharpmesh;
using namespace sharpmesh::test;

namespace {

MeshOptions step3_options(double kappa, int split_parts = 4) {
  MeshOptions o = quiet_options(split_parts);
  o.quality.kappa = kappa;
  o.pipeline.check_invariants = false;  // checked once at the end by the tests
  return o;
}

// Steps 0..2b of the default pipeline, then Step 3 (no collar).
Pipeline run_no_collar(const Plc& plc, const MeshOptions& o) {
  Pipeline p = make_default_pipeline(plc, o, "2b");
  p.add(make_stage3(o.quality));
  p.run();
  return p;
}

// The conformity the issue asks for, read off the 3D mesh: every subsegment is an edge;
// every face is a union of triangles of the 3D mesh (per face, the 3D triangles on it cover
// the area of its face mesh); a face-mesh triangle that is not a 3D face is a cocircular
// tie (four cocircular points of the face, the 3D mesh took the other diagonal): no vertex
// lies inside its circumball by more than rounding.
struct Conformity {
  std::size_t subsegments = 0, missing_edges = 0;
  std::size_t face_triangles = 0, ties = 0, missing_faces = 0;  // missing: not a tie
  // min over faces of (area of the 3D triangles on it - its area) / its area
  double area_excess = 0;
  std::size_t flat_in_face = 0;  // tetrahedra whose four vertices lie on one input face
};
Conformity conformity(const MeshStore& store) {
  Conformity c;
  std::vector<Index> nb;
  for (const Subsegment& s : all_subsegments(store)) {
    ++c.subsegments;
    store.neighbors(s.a, nb);
    if (!std::binary_search(nb.begin(), nb.end(), s.b)) ++c.missing_edges;
  }
  auto area = [&](const std::array<Index, 3>& t) {
    return 0.5 * (store.point(t[1]) - store.point(t[0])).cross(store.point(t[2]) - store.point(t[0])).norm();
  };
  const FaceMeshes& fm = store.face_meshes();
  std::vector<double> face_area(fm.size(), 0), mesh_area(fm.size(), 0);
  for (Index f = 0; f < fm.size(); ++f) {
    const FaceTriangulation& ft = fm.mesh(f);
    ft.for_each_inside_triangle([&](FaceTriangulation::TriangleId id) {
      ++c.face_triangles;
      const auto t = fm.corners({f, ft.handle(id)});
      face_area[f] += area(t);
      if (QualityFaceLevel::is_mesh_face(store, t)) return;
      const Vec3 o = circumcenter(store.point(t[0]), store.point(t[1]), store.point(t[2]));
      const double r = circumradius(store.point(t[0]), store.point(t[1]), store.point(t[2]));
      bool inside = false;
      for (Index k : t) {
        store.neighbors(k, nb);
        for (Index q : nb)
          if ((store.point(q) - o).norm() < r * (1 - 1e-9) && q != t[0] && q != t[1] && q != t[2]) inside = true;
      }
      ++(inside ? c.missing_faces : c.ties);
    });
  }
  for (const MeshTriangleOnFace& t : mesh_face_triangles(store)) mesh_area[t.face] += area(t.v);
  const Delaunay3& d = store.delaunay();
  std::vector<Index> faces;
  d.for_each_finite_tet([&](Delaunay3::TetId t) {
    fm.faces_of_vertex(store, d.tet_vertex(t, 0), faces);
    for (Index f : faces)
      if (fm.on_face(store, d.tet_vertex(t, 1), f) && fm.on_face(store, d.tet_vertex(t, 2), f) &&
          fm.on_face(store, d.tet_vertex(t, 3), f)) {
        ++c.flat_in_face;
        break;
      }
  });
  for (Index f = 0; f < fm.size(); ++f)
    c.area_excess = std::min(c.area_excess, (mesh_area[f] - face_area[f]) / face_area[f]);
  return c;
}

void check_conforms(const MeshStore& store) {
  const Conformity c = conformity(store);
  CAPTURE(c.ties);
  CHECK(c.subsegments > 0);
  CHECK(c.missing_edges == 0);
  CHECK(c.face_triangles > 0);
  CHECK(c.missing_faces == 0);
  CHECK(c.ties == 0);
  CHECK(c.flat_in_face == 0);
  // At least covered (nearly flat tetrahedra of four "coplanar" face points -- coplanar
  // before rounding -- add triangles of their own on the face).
  CHECK(c.area_excess > -1e-9);
}

// Over sorted vertex quadruples, as Step 3 and quality_report measure (for a nearly flat
// tetrahedron the rounded ratio depends on the vertex order).
double worst_ratio(const MeshStore& store) { return quality_report(store, 2.0).worst_ratio; }

// Inputs whose angles are all >= 90 degrees (faces) and segments meet at right angles.
std::vector<std::string> non_sharp_inputs() {
  return {"cube", "nested_cubes"};
}

}  // namespace

TEST_CASE("Step 3 is the chain [collar segments, subsegments, face triangles, tetrahedra]") {
  const auto stage = make_stage3({});
  CHECK(stage->name() == "3");
  const auto* rs = dynamic_cast<const RefinementStage*>(stage.get());
  REQUIRE(rs != nullptr);
  REQUIRE(rs->levels().size() == 4);
  CHECK(rs->levels()[0]->name() == "collar segments");
  CHECK(rs->levels()[1]->name() == "subsegments");
  CHECK(rs->levels()[2]->name() == "face triangles");
  CHECK(rs->levels()[3]->name() == "tetrahedra");
}

TEST_CASE("make_stage3 refuses kappa below 2, NaN and infinity") {
  for (double k : {1.9, 0.0, -1.0, std::nan(""), HUGE_VAL}) {
    QualityOptions o;
    o.kappa = k;
    CHECK_THROWS_AS(make_stage3(o), InputError);
  }
  QualityOptions o;
  o.kappa = 2;
  CHECK_NOTHROW(make_stage3(o));
}

TEST_CASE("without a collar Step 3 terminates on non-sharp inputs: quality within kappa, "
          "conforming mesh") {
  for (const std::string& name : non_sharp_inputs()) {
    for (double kappa : {2.0, 4.0}) {
      CAPTURE(name);
      CAPTURE(kappa);
      const Pipeline p = run_no_collar(load_plc(name), step3_options(kappa));
      const MeshStore& store = p.store();
      CHECK_NOTHROW(store.check_invariants());
      CHECK(worst_ratio(store) <= kappa);
      check_conforms(store);
      // Nothing left for any level.
      CHECK(UnprotectedSubsegmentLevel::encroached(store, all_subsegments(store).front()) == false);
      std::size_t encroached_subsegments = 0, encroached_faces = 0;
      for (const Subsegment& s : all_subsegments(store))
        if (UnprotectedSubsegmentLevel::encroached(store, s)) ++encroached_subsegments;
      const FaceMeshes& fm = store.face_meshes();
      for (Index f = 0; f < fm.size(); ++f)
        fm.mesh(f).for_each_inside_triangle([&](FaceTriangulation::TriangleId id) {
          if (QualityFaceLevel::encroached(store, {f, fm.mesh(f).handle(id)})) ++encroached_faces;
        });
      CHECK(encroached_subsegments == 0);
      CHECK(encroached_faces == 0);
      const QualityReport q = quality_report(store, kappa);
      CHECK(q.bad == 0);
      CHECK(q.near_collar == 0);
      CHECK(q.theorem4_holds());
      const StageReport& r = p.reports().back();
      CHECK(r.stage == "3");
      CHECK(r.completed);
      CHECK(r.inserted > 0);
      CHECK(r.counter("face circumcenters outside, unresolved") == 0);
      CHECK(r.counter("tet circumcenters outside the box") == 0);
      CHECK(r.counter("tet circumcenters at unresolved face triangles") == 0);
    }
  }
}

TEST_CASE("Step 3's vertex count decreases with kappa 2, 4, 8") {
  const Plc plc = load_plc("cube");
  std::vector<std::size_t> counts;
  for (double kappa : {2.0, 4.0, 8.0}) {
    const Pipeline p = run_no_collar(plc, step3_options(kappa));
    counts.push_back(p.store().num_vertices());
    CHECK(worst_ratio(p.store()) <= kappa);
  }
  MESSAGE("cube vertices after Step 3 at kappa 2, 4, 8: " << counts[0] << ", " << counts[1]
                                                          << ", " << counts[2]);
  CHECK(counts[0] > counts[1]);
  CHECK(counts[1] >= counts[2]);
}

TEST_CASE("Step 3's result does not depend on the thread count") {
  const Plc plc = load_plc("nested_cubes");
  MeshOptions o1 = step3_options(2.0), o2 = step3_options(2.0);
  o1.pipeline.threads = 1;
  o2.pipeline.threads = 2;
  const Pipeline p1 = run_no_collar(plc, o1);
  const Pipeline p2 = run_no_collar(plc, o2);
  const MeshStore& s1 = p1.store();
  const MeshStore& s2 = p2.store();
  REQUIRE(s1.num_vertices() == s2.num_vertices());
  std::size_t different = 0;
  for (Index v = 0; v < s1.num_vertices(); ++v)
    if (s1.point(v) != s2.point(v) || s1.vertex(v).owner.dim != s2.vertex(v).owner.dim) ++different;
  CHECK(different == 0);
  CHECK(s1.delaunay().num_finite_tets() == s2.delaunay().num_finite_tets());
}

TEST_CASE("without a collar a sharp input terminates or stops at the vertex limit with "
          "VertexLimitError") {
  // The pyramid's base dihedral angles are below 90 degrees: plain Ruppert refinement is not
  // known to terminate there. Either outcome is allowed; a crash, a hang or another error
  // is not.
  const Plc plc = load_plc("pyramid");
  const std::size_t after_2b = cached_run("pyramid", "2b").store().num_vertices();
  MeshOptions o = step3_options(2.0);
  o.pipeline.max_vertices = after_2b + 20000;
  Pipeline q = make_default_pipeline(plc, o, "2b");
  q.add(make_stage3(o.quality));
  bool limit = false;
  try {
    q.run();
  } catch (const VertexLimitError& e) {
    limit = true;
    CHECK(e.stage() == "3");
    CHECK(e.limit() == after_2b + 20000);
  }
  const MeshStore& store = q.store();
  CHECK_NOTHROW(store.check_invariants());
  MESSAGE("pyramid without a collar: " << std::string(limit ? "vertex limit reached" : "terminated") << " at "
                                       << store.num_vertices() << " vertices");
  if (!limit) {
    const QualityReport r = quality_report(store, 2.0);
    CHECK(r.bad == 0);
  } else {
    CHECK(store.num_vertices() <= after_2b + 20000);
    CHECK_FALSE(q.reports().back().completed);
  }
}

// --- With the collar (Step 2c) ----------------------------------------------------------

namespace {

// Steps 0..2b, 2c and 3.
Pipeline run_with_collar(const Plc& plc, const MeshOptions& o) {
  Pipeline p = make_default_pipeline(plc, o, "2b");
  p.add(make_stage2c(o.collar));
  p.add(make_stage3(o.quality));
  p.run();
  return p;
}

}  // namespace

// Lemma 8 by modules/collar_check.hpp: (i) and (ii) with the protecting disks as it checks
// them; (iii) over its list of collar simplices with the same relative slack for the
// subsegments as for the triangles. (check_lemma8 tests subsegment balls exactly; a collar
// split point of a uniform strip -- the midpoint of a collar segment at height |s|/2 over
// a subsegment of length |s| -- lies exactly on the subsegment's diametral sphere, and the
// exact test on its rounded coordinates puts it inside about half the time.)
std::vector<CollarViolation> lemma8_violations(const MeshStore& store) {
  std::vector<CollarViolation> out = check_collar_angles(store);
  for (auto& v : check_collar_disks(store, true)) out.push_back(std::move(v));
  constexpr double kSlack = 1e-9;
  for (const CollarSimplex& s : collar_simplices(store)) {
    const double r = s.radius * (1 - kSlack);
    for (Index q = 0; q < store.num_vertices(); ++q) {
      if (std::find(s.vertices.begin(), s.vertices.begin() + s.dim + 1, q) != s.vertices.begin() + s.dim + 1)
        continue;
      if ((store.point(q) - s.center).squaredNorm() < r * r) {
        CollarViolation v;
        v.what = "(iii) vertex " + std::to_string(q) + " inside the circumball of a collar simplex of dim " +
                 std::to_string(s.dim) + " at " +
                 std::to_string((store.point(q) - s.center).norm() / s.radius) + " of its radius";
        out.push_back(std::move(v));
      }
    }
  }
  return out;
}

struct CollarCase {
  std::string input;
  CollarPolicy policy;
  int split_parts;
};

// Inputs that run in seconds. The pyramid's base edges and apex edges are all collared by
// the where-needed policy (it equals `everywhere` there); the cube has no small angle, so
// only `everywhere` puts a collar on it.
std::vector<CollarCase> theorem4_cases() {
  return {{"pyramid", CollarPolicy::where_needed, 4},
          {"pyramid", CollarPolicy::where_needed, 2},
          {"cube", CollarPolicy::everywhere, 4},
          {"cube", CollarPolicy::everywhere, 2}};
}

const char* policy_name(CollarPolicy p) {
  return p == CollarPolicy::everywhere ? "everywhere" : p == CollarPolicy::where_needed ? "where-needed" : "none";
}

TEST_CASE("Theorem 4: after Step 3 every tetrahedron with ratio > kappa is near the collar") {
  for (const CollarCase& cc : theorem4_cases()) {
    for (double kappa : {2.0, 4.0, 8.0}) {
      CAPTURE(cc.input);
      CAPTURE(policy_name(cc.policy));
      CAPTURE(cc.split_parts);
      CAPTURE(kappa);
      MeshOptions o = step3_options(kappa, cc.split_parts);
      o.collar.policy = cc.policy;
      const auto t0 = std::chrono::steady_clock::now();
      const Pipeline p = run_with_collar(load_plc(cc.input), o);
      const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const MeshStore& store = p.store();
      const QualityReport q = quality_report(store, kappa);
      MESSAGE(cc.input << " " << policy_name(cc.policy) << " parts " << cc.split_parts << " kappa " << kappa
                       << ": " << store.num_vertices() << " vertices, " << sec << " s, " << q.to_json());
      CHECK(q.collar_subsegments > 0);
      CHECK(q.collar_triangles > 0);
      CHECK(q.theorem4_holds());
      CHECK(q.worst_ratio_not_near_collar <= kappa);
      CHECK_NOTHROW(store.check_invariants());
      check_conforms(store);
      const StageReport& r = p.reports().back();
      CHECK(r.completed);
      CHECK(r.counter("collared subsegment encroached") == 0);
      CHECK(r.counter("face circumcenters outside, unresolved") == 0);
      CHECK(r.counter("tet circumcenters outside the box") == 0);
      CHECK(r.counter("tets without a usable split point") == 0);
    }
  }
}

TEST_CASE("Lemma 8 holds whenever Step 3's collar queue is empty") {
  for (const CollarCase& cc : {CollarCase{"pyramid", CollarPolicy::where_needed, 4},
                               CollarCase{"cube", CollarPolicy::everywhere, 2}}) {
  CAPTURE(cc.input);
  MeshOptions o = step3_options(2.0, cc.split_parts);
  o.collar.policy = cc.policy;
  // The paper's heights on the cube: with CollarOptions::height_jitter its collar needs
  // no split at all, and the observer would have nothing to check.
  if (cc.input == "cube") o.collar.height_jitter = 0;
  Pipeline p = make_default_pipeline(load_plc(cc.input), o, "2b");
  p.add(make_stage2c(o.collar));
  auto stage = make_stage3(o.quality);
  auto* collar_level = dynamic_cast<CollarLevel*>(dynamic_cast<RefinementStage&>(*stage).levels()[0].get());
  REQUIRE(collar_level != nullptr);
  std::size_t calls = 0, checked = 0, violations = 0;
  std::string first;
  collar_level->set_queue_empty_observer([&](const MeshStore& store) {
    ++calls;
    // The brute-force checks are slow: every call early on, then every 16th.
    if (calls > 8 && calls % 16 != 0) return;
    ++checked;
    const auto v = lemma8_violations(store);
    violations += v.size();
    if (!v.empty() && first.empty()) first = to_string(v);
  });
  p.add(std::move(stage));
  p.run();
  CAPTURE(first);
  MESSAGE("collar queue emptied " << calls << " times, Lemma 8 checked " << checked << " times");
  CHECK(calls > 0);
  CHECK(violations == 0);
  const auto v = lemma8_violations(p.store());
  CAPTURE(to_string(v));
  CHECK(v.empty());
  }
}

namespace {

// Every triangle inside a face is a collar simplex (collar_triangle_piece) iff its centroid
// lies inside a collar piece of that face (in_piece_region): the collar simplices tile the
// collar region, also where the face mesh flipped the common side of two strips. Returns
// the number of wrong answers; `across` counts the collar triangles with corners of two
// pieces and no piece holding all three.
std::size_t collar_simplices_off_the_region(const MeshStore& store, std::size_t& across) {
  const CollarRecords& collar = store.collar();
  const FaceMeshes& fm = store.face_meshes();
  std::vector<std::vector<Index>> pieces_of_face(store.plc().num_faces());
  for (Index k = 0; k < collar.num_pieces(); ++k) pieces_of_face[collar.piece(k).face].push_back(k);
  std::size_t wrong = 0;
  across = 0;
  for (Index f = 0; f < fm.size(); ++f) {
    const FaceTriangulation& ft = fm.mesh(f);
    ft.for_each_inside_triangle([&](FaceTriangulation::TriangleId id) {
      const std::array<Index, 3> t = fm.corners({f, ft.handle(id)});
      const Vec3 g = (store.point(t[0]) + store.point(t[1]) + store.point(t[2])) / 3;
      bool region = false;
      for (Index k : pieces_of_face[f]) region = region || in_piece_region(store, collar.piece(k), g);
      const Index piece = collar.collar_triangle_piece(store, t[0], t[1], t[2]);
      if (region != (piece != kNoIndex)) ++wrong;
      if (piece != kNoIndex) {
        const CollarPiece& k = collar.piece(piece);
        std::size_t own = 0;
        for (Index x : t)
          own += x == k.base_a || x == k.base_b || collar.chain_position(piece, x) != kNoIndex;
        if (own < 3) ++across;
      }
    });
  }
  return wrong;
}

}  // namespace

TEST_CASE("in_collar_region: inside the collar pieces of a face only; Step 3 puts no face point there") {
  MeshOptions o = step3_options(2.0);
  o.collar.policy = CollarPolicy::where_needed;
  const Plc plc = load_plc("pyramid");
  Pipeline p = make_default_pipeline(plc, o, "2b");
  p.add(make_stage2c(o.collar));
  p.run();
  const MeshStore& store = p.store();
  const CollarRecords& collar = store.collar();
  const FaceMeshes& fm = store.face_meshes();
  REQUIRE(!collar.empty());
  // Right after Step 2c the face meshes respect the pieces: the centroid of a collar
  // triangle is in the collar region of its face, that of any other triangle is not.
  detail::Stage3Shared shared;
  std::size_t in = 0, out = 0, wrong = 0;
  for (Index f = 0; f < fm.size(); ++f) {
    const FaceTriangulation& ft = fm.mesh(f);
    ft.for_each_inside_triangle([&](FaceTriangulation::TriangleId id) {
      const std::array<Index, 3> t = fm.corners({f, ft.handle(id)});
      const Vec3 g = (store.point(t[0]) + store.point(t[1]) + store.point(t[2])) / 3;
      const Index piece = collar.collar_triangle_piece(store, t[0], t[1], t[2]);
      const bool collar_triangle = piece != kNoIndex && collar.piece(piece).face == f;
      const bool region = shared.in_collar_region(store, f, g, t[0]);
      (collar_triangle ? in : out) += 1;
      if (region != collar_triangle) ++wrong;
    });
  }
  MESSAGE(in << " collar triangles, " << out << " others");
  CHECK(in > 0);
  CHECK(out > 0);
  CHECK(wrong == 0);

  // After Step 3 no face vertex other than the collar's lies inside a piece of its face
  // (tested against every piece of the face).
  Pipeline p3 = run_with_collar(plc, o);
  const MeshStore& s3 = p3.store();
  const CollarRecords& c3 = s3.collar();
  std::vector<std::vector<Index>> pieces_of_face(s3.plc().num_faces());
  for (Index k = 0; k < c3.num_pieces(); ++k) pieces_of_face[c3.piece(k).face].push_back(k);
  std::size_t face_points = 0, inside = 0;
  for (Index v = 0; v < s3.num_vertices(); ++v) {
    const VertexRecord& x = s3.vertex(v);
    if (x.owner.dim != FeatureDim::face || x.kind == VertexKind::collar) continue;
    ++face_points;
    if (shared.set_collar_region(s3, x.owner.id, s3.point(v), pieces_of_face[x.owner.id])) ++inside;
  }
  CHECK(face_points > 0);
  CHECK(inside == 0);
  CHECK(p3.reports().back().counter("face circumcenters in the collar region") == 0);
  std::size_t across = 0;
  CHECK(collar_simplices_off_the_region(s3, across) == 0);
}

TEST_CASE("cube_slit2deg: no face point inside a strip, no collar cascade (first 60,000 vertices)") {
  // A triangle across two hinge strips (their common side flipped in the face mesh) was
  // split at a point inside the slit's strip, 0.00014 above the bottom face's strips;
  // it stayed in their collar triangles' circumballs and every collar split made more:
  // 12,000 collar points by 60,000 vertices (docs/collar.md, "Triangles across two pieces").
  MeshOptions o = step3_options(2.0);
  o.collar.policy = CollarPolicy::where_needed;
  o.face_witnesses_disjoint = true;  // 2b in 0.2 s instead of 10; Step 3 behaves the same
  o.pipeline.max_vertices = 60000;
  Pipeline p = make_default_pipeline(load_plc("cube_slit2deg"), o, "2b");
  p.add(make_stage2c(o.collar));
  p.add(make_stage3(o.quality));
  try {
    p.run();
  } catch (const VertexLimitError&) {
  }
  const MeshStore& store = p.store();
  const CollarRecords& collar = store.collar();
  REQUIRE(!collar.empty());
  std::vector<std::vector<Index>> pieces_of_face(store.plc().num_faces());
  for (Index k = 0; k < collar.num_pieces(); ++k) pieces_of_face[collar.piece(k).face].push_back(k);
  detail::Stage3Shared shared;
  std::size_t collar_points = 0, inside = 0;
  for (Index v = 0; v < store.num_vertices(); ++v) {
    const VertexRecord& x = store.vertex(v);
    if (x.kind == VertexKind::collar) ++collar_points;
    else if (x.owner.dim == FeatureDim::face &&
             shared.set_collar_region(store, x.owner.id, store.point(v), pieces_of_face[x.owner.id]))
      ++inside;
  }
  std::size_t across = 0;
  const std::size_t wrong = collar_simplices_off_the_region(store, across);
  MESSAGE(store.num_vertices() << " vertices, " << collar_points << " collar points, "
                               << across << " collar triangles across two strips");
  CHECK(store.num_vertices() == 60000);
  CHECK(inside == 0);
  CHECK(collar_points < 5000);
  CHECK(wrong == 0);
}

TEST_CASE("Step 3 with the collar does not depend on the thread count") {
  MeshOptions o1 = step3_options(2.0), o2 = step3_options(2.0);
  o1.pipeline.threads = 1;
  o2.pipeline.threads = 2;
  const Plc plc = load_plc("pyramid");
  const Pipeline p1 = run_with_collar(plc, o1);
  const Pipeline p2 = run_with_collar(plc, o2);
  const MeshStore& s1 = p1.store();
  const MeshStore& s2 = p2.store();
  REQUIRE(s1.num_vertices() == s2.num_vertices());
  std::size_t different = 0;
  for (Index v = 0; v < s1.num_vertices(); ++v)
    if (s1.point(v) != s2.point(v) || s1.vertex(v).kind != s2.vertex(v).kind) ++different;
  CHECK(different == 0);
  CHECK(s1.delaunay().num_finite_tets() == s2.delaunay().num_finite_tets());
  CHECK(s1.collar().num_collar_segments() == s2.collar().num_collar_segments());
}

TEST_CASE("skip_exterior: Step 3 refines the enclosed volume only, and all of it") {
  // nested_cubes encloses two regions; the box around it is the exterior.
  const Plc plc = load_plc("nested_cubes");
  MeshOptions all = step3_options(2);
  MeshOptions inside = all;
  inside.quality.skip_exterior = true;
  Pipeline pa = make_default_pipeline(plc, all);
  pa.run();
  Pipeline pi = make_default_pipeline(plc, inside);
  pi.run();
  const MeshStore& store = pi.store();
  CHECK(pi.reports().back().counter("exterior tets skipped") > 0);
  CHECK(store.num_vertices() < pa.store().num_vertices());
  // Every tet of the kept regions is within kappa (no collar here: every angle is 90
  // degrees); some exterior tet is not (the refinement really was skipped there).
  const Regions regions = compute_regions(store);
  REQUIRE(regions.encloses_volume());
  std::vector<char> dropped(store.delaunay().num_tet_slots(), 0);
  std::size_t bad_outside = 0;
  store.delaunay().for_each_finite_tet([&](Delaunay3::TetId t) {
    const Index r = regions.region_of_tet(t);
    REQUIRE(r != Regions::kNoRegion);
    dropped[t] = regions.regions()[r].dropped() ? 1 : 0;
    if (dropped[t] && tet_radius_edge_ratio(store, t) > 2) ++bad_outside;
  });
  CHECK(bad_outside > 0);
  const QualityReport kept = quality_report(store, 2, dropped);
  CHECK(kept.bad == 0);
  CHECK(kept.worst_ratio <= 2);
  CHECK(kept.tets < quality_report(store, 2).tets);
  CHECK(conformity(store).missing_edges == 0);
}

TEST_CASE("segments in no face leaving a face vertex at 3 degrees: Step 3 conforms with both collar policies") {
  // Three standalone segments rising at 3 degrees from a square face: from a corner, from
  // a vertex in the middle of an edge, from an isolated vertex inside the face. With the
  // `everywhere` policy their segments are collared, but no face carries a strip beside
  // them: face points of Step 3 landed in their diametral balls and subsegments went
  // missing from the 3D mesh while only their end subsegments are collar simplices.
  const Plc plc = Plc::build(gen::leaning_segments(3));
  std::vector<Index> standalone;
  for (Index s = 0; s < plc.num_segments(); ++s)
    if (!plc.segment(s).box && plc.faces_of_segment(s).empty()) standalone.push_back(s);
  REQUIRE(standalone.size() == 3);
  for (const CollarPolicy policy : {CollarPolicy::everywhere, CollarPolicy::where_needed}) {
    for (const int parts : {2, 4}) {
      CAPTURE(policy_name(policy));
      CAPTURE(parts);
      MeshOptions o = step3_options(2, parts);
      o.collar.policy = policy;
      o.pipeline.max_vertices = 100000;  // ends far below (measured: about 4,000)
      const Pipeline p = run_with_collar(plc, o);
      const MeshStore& store = p.store();
      REQUIRE(p.reports().back().completed);
      check_conforms(store);
      CHECK(quality_report(store, 2).theorem4_holds());
      CHECK_NOTHROW(store.check_invariants());
      // Only the end subsegments of the standalone segments at collared vertices are
      // collar simplices (the three at the face with both policies).
      std::vector<Subsegment> subs;
      std::size_t collar_subsegments = 0;
      auto collared_end = [&](Index v) {
        return store.is_plc_vertex(v) && store.collar().vertex_collared(store.vertex(v).owner.id);
      };
      for (const Index s : standalone) {
        store.subsegments(s, subs);
        REQUIRE(subs.size() > 2);
        for (const Subsegment& sub : subs) {
          const bool c = store.collar().is_collar_subsegment(store, sub);
          CHECK(c == (collared_end(sub.a) || collared_end(sub.b)));
          collar_subsegments += c ? 1 : 0;
        }
      }
      CHECK(collar_subsegments >= 3);
    }
  }
}
