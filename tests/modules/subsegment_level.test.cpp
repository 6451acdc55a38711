// SubsegmentLevel: the encroachment reasons (witness, End Segment Balance), the witness
// scopes, and the split with common end length, on hand-made configurations.
#include "sharpmesh/modules/subsegment_level.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace sharpmesh;

namespace {

// Three segments from the origin (along x, and at 30 and 60 degrees in the xy plane),
// plus a standalone segment far away. A large box keeps the box points away.
Plc star() {
  PlcInput in;
  in.source = "star";
  const double c30 = std::cos(3.14159265358979323846 / 6), s30 = 0.5;
  in.points = {{0, 0, 0}, {1, 0, 0}, {c30, s30, 0}, {s30, c30, 0}, {0, 0, 5}, {0, 1, 5}};
  in.segments = {{0, 1, 0, 0}, {0, 2, 0, 0}, {0, 3, 0, 0}, {4, 5, 0, 0}};
  Plc::Options o;
  o.box_margin = 5;
  return Plc::build(in, o);
}

MeshStore store_with_vertices() {
  MeshStore store(star());
  std::vector<PointRequest> batch;
  for (Index v = 0; v < store.plc().num_points(); ++v) batch.push_back(PointRequest::plc_vertex(v));
  store.insert_batch(batch);
  return store;
}

}  // namespace

TEST_CASE("an end segment split splits every end segment at its input vertex at the same distance") {
  MeshStore store = store_with_vertices();
  // Equal end segments of length 0.2 at the origin on all three star segments.
  for (Index s = 0; s < 3; ++s) store.insert_on_segment(s, 0.2);
  SubsegmentLevel level;
  const Subsegment e = store.end_subsegment(0, 0);
  const Refinement r = level.split(store, e);
  REQUIRE(r.points.size() == 3);
  CHECK(r.points[0].owner == FeatureRef{FeatureDim::segment, 0});
  CHECK(r.points[0].t == doctest::Approx(0.1));
  for (const PointRequest& p : r.points) store.insert(p);
  for (Index s = 0; s < 3; ++s) {
    CAPTURE(s);
    CHECK(store.length(store.end_subsegment(s, 0)) == doctest::Approx(0.1).epsilon(1e-12));
  }
  // Without the rule: the midpoint only.
  SubsegmentLevelOptions o;
  o.common_end_length = false;
  CHECK(SubsegmentLevel(o).split(store, store.end_subsegment(0, 0)).points.size() == 1);
}

TEST_CASE("shorter end segments at the vertex are not split again") {
  MeshStore store = store_with_vertices();
  store.insert_on_segment(0, 0.5);
  store.insert_on_segment(1, 0.1);
  store.insert_on_segment(2, 0.3);
  SubsegmentLevel level;
  // Splitting the 0.5 end segment at 0.25: only the 0.3 one is longer than 0.25.
  const Refinement r = level.split(store, store.end_subsegment(0, 0));
  REQUIRE(r.points.size() == 2);
  CHECK(r.points[1].owner == FeatureRef{FeatureDim::segment, 2});
}

TEST_CASE("encroachment: witness, End Segment Balance, and the witness scopes") {
  MeshStore store = store_with_vertices();
  // The far segment 3 is 1 long and 5 away from everything else. Before any split
  // nothing witnesses it within its length.
  SubsegmentLevel paper;
  const Subsegment whole{3, store.segment_start(3), store.segment_end(3)};
  CHECK(paper.encroachment(store, whole) == SubsegmentLevel::Reason::none);
  // Chain 4 -- 0.1 -- 0.9 -- 5: the middle subsegment (length 0.8) is non-end and
  // adjacent to end segments of length 0.1.
  const Index w1 = store.insert_on_segment(3, 0.1).vertex;
  const Index w2 = store.insert_on_segment(3, 0.9).vertex;
  const Subsegment mid{3, w1, w2};
  CHECK_FALSE(store.is_end(mid));
  // Definition 3: input vertex 4 (a Delaunay neighbour of w1 at 0.1 < 0.8) lies on no
  // feature touching mid, so it witnesses mid.
  CHECK(paper.encroachment(store, mid) == SubsegmentLevel::Reason::witness);
  // With features disjoint from the whole input segment only, vertex 4 is no witness,
  // but End Segment Balance still catches mid.
  SubsegmentLevelOptions strict;
  strict.fs1_scope = WitnessScope::input_segment;
  CHECK(SubsegmentLevel(strict).encroachment(store, mid) == SubsegmentLevel::Reason::balance);
  strict.end_segment_balance = false;
  CHECK(SubsegmentLevel(strict).encroachment(store, mid) == SubsegmentLevel::Reason::none);
  // The end segments themselves are not encroached (no witness within 0.1).
  CHECK(paper.encroachment(store, {3, store.segment_start(3), w1}) == SubsegmentLevel::Reason::none);
}

TEST_CASE("the level's queue serves longer subsegments first") {
  MeshStore store = store_with_vertices();
  for (Index s = 0; s < 3; ++s) store.insert_on_segment(s, 0.5);
  SubsegmentLevel level;
  level.initialize(store);
  CHECK(level.queue_size() > 0);
  // Pop everything that is encroached, in order, without inserting: lengths never grow.
  double last = std::numeric_limits<double>::infinity();
  std::size_t served = 0;
  while (auto r = level.next(store)) {
    const PointRequest& p = r->points[0];
    REQUIRE(p.owner.dim == FeatureDim::segment);
    // The split subsegment's length: twice the distance from its midpoint to either end.
    const Index s = p.owner.id;
    Index a = store.segment_start(s);
    while (store.parameter(s, store.next_on_segment(s, a)) < p.t) a = store.next_on_segment(s, a);
    const double len = store.length({s, a, store.next_on_segment(s, a)});
    CHECK(len <= last);
    last = len;
    ++served;
  }
  CHECK(served > 0);
}
