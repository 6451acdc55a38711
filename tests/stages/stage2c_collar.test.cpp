// Step 2c: Lemma 7 after the collar, the halving bound |s| < fs_1(s), collar points inside
// their faces, the where-needed placement against hand-computed angles, thread
// independence, and the policy none.
#include "sharpmesh/stages/stage2c_collar.hpp"

#include "sharpmesh/modules/collar_check.hpp"
#include "stage_test_util.hpp"
#include "tools/gen/generators.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

using namespace sharpmesh;
using namespace sharpmesh::test;

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

// Inputs that reach 2b in about a second each (Release): a sharp dihedral angle
// (pyramid), a non-convex face with a hole (reflex wedges), a T-junction (an interior
// segment of the top face: collars on both of its sides), a twisted prism with
// non-convex sides (schonhardt) and TetGen's example.
std::vector<std::string> inputs_2c_generated() { return {"pyramid", "lshape_hole", "tjunction"}; }
std::vector<std::string> inputs_2c_real() { return {"real/schonhardt.off", "real/example.poly"}; }

CollarOptions collar_options(CollarPolicy policy, bool rebuild = true) {
  CollarOptions c;
  c.policy = policy;
  c.rebuild = rebuild;
  return c;
}

// The default pipeline up to 2b, then Step 2c with `collar`.
Pipeline run_2c(const Plc& plc, const CollarOptions& collar, int parts = 4, int threads = 0,
                bool check_invariants = true) {
  MeshOptions o = quiet_options(parts);
  o.collar = collar;
  o.pipeline.threads = threads;
  o.pipeline.check_invariants = check_invariants;
  Pipeline p = make_default_pipeline(plc, o, "2b");
  p.add(make_stage2c(collar));
  p.run();
  return p;
}

std::string policy_name(CollarPolicy p) {
  return p == CollarPolicy::everywhere     ? "everywhere"
         : p == CollarPolicy::where_needed ? "where_needed"
                                           : "none";
}

std::size_t store_collar_points(const MeshStore& store) {
  std::size_t n = 0;
  for (Index v = 0; v < store.num_vertices(); ++v) n += store.vertex(v).kind == VertexKind::collar;
  return n;
}

// A face or volume point of Step 2b (kept when rebuild is false).
bool is_2b_point(const MeshStore& store, Index v) {
  const VertexRecord& r = store.vertex(v);
  return v != kNoIndex && r.kind == VertexKind::steiner &&
         (r.owner.dim == FeatureDim::face || r.owner.dim == FeatureDim::volume);
}

// Properties every 2c result must have, whatever the policy. With the 2b mesh kept
// (rebuild false), 2b's face points may lie in collar disks and balls (2b keeps its points
// only |s| away from segment endpoints, and a collar segment's disk reaches beyond that):
// those are the collar segments Step 3 splits first; every other violation is an error.
void check_collar_result(const MeshStore& store, bool rebuild = true) {
  CollarCheckOptions all;
  all.max_violations = 0;
  std::vector<CollarViolation> lemma7 = check_lemma7(store, all), by_2b;
  if (!rebuild) {
    const auto mid = std::stable_partition(
        lemma7.begin(), lemma7.end(),
        [&](const CollarViolation& x) { return !is_2b_point(store, x.vertex); });
    by_2b.assign(mid, lemma7.end());
    lemma7.erase(mid, lemma7.end());
    MESSAGE("Lemma 7 (ii)/(iii) violations by kept 2b points: " << by_2b.size());
  }
  CHECK_MESSAGE(lemma7.empty(), to_string(lemma7));
  // Pieces tiled by their collar triangles; with the 2b mesh kept a 2b point may even lie
  // inside a piece (then it also shows in the disks and balls above).
  const std::vector<CollarViolation> pieces = check_collar_pieces(store, all);
  if (rebuild || by_2b.empty())
    CHECK_MESSAGE(pieces.empty(), to_string(pieces));
  else
    MESSAGE("pieces holding a kept 2b point: " << pieces.size());
  // Every collar point lies strictly inside its face (exact position in the face mesh).
  std::size_t outside = 0, collar_points = 0;
  for (Index v = 0; v < store.num_vertices(); ++v) {
    if (store.vertex(v).kind != VertexKind::collar) continue;
    ++collar_points;
    const FeatureRef o = store.vertex(v).owner;
    REQUIRE(o.dim == FeatureDim::face);
    if (store.face_meshes().position(o.id, store.point(v)) != FaceMeshes::FacePosition::inside)
      ++outside;
  }
  CHECK(outside == 0);
  // The store's own collar-simplex tests agree with the checker's definitions.
  std::size_t disagree = 0;
  for (const CollarSimplex& x : collar_simplices(store)) {
    if (x.dim == 2)
      disagree += store.collar().collar_triangle_piece(store, x.vertices[0], x.vertices[1],
                                                       x.vertices[2]) != x.piece;
    else
      disagree += !store.collar().is_collar_subsegment(store, x.vertices[0], x.vertices[1]);
  }
  CHECK(disagree == 0);
  CHECK(collar_points == [&] {
    std::size_t n = 0;
    for (Index f = 0; f < store.plc().num_faces(); ++f)
      n += store.face_record(f).collar_vertices.size();
    return n;
  }());
}

}  // namespace

TEST_CASE(
    "2c placement: segment angles of the pyramid, where-needed at the paper's and our thresholds") {
  const Plc plc = load_plc("pyramid");
  const std::vector<SegmentAngles> angles = segment_angles(plc);
  // The pyramid: base [0,1]^2 at z = 0, apex (0.5, 0.5, 1). Base edges: dihedral with the
  // side atan(2) = 63.43 deg, angle with a side edge acos(0.5 / sqrt(1.5)) = 65.91 deg, no
  // segment-face angle (their projection onto the side faces at an endpoint falls outside
  // them). Side edges: dihedral of two sides 180 - acos(1/5) = 101.54 deg, angle of two side
  // edges at the apex acos(1 / 1.5) = 48.19 deg, angle with the base at a base corner
  // atan(1 / (sqrt(2)/2)) = 54.74 deg.
  const double base_ff = std::atan(2.0) * kDeg, base_ss = std::acos(0.5 / std::sqrt(1.5)) * kDeg;
  const double side_ff = 180 - std::acos(0.2) * kDeg;
  const double side_ss = std::acos(1.0 / 1.5) * kDeg;  // (.5,.5,1).(-.5,.5,1) / |.|^2
  const double side_sf = std::atan(1 / (std::sqrt(2.0) / 2)) * kDeg;
  std::size_t base = 0, side = 0;
  for (Index s = 0; s < plc.num_segments(); ++s) {
    if (plc.segment(s).box) {
      CHECK(angles[s].face_face == 180);
      continue;
    }
    CAPTURE(s);
    const bool is_base =
        plc.point(plc.segment(s).a).z() == 0 && plc.point(plc.segment(s).b).z() == 0;
    if (is_base) {
      ++base;
      CHECK(angles[s].face_face == doctest::Approx(base_ff).epsilon(1e-9));
      CHECK(angles[s].segment_segment == doctest::Approx(base_ss).epsilon(1e-9));
      CHECK(angles[s].segment_face == 180);
    } else {
      ++side;
      CHECK(angles[s].face_face == doctest::Approx(side_ff).epsilon(1e-9));
      CHECK(angles[s].segment_segment == doctest::Approx(std::min(side_ss, base_ss)).epsilon(1e-9));
      CHECK(angles[s].segment_face == doctest::Approx(side_sf).epsilon(1e-9));
    }
  }
  CHECK(base == 4);
  CHECK(side == 4);
  CHECK(side_ss == doctest::Approx(48.1897).epsilon(1e-5));  // the corpus README's figure

  // Our defaults (90 / 60 / 60): only the base edges are collared (dihedral 63.43 < 90), as
  // in the paper's Section 5 ("each of the edges around the base is protected with a
  // collar"); their endpoints, and the apex, where the side edges meet at 48.19 < 60 deg (a
  // vertex collar: the angle sits at the vertex).
  CollarOptions o = collar_options(CollarPolicy::where_needed);
  CollarPlacement p = collar_placement(plc, o);
  CHECK(p.num_segments() == 4);
  CHECK(p.num_vertices() == 5);
  for (Index s = 0; s < plc.num_segments(); ++s) {
    const bool is_base = !plc.segment(s).box && plc.point(plc.segment(s).a).z() == 0 &&
                         plc.point(plc.segment(s).b).z() == 0;
    CHECK(bool(p.segments[s]) == is_base);
  }
  // Segment thresholds below 48.19 deg: the base edges and their endpoints, not the apex.
  o.segment_segment_threshold = o.segment_face_threshold = 45;
  p = collar_placement(plc, o);
  CHECK(p.num_segments() == 4);
  CHECK(p.num_vertices() == 4);
  // Dihedral threshold at or below 63.43 deg as well: nothing.
  o.face_face_threshold = 60;
  CHECK(collar_placement(plc, o).num_segments() == 0);
  // everywhere: the 8 input segments and 5 input points, never the box.
  p = collar_placement(plc, collar_options(CollarPolicy::everywhere));
  CHECK(p.num_segments() == 8);
  CHECK(p.num_vertices() == 5);
  CHECK(collar_placement(plc, collar_options(CollarPolicy::none)).num_segments() == 0);
}

TEST_CASE("2c placement on hand-made PLCs: a hinge, a sharp corner, a segment standing on a face") {
  SUBCASE("two unit squares hinged at 80 degrees: only the hinge and its endpoints") {
    for (const double dihedral : {80.0, 100.0}) {
      CAPTURE(dihedral);
      const double c = std::cos(dihedral / kDeg), s = std::sin(dihedral / kDeg);
      PlcInput in;
      in.source = "hinge";
      in.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {1, c, s}, {0, c, s}};
      in.facets.push_back({{{0, 1, 2, 3}}, {}, 0, 0});
      in.facets.push_back({{{0, 1, 4, 5}}, {}, 0, 0});
      const Plc plc = Plc::build(in, {});
      const Index hinge = plc.find_segment(0, 1);
      REQUIRE(hinge != kNoIndex);
      const std::vector<SegmentAngles> angles = segment_angles(plc);
      CHECK(angles[hinge].face_face == doctest::Approx(dihedral).epsilon(1e-9));
      CHECK(angles[hinge].segment_segment == doctest::Approx(90).epsilon(1e-9));
      // The side edges at the hinge's ends meet at the dihedral angle (both perpendicular
      // to the hinge); each rises from the other's face at that angle, counted as a
      // segment-face angle only while its projection points into that face (below 90).
      const Index side1 = plc.find_segment(0, 3), side2 = plc.find_segment(0, 5);
      CHECK(angles[side1].segment_segment ==
            doctest::Approx(std::min(90.0, dihedral)).epsilon(1e-9));
      CHECK(angles[side2].segment_face ==
            doctest::Approx(dihedral < 90 ? dihedral : 180).epsilon(1e-9));
      const CollarPlacement p = collar_placement(plc, collar_options(CollarPolicy::where_needed));
      if (dihedral < 90) {
        CHECK(p.num_segments() == 1);
        CHECK(p.segments[hinge] == 1);
        CHECK(p.num_vertices() == 2);
        CHECK(p.vertices[0] == 1);
        CHECK(p.vertices[1] == 1);
      } else {
        CHECK(p.num_segments() == 0);
        CHECK(p.num_vertices() == 0);
      }
    }
  }
  SUBCASE("a triangle with a 30 degree corner: a vertex collar at the corner only") {
    PlcInput in;
    in.source = "sharp-triangle";
    const double a = 30 / kDeg;
    in.points = {{0, 0, 0}, {1, 0, 0}, {std::cos(a), std::sin(a), 0}};
    in.facets.push_back({{{0, 1, 2}}, {}, 0, 0});
    const Plc plc = Plc::build(in, {});
    const CollarPlacement p = collar_placement(plc, collar_options(CollarPolicy::where_needed));
    CHECK(p.num_segments() == 0);  // no dihedral angle in a lone face
    CHECK(p.vertices[0] == 1);
    CHECK(p.num_vertices() == 1);  // the other corners are 75 degrees
  }
  SUBCASE("a segment rising at 35.26 degrees from a square's corner: segment-face only") {
    PlcInput in;
    in.source = "standing-segment";
    in.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 0.5}};
    in.facets.push_back({{{0, 1, 2, 3}}, {}, 0, 0});
    in.segments.push_back({0, 4, 0, 0});
    const Plc plc = Plc::build(in, {});
    const Index up = plc.find_segment(0, 4);
    const std::vector<SegmentAngles> angles = segment_angles(plc);
    CHECK(angles[up].segment_face ==
          doctest::Approx(std::atan(1 / std::sqrt(2.0)) * kDeg).epsilon(1e-9));
    CHECK(angles[up].segment_segment ==
          doctest::Approx(std::acos(1 / std::sqrt(3.0)) * kDeg).epsilon(1e-9));
    CollarOptions o = collar_options(CollarPolicy::where_needed);
    o.segment_segment_threshold = 45;  // 54.74 passes: only the segment-face rule applies
    CollarPlacement p = collar_placement(plc, o);
    CHECK(p.num_segments() == 0);  // the angle sits at vertex 0: a vertex collar
    CHECK(p.vertices[0] == 1);
    CHECK(p.num_vertices() == 1);
    o.segment_face_threshold = 30;
    p = collar_placement(plc, o);
    CHECK(p.num_vertices() == 0);
  }
}

namespace {

void check_lemma7(const std::string& name) {
  const Plc plc = load_plc(name);
  for (const CollarPolicy policy : {CollarPolicy::everywhere, CollarPolicy::where_needed}) {
    for (const int parts : {4, 2}) {
      for (const bool rebuild : {true, false}) {
        // The whole matrix on the pyramid; on the others split parts 4, and the 2b mesh
        // kept only with the collar everywhere.
        if (name != "pyramid" &&
            (parts == 2 || (!rebuild && policy != CollarPolicy::everywhere)))
          continue;
        CAPTURE(name);
        CAPTURE(policy_name(policy));
        CAPTURE(parts);
        CAPTURE(rebuild);
        const Pipeline p = run_2c(plc, collar_options(policy, rebuild), parts);
        const MeshStore& store = p.store();
        const StageReport& r = p.reports().back();
        REQUIRE(r.stage == "2c");
        REQUIRE(r.completed);
        check_collar_result(store, rebuild);
        const CollarPlacement placement = collar_placement(plc, collar_options(policy));
        CHECK(r.counter("collared segments") == placement.num_segments());
        CHECK(r.counter("collar points") ==
              r.counter("rule 1 points") + r.counter("rule 2 points") + r.counter("arc points"));
        CHECK(r.counter("strips") + r.counter("sectors") == store.collar().num_pieces());
        CHECK(r.counter("collar segments") == store.collar().num_collar_segments());
        CHECK(r.counter("vertices with unequal end lengths") == 0);
        CHECK(r.counter("sector end arcs left with a vertex in their ball") == 0);
        CHECK(r.counter("arc points mirrored across a shared segment") <=
              r.counter("arc points for empty circumballs"));
        if (placement.num_segments() > 0) CHECK(r.counter("collar points") > 0);
        CHECK(r.counter("collar points") == store_collar_points(store));
        if (policy == CollarPolicy::everywhere) {  // every input face has a segment here
          std::size_t faces = 0;
          for (Index f = 0; f < plc.num_faces(); ++f) faces += plc.face(f).box ? 0 : 1;
          CHECK(r.counter("faces with a collar") == faces);
        }
        if (parts == 4 && rebuild)  // the measured sizes of docs/collar.md
          MESSAGE(name << " " << policy_name(policy) << ": vertices after 2b "
                       << p.reports()[p.reports().size() - 2].vertices << ", after 2c "
                       << r.vertices << "; collared segments " << r.counter("collared segments")
                       << ", vertices " << r.counter("collared vertices") << "; collar points "
                       << r.counter("collar points") << " (rule 1 " << r.counter("rule 1 points")
                       << ", rule 2 " << r.counter("rule 2 points") << ", arc "
                       << r.counter("arc points") << ", of which for empty circumballs "
                       << r.counter("arc points for empty circumballs") << ", mirrored "
                       << r.counter("arc points mirrored across a shared segment")
                       << "); strips "
                       << r.counter("strips") << ", sectors " << r.counter("sectors")
                       << ", collar segments " << r.counter("collar segments")
                       << "; 2b points discarded " << r.counter("2b points discarded"));
        // Rebuild: no face or volume point of 2b is left, apart from the box's.
        std::size_t steiner_on_faces = 0;
        for (Index v = 0; v < store.num_vertices(); ++v) {
          const VertexRecord& rec = store.vertex(v);
          if ((rec.owner.dim == FeatureDim::face || rec.owner.dim == FeatureDim::volume) &&
              rec.kind == VertexKind::steiner)
            ++steiner_on_faces;
        }
        if (rebuild) CHECK(steiner_on_faces == 0);
        if (rebuild) CHECK(r.counter("2b points discarded") > 0);
        if (!rebuild) CHECK(r.counter("2b points discarded") == 0);
      }
    }
  }
}

}  // namespace

TEST_CASE("after 2c Lemma 7 holds (both policies, split parts 4 and 2, rebuild or keep)") {
  for (const std::string& name : inputs_2c_generated()) check_lemma7(name);
}

TEST_CASE("after 2c Lemma 7 holds (both policies, split parts 4 and 2, rebuild or keep) (real inputs)"
          * doctest::test_suite("needs:corpus")) {
  for (const std::string& name : inputs_2c_real()) check_lemma7(name);
}

TEST_CASE("after 2c's halving every subsegment has |s| < fs_1(s)") {
  for (const std::string name : {"pyramid", "tjunction"}) {
    for (const int parts : {4, 2}) {
      CAPTURE(name);
      CAPTURE(parts);
      const Plc plc = load_plc(name);
      const Pipeline p = run_2c(plc, collar_options(CollarPolicy::none), parts);
      const MeshStore& store = p.store();
      const std::vector<Feature> features = dim1_features(plc);
      std::size_t violations = 0, non_end = 0;
      double worst = 0;
      for (const Subsegment& s : all_subsegments(store)) {
        if (plc.segment(s.segment).box) continue;
        const double ratio = store.length(s) / fs1(store, features, s);
        worst = std::max(worst, ratio);
        violations += ratio >= 1 ? 1 : 0;
        non_end += store.is_end(s) ? 0 : 1;
      }
      CAPTURE(worst);
      CHECK(violations == 0);
      CHECK(non_end > 0);
    }
  }
}

TEST_CASE("2c halves exactly the non-end subsegments; policy none adds no collar") {
  const Plc plc = load_plc("pyramid");
  MeshOptions o = quiet_options();
  Pipeline before = make_default_pipeline(plc, o, "2b");
  before.run();
  std::size_t non_end = 0, end = 0;
  for (const Subsegment& s : all_subsegments(before.store()))
    (before.store().is_end(s) ? end : non_end) += 1;
  for (const bool rebuild : {true, false}) {
    CAPTURE(rebuild);
    const Pipeline p = run_2c(plc, collar_options(CollarPolicy::none, rebuild));
    const MeshStore& store = p.store();
    const StageReport& r = p.reports().back();
    CHECK(r.counter("halving points on input segments") +
              r.counter("halving points on box segments") ==
          non_end);
    CHECK(all_subsegments(store).size() == end + 2 * non_end);
    CHECK(r.counter("collar points") == 0);
    CHECK(store.collar().empty());
    CHECK(store.collar().collared_segments().size() == plc.num_segments());
    CHECK(std::count(store.collar().collared_segments().begin(),
                     store.collar().collared_segments().end(), 1) == 0);
    for (Index v = 0; v < store.num_vertices(); ++v)
      CHECK(store.vertex(v).kind != VertexKind::collar);
    CHECK(r.inserted == non_end);
  }
}

TEST_CASE("2c's result does not depend on the thread count") {
  for (const std::string name : {"pyramid", "tjunction"}) {
    for (const CollarPolicy policy : {CollarPolicy::everywhere, CollarPolicy::where_needed}) {
      if (name != "pyramid" && policy != CollarPolicy::everywhere) continue;
      CAPTURE(name);
      CAPTURE(policy_name(policy));
      const Plc plc = load_plc(name);
      const Pipeline p1 = run_2c(plc, collar_options(policy), 4, 1, false);
      const Pipeline p2 = run_2c(plc, collar_options(policy), 4, 2, false);
      const MeshStore &s1 = p1.store(), &s2 = p2.store();
      REQUIRE(s1.num_vertices() == s2.num_vertices());
      std::size_t differ = 0;
      for (Index v = 0; v < s1.num_vertices(); ++v)
        differ += s1.point(v) != s2.point(v) || s1.vertex(v).owner != s2.vertex(v).owner ||
                  s1.vertex(v).kind != s2.vertex(v).kind;
      CHECK(differ == 0);
      REQUIRE(s1.collar().num_pieces() == s2.collar().num_pieces());
      std::size_t pieces_differ = 0;
      for (Index i = 0; i < s1.collar().num_pieces(); ++i) {
        const CollarPiece &a = s1.collar().piece(i), &b = s2.collar().piece(i);
        pieces_differ += a.kind != b.kind || a.face != b.face || a.base_a != b.base_a ||
                         a.base_b != b.base_b || a.segment != b.segment || a.radius != b.radius ||
                         a.chain != b.chain;
      }
      CHECK(pieces_differ == 0);
    }
  }
}

TEST_CASE("2c on the pyramid: the collar's shape") {
  const Plc plc = load_plc("pyramid");
  const Pipeline p = run_2c(plc, collar_options(CollarPolicy::everywhere));
  const MeshStore& store = p.store();
  const CollarRecords& collar = store.collar();
  // Every input segment lies in two faces, with the face on one side in each: per face and
  // segment one strip per non-end subsegment; per face and corner one sector (its corners
  // are convex, below 90 degrees: no arc point needed beyond the two rule-2 points).
  std::size_t expected_strips = 0;
  std::vector<Subsegment> subs;
  for (Index s = 0; s < plc.num_segments(); ++s) {
    if (plc.segment(s).box) continue;
    store.subsegments(s, subs);
    expected_strips += 2 * (subs.size() - 2);
  }
  std::size_t strips = 0, sectors = 0;
  for (const CollarPiece& piece : collar.pieces()) {
    if (piece.kind == CollarPieceKind::strip) {
      ++strips;
      CHECK(piece.chain.size() == 2);
      continue;
    }
    ++sectors;
    // The sector's chain: q1, rule-2 point, (arc points), rule-2 point, q1'; all on the
    // circle of the common end length about the input point.
    REQUIRE(piece.chain.size() >= 4);
    const Vec3 c = store.point(piece.base_a);
    for (Index v : piece.chain)
      CHECK((store.point(v) - c).norm() == doctest::Approx(piece.radius).epsilon(1e-9));
    CHECK(store.vertex(piece.chain.front()).owner.dim == FeatureDim::segment);
    CHECK(store.vertex(piece.chain.back()).owner.dim == FeatureDim::segment);
    for (std::size_t i = 1; i + 1 < piece.chain.size(); ++i)
      CHECK(store.vertex(piece.chain[i]).kind == VertexKind::collar);
    // No arc between consecutive chain points reaches 90 degrees.
    for (std::size_t i = 0; i + 1 < piece.chain.size(); ++i) {
      const Vec3 x = store.point(piece.chain[i]) - c, y = store.point(piece.chain[i + 1]) - c;
      CHECK(std::atan2(x.cross(y).norm(), x.dot(y)) * kDeg < 90);
    }
  }
  CHECK(strips == expected_strips);
  CHECK(sectors == 4 * 3 + 4);  // 4 triangles x 3 corners + the base's 4 corners
  CHECK(p.reports().back().counter("sectors") == sectors);
}

TEST_CASE("2c refuses segments without a non-end subsegment, naming the segment") {
  // Step 0 then 2c directly: every segment is one subsegment, both of whose ends are input
  // points.
  const Plc plc = load_plc("pyramid");
  MeshOptions o = quiet_options();
  Pipeline p = make_default_pipeline(plc, o, "0");
  p.add(make_stage2c(collar_options(CollarPolicy::everywhere)));
  CHECK_THROWS_WITH_AS(
      p.run(), doctest::Contains("has 1 subsegments; the collar needs a non-end subsegment"),
      MeshingError);
}

TEST_CASE("2c on a hand-made face with a lone interior segment and an isolated point") {
  // The unit square with an interior segment whose ends are both inside the face (a
  // 360-degree wedge at each end) and an isolated point of the face where a standalone
  // segment rises (a full circle around it in the square).
  PlcInput in;
  in.source = "square-with-inside-features";
  in.points = {{0, 0, 0},     {1, 0, 0},     {1, 1, 0},      {0, 1, 0},
               {0.3, 0.6, 0}, {0.7, 0.6, 0}, {0.5, 0.25, 0}, {0.5, 0.25, 0.5}};
  in.facets.push_back({{{0, 1, 2, 3}, {4, 5}, {6}}, {}, 0, 0});
  in.segments.push_back({6, 7, 0, 0});
  const Plc plc = Plc::build(in, {});
  Index square = kNoIndex;
  for (Index f = 0; f < plc.num_faces(); ++f)
    if (!plc.face(f).box) square = f;
  REQUIRE(plc.face(square).interior_segments.size() == 1);
  REQUIRE(plc.face(square).isolated_points.size() == 1);
  for (const bool rebuild : {true, false}) {
    CAPTURE(rebuild);
    const Pipeline p = run_2c(plc, collar_options(CollarPolicy::everywhere, rebuild));
    const MeshStore& store = p.store();
    check_collar_result(store, rebuild);
    std::size_t closed = 0, strips_on_interior = 0;
    for (const CollarPiece& piece : store.collar().pieces()) {
      if (piece.face != square) continue;
      if (piece.kind == CollarPieceKind::sector && piece.chain.front() == piece.chain.back()) {
        ++closed;
        // Around the isolated point: collar points only; at an end of the lone segment: q1
        // on the segment at both ends of the chain.
        const bool isolated = store.vertex(piece.base_a).owner.id == 6;
        CHECK(store.vertex(piece.chain.front()).kind ==
              (isolated ? VertexKind::collar : VertexKind::steiner));
        CHECK(piece.chain.size() >= (isolated ? 6u : 5u));
      }
      if (piece.kind == CollarPieceKind::strip &&
          piece.segment == plc.face(square).interior_segments[0])
        ++strips_on_interior;
    }
    CHECK(closed == 3);
    // Both sides of the interior segment.
    std::vector<Subsegment> subs;
    store.subsegments(plc.face(square).interior_segments[0], subs);
    CHECK(strips_on_interior == 2 * (subs.size() - 2));
  }
  // where_needed: every angle here is 90 degrees or more, so no collar at all.
  const Pipeline none = run_2c(plc, collar_options(CollarPolicy::where_needed));
  CHECK(none.store().collar().empty());
  CHECK(none.reports().back().counter("collar points") == 0);
}

namespace {

// Every sector whose bounding segment is collared keeps (q1, p(q1)) as one chain edge: no
// circle point between q1 and the rule-2 point, which is the end of a strip of that face
// (the circle there bulges past the chord into the strip).
std::size_t sector_ends_split(const MeshStore& store) {
  const CollarRecords& collar = store.collar();
  std::size_t bad = 0;
  for (const CollarPiece& sector : collar.pieces()) {
    if (sector.kind != CollarPieceKind::sector || sector.chain.front() == sector.chain.back())
      continue;
    for (const bool first : {true, false}) {
      const Index q1 = first ? sector.chain.front() : sector.chain.back();
      const Index next = first ? sector.chain[1] : sector.chain[sector.chain.size() - 2];
      const Index s = store.vertex(q1).owner.id;
      REQUIRE(store.vertex(q1).owner.dim == FeatureDim::segment);
      if (!collar.segment_collared(s)) continue;
      bool strip_end = false;
      for (const CollarPiece& strip : collar.pieces())
        strip_end |= strip.kind == CollarPieceKind::strip && strip.face == sector.face &&
                     strip.segment == s &&
                     ((strip.base_a == q1 && strip.chain.front() == next) ||
                      (strip.base_b == q1 && strip.chain.back() == next));
      bad += strip_end ? 0 : 1;
    }
  }
  return bad;
}

// A square bottom face with an interior segment A from (0.3, 0.2, 0) to (0.3, 0.8, 0) and a
// 0.5 x 0.6 flap hinged on A, rising at `dihedral` degrees (cube_slit2deg without the cube).
Plc hinge_plc(double dihedral) {
  const double c = 0.5 * std::cos(dihedral / kDeg), s = 0.5 * std::sin(dihedral / kDeg);
  PlcInput in;
  in.source = "hinge";
  in.points = {{0, 0, 0},     {1, 0, 0},     {1, 1, 0},           {0, 1, 0},
               {0.3, 0.2, 0}, {0.3, 0.8, 0}, {0.3 + c, 0.8, s}, {0.3 + c, 0.2, s}};
  in.facets.push_back({{{0, 1, 2, 3}, {4, 5}}, {}, 0, 0});
  in.facets.push_back({{{4, 5, 6, 7}}, {}, 0, 0});
  return Plc::build(in, {});
}

}  // namespace

TEST_CASE("2c at a hinge of a few degrees: Lemma 7 with arcs mirrored across the shared segment") {
  // cube_slit2deg: the 0.6 x 0.5 slit face meets the bottom at 2 degrees along segment A.
  // Before the mirror rule the halving for Lemma 7 (iii) split the slit sector's arc between
  // q1 (on the slit's side 1-4) and p(q1) into 4 (140 arc points in all): the points fell
  // inside the strip next to it (no collar triangle left there) and the strip's collar
  // segment met the chord back to them at 76.03 degrees (Lemma 7 (i) and (ii) failed at the
  // slit's two corners on A, collar everywhere). Step 2c sees 2b only through the segment
  // vertices (the rebuild drops 2b's face points), and on this input 2b with the
  // disjoint-witness rule leaves the same subsegments (2882) and gives the same Step 2c
  // result as the paper's rule, in 0.3 s instead of 5 s.
  struct Case {
    std::string name;
    Plc plc;
  };
  std::vector<Case> cases;
  cases.push_back({"cube_slit2deg", load_plc("cube_slit2deg")});
  for (const double d : {2.0, 10.0, 45.0})
    cases.push_back({"hinge " + std::to_string(d), hinge_plc(d)});
  for (const Case& c : cases) {
    for (const CollarPolicy policy : {CollarPolicy::everywhere, CollarPolicy::where_needed}) {
      CAPTURE(c.name);
      CAPTURE(policy_name(policy));
      MeshOptions o = quiet_options(4);
      o.collar = collar_options(policy);
      o.face_witnesses_disjoint = true;
      o.pipeline.threads = 2;
      Pipeline p = make_default_pipeline(c.plc, o, "2b");
      p.add(make_stage2c(o.collar));
      p.run();
      const MeshStore& store = p.store();
      const StageReport& r = p.reports().back();
      REQUIRE(r.completed);
      check_collar_result(store);
      CHECK(sector_ends_split(store) == 0);
      CHECK(r.counter("sector end arcs left with a vertex in their ball") == 0);
      // Collar simplices in the 3D mesh: every subsegment, and every sector triangle (q0 is
      // the centre of the chain's circle: no cocircular tie; a uniform strip's four corners
      // are cocircular, so its diagonal may differ between the face mesh and the 3D mesh,
      // see docs/collar.md "Cospherical collars").
      std::size_t missing_sub = 0, missing_sector = 0, sector_tris = 0, missing_strip = 0;
      for (const CollarSimplex& x : collar_simplices(store)) {
        std::array<Index, 3> v = x.vertices;
        if (x.dim == 1) {
          missing_sub += store.delaunay().find_edge(std::max(v[0], v[1]), std::min(v[0], v[1])) ==
                         Delaunay3::kNoTet;
          continue;
        }
        std::sort(v.begin(), v.end());
        const bool missing = store.delaunay().find_facet(v[2], v[1], v[0]) == Delaunay3::kNoTet;
        if (store.collar().piece(x.piece).kind == CollarPieceKind::sector) {
          ++sector_tris;
          missing_sector += missing;
        } else {
          missing_strip += missing;
        }
      }
      MESSAGE("collar simplices not in the 3D mesh: subsegments " << missing_sub
              << ", sector triangles " << missing_sector << " of " << sector_tris
              << ", strip triangles " << missing_strip);
      CHECK(missing_sub == 0);
      CHECK(missing_sector == 0);
      CHECK(sector_tris > 0);
      MESSAGE(c.name << " " << policy_name(policy) << ": collar points "
                     << r.counter("collar points") << " (rule 1 " << r.counter("rule 1 points")
                     << ", rule 2 " << r.counter("rule 2 points") << ", arc "
                     << r.counter("arc points") << ", for empty circumballs "
                     << r.counter("arc points for empty circumballs") << ", mirrored "
                     << r.counter("arc points mirrored across a shared segment") << ", rounds "
                     << r.counter("arc refinement rounds") << ")");
      if (c.name == "cube_slit2deg") {
        // The sectors at the hinge's ends need the halving, and it is done by mirrors only.
        CHECK(r.counter("arc points mirrored across a shared segment") > 0);
        CHECK(r.counter("arc points mirrored across a shared segment") ==
              r.counter("arc points for empty circumballs"));
        // The mirrors do not depend on the thread count (the splits are planned per face in
        // parallel).
        o.pipeline.threads = 1;
        Pipeline one = make_default_pipeline(c.plc, o, "2b");
        one.add(make_stage2c(o.collar));
        one.run();
        REQUIRE(one.store().num_vertices() == store.num_vertices());
        std::size_t differ = 0;
        for (Index v = 0; v < store.num_vertices(); ++v)
          differ += one.store().point(v) != store.point(v);
        CHECK(differ == 0);
        REQUIRE(one.store().collar().num_pieces() == store.collar().num_pieces());
        for (Index i = 0; i < store.collar().num_pieces(); ++i)
          differ += one.store().collar().piece(i).chain != store.collar().piece(i).chain;
        CHECK(differ == 0);
      }
    }
  }
}

namespace {

// Over every two strips of different faces on the same subsegment: how many make a
// degenerate tet of their four collar points -- coplanar (|volume| / longest edge^3 below
// 1e-12) and cocircular (the fourth point within 1e-9 relative of the circle through the
// other three), which the 3D mesh can only turn into a tet of rounding volume.
std::size_t cocircular_strip_pairs(const MeshStore& store) {
  const auto& pieces = store.collar().pieces();
  std::size_t n = 0;
  for (std::size_t i = 0; i < pieces.size(); ++i)
    for (std::size_t j = i + 1; j < pieces.size(); ++j) {
      const CollarPiece& a = pieces[i];
      const CollarPiece& b = pieces[j];
      if (a.kind != CollarPieceKind::strip || b.kind != CollarPieceKind::strip ||
          a.face == b.face || a.base_a != b.base_a || a.base_b != b.base_b)
        continue;
      const Vec3 p[4] = {store.point(a.chain.front()), store.point(a.chain.back()),
                         store.point(b.chain.front()), store.point(b.chain.back())};
      double longest = 0;
      for (int u = 0; u < 4; ++u)
        for (int w = u + 1; w < 4; ++w) longest = std::max(longest, (p[u] - p[w]).norm());
      const double vol = std::abs((p[1] - p[0]).dot((p[2] - p[0]).cross(p[3] - p[0]))) / 6;
      if (vol > 1e-12 * longest * longest * longest) continue;
      // Circumcircle of p0, p1, p2 (in their plane).
      const Vec3 u = p[1] - p[0], w = p[2] - p[0], nrm = u.cross(w);
      const Vec3 c = p[0] + (u.squaredNorm() * w.cross(nrm) + w.squaredNorm() * nrm.cross(u)) /
                                (2 * nrm.squaredNorm());
      const double r = (p[0] - c).norm();
      if (std::abs((p[3] - c).norm() - r) < 1e-9 * r) ++n;
    }
  return n;
}

}  // namespace

TEST_CASE("2c's height jitter: no coplanar collar quadruple across a wedge, and Lemma 7 holds") {
  // Strips of two faces on one subsegment, at the same heights, make isosceles trapezoids
  // (coplanar and cocircular): flat tets near the collar. The jitter tilts them apart by
  // an amount that shrinks with the wedge (Lemma 7's margins do).
  struct Case {
    std::string name;
    Plc plc;
    CollarPolicy policy;
  };
  std::vector<Case> cases;
  cases.push_back({"pyramid", load_plc("pyramid"), CollarPolicy::everywhere});
  cases.push_back({"cube", load_plc("cube"), CollarPolicy::everywhere});
  cases.push_back({"needle 15", Plc::build(gen::needle(15)), CollarPolicy::where_needed});
  cases.push_back({"needle 1", Plc::build(gen::needle(1)), CollarPolicy::where_needed});
  for (const Case& c : cases) {
    CAPTURE(c.name);
    CollarOptions flat = collar_options(c.policy);
    flat.height_jitter = 0;
    const Pipeline p0 = run_2c(c.plc, flat, 2);
    const Pipeline p1 = run_2c(c.plc, collar_options(c.policy), 2);
    const std::size_t before = cocircular_strip_pairs(p0.store());
    const std::size_t after = cocircular_strip_pairs(p1.store());
    MESSAGE(c.name << ": " << before << " cocircular strip pairs without the jitter, " << after
                   << " with it");
    CHECK(before > 0);
    CHECK(after == 0);
    const auto v = check_lemma7(p1.store());
    CAPTURE(to_string(v));
    CHECK(v.empty());
  }
}
