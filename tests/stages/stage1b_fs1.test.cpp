// Step 1b: Lemma 4 and the properties the later steps rely on, by brute force.
#include "sharpmesh/stages/stage1b_fs1.hpp"

#include "stage_test_util.hpp"
#include "sharpmesh/stages/stage0_delaunay.hpp"
#include "sharpmesh/stages/stage1a_groom.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

using namespace sharpmesh;
using namespace sharpmesh::test;

namespace {

// Two disjoint segments: A = (0,0,0)-(4,0,0) and B = (0,y,0)-(0,y,1), run 0 -> 1b (no
// grooming) with the given level options; returns the points 1b put on A. A's endpoint
// (0,0,0) is y from B's endpoint (0,y,0) and every other endpoint pair is farther than
// |A| = 4; B (length 1) is never encroached.
std::size_t splits_of_a(double y, const SubsegmentLevelOptions& options) {
  PlcInput in;
  in.source = "two-segments";
  in.points = {{0, 0, 0}, {4, 0, 0}, {0, y, 0}, {0, y, 1}};
  in.segments = {{0, 1, 0, 0}, {2, 3, 0, 0}};
  Plc::Options po;
  po.box_margin = 10;
  PipelineOptions o;
  o.log_progress = false;
  o.check_invariants = true;
  Pipeline p(Plc::build(in, po), o);
  p.add(make_stage0()).add(make_stage1b(options));
  p.run();
  return p.store().num_interior_vertices(0);
}

// Steps 0, 1a and 1b with a 1b level of these options.
Pipeline run_1b_variant(const std::string& name, const SubsegmentLevelOptions& options) {
  PipelineOptions o;
  o.log_progress = false;
  o.check_invariants = true;
  Pipeline p(load_plc(name), o);
  p.add(make_stage0()).add(make_stage1a()).add(make_stage1b(options));
  p.run();
  return p;
}

std::vector<std::string> small_and_sharp_generated() {
  std::vector<std::string> v = small_generated();
  for (const std::string& s : sharp_generated()) v.push_back(s);
  return v;
}

std::vector<std::string> small_and_sharp_real() {
  std::vector<std::string> v = small_real();
  for (const std::string& s : sharp_real()) v.push_back(s);
  return v;
}

void check_lemma4(const std::string& name) {
  CAPTURE(name);
  const Pipeline& p = cached_run(name, "1b");
  const Plc& plc = p.store().plc();
  const MeshStore& store = p.store();
  const std::vector<Feature> features = dim1_features(plc);
  std::size_t violations = 0;
  double worst = 0;
  for (const Subsegment& s : all_subsegments(store)) {
    const double ratio = store.length(s) / fs1(store, features, s);
    worst = std::max(worst, ratio);
    if (ratio > std::sqrt(2.0) * (1 + kLemmaSlack)) ++violations;
  }
  CAPTURE(worst);
  CHECK(violations == 0);
}

}  // namespace

TEST_CASE("after 1b every subsegment satisfies Lemma 4: |s| <= sqrt(2) fs_1(s)") {
  for (const std::string& name : small_and_sharp_generated()) check_lemma4(name);
}

TEST_CASE("after 1b every subsegment satisfies Lemma 4: |s| <= sqrt(2) fs_1(s) (real inputs)"
          * doctest::test_suite("needs:corpus")) {
  for (const std::string& name : small_and_sharp_real()) check_lemma4(name);
}

namespace {

void check_nothing_encroached(const std::string& name) {
  CAPTURE(name);
  const Pipeline& p = cached_run(name, "1b");
  const MeshStore& store = p.store();
  std::size_t encroached = 0;
  for (const Subsegment& s : all_subsegments(store)) encroached += brute_1b_encroached(store, s);
  CHECK(encroached == 0);
}

}  // namespace

TEST_CASE("after 1b no subsegment is still encroached") {
  for (const std::string& name : small_and_sharp_generated()) check_nothing_encroached(name);
}

TEST_CASE("after 1b no subsegment is still encroached (real inputs)"
          * doctest::test_suite("needs:corpus")) {
  for (const std::string& name : small_and_sharp_real()) check_nothing_encroached(name);
}

namespace {

void check_end_lengths(const std::string& name) {
  CAPTURE(name);
  const Pipeline& p = cached_run(name, "1b");
  const Plc& plc = p.store().plc();
  const auto lengths = end_lengths(p.store());
  for (Index v = 0; v < plc.num_input_points(); ++v) {
    if (lengths[v].empty()) continue;
    CAPTURE(v);
    const auto [lo, hi] = std::minmax_element(lengths[v].begin(), lengths[v].end());
    CHECK(*hi - *lo <= kLemmaSlack * *hi);
  }
}

}  // namespace

TEST_CASE("after 1b the end segments at each input vertex have one common length") {
  for (const std::string& name : small_and_sharp_generated()) check_end_lengths(name);
}

TEST_CASE("after 1b the end segments at each input vertex have one common length (real inputs)"
          * doctest::test_suite("needs:corpus")) {
  for (const std::string& name : small_and_sharp_real()) check_end_lengths(name);
}

TEST_CASE("1b's witness rule is sharp at Proposition 1's configuration") {
  // Segments (-1,0,0)-(1,0,0) and (0,-1,h)-(0,1,h), both of length 2, run 0 -> 1b without
  // grooming: the endpoints are sqrt(2 + h^2) apart, so the segments encroach each other
  // exactly when h < sqrt(2) (the paper's example: h = sqrt(2), the nearest pair that is
  // not encroached). A large box keeps the box points out of the way.
  for (const double h : {1.3, 1.5}) {
    CAPTURE(h);
    PlcInput in;
    in.source = "proposition-1";
    in.points = {{-1, 0, 0}, {1, 0, 0}, {0, -1, h}, {0, 1, h}};
    in.segments = {{0, 1, 0, 0}, {2, 3, 0, 0}};
    Plc::Options po;
    po.box_margin = 10;
    const Plc plc = Plc::build(in, po);
    PipelineOptions o;
    o.log_progress = false;
    Pipeline p(plc, o);
    p.add(make_stage0()).add(make_stage1b());
    p.run();
    const std::size_t splits = p.store().num_interior_vertices(0) + p.store().num_interior_vertices(1);
    if (h < std::sqrt(2.0)) CHECK(splits > 0);
    else CHECK(splits == 0);
  }
}

TEST_CASE("1b splits at midpoints and records itself as the inserting stage") {
  const Plc plc = load_plc("needle");
  Pipeline p = run_until(plc, "1b");
  const MeshStore& store = p.store();
  const StageReport& r = p.reports()[2];
  CHECK(r.stage == "1b");
  CHECK(r.inserted > 0);
  CHECK(r.inserted == r.counter("subsegments splits") + r.counter("common-length points"));
  std::size_t from_1b = 0;
  for (Index v = 0; v < store.num_vertices(); ++v)
    if (store.stage_names()[store.vertex(v).stage] == "1b") {
      ++from_1b;
      CHECK(store.vertex(v).owner.dim == FeatureDim::segment);
    }
  CHECK(from_1b == r.inserted);
}

TEST_CASE("1b variants: |p - q| < |s| against <=, and a witness at either or both endpoints") {
  const SubsegmentLevelOptions paper = stage1b_level_options();
  SubsegmentLevelOptions non_strict = paper, both = paper;
  non_strict.strict_distance = false;
  both.witness_endpoints = WitnessEndpoints::both;
  // |(0,0,0) - (0,4,0)| = 4 = |A| exactly: encroached only under <=.
  CHECK(splits_of_a(4, paper) == 0);
  CHECK(splits_of_a(4, non_strict) > 0);
  // y = 3.9: only A's endpoint (0,0,0) has a witness within |A|; the far endpoint
  // (4,0,0) is sqrt(16 + 15.21) > 4 from B.
  CHECK(splits_of_a(3.9, paper) > 0);
  CHECK(splits_of_a(3.9, both) == 0);
}

TEST_CASE("1b variants that keep Lemma 4: no re-check on pop, descending ties") {
  SubsegmentLevelOptions eager = stage1b_level_options(), descending = eager;
  eager.recheck_on_pop = false;
  descending.ties = TieOrder::descending;
  for (const std::string name : {"needle", "fan", "wheel12"}) {
    CAPTURE(name);
    for (const SubsegmentLevelOptions& o : {eager, descending}) {
      const Pipeline p = run_1b_variant(name, o);
      const MeshStore& store = p.store();
      const std::vector<Feature> features = dim1_features(store.plc());
      std::size_t violations = 0, encroached = 0;
      for (const Subsegment& s : all_subsegments(store)) {
        if (store.length(s) > std::sqrt(2.0) * fs1(store, features, s) * (1 + kLemmaSlack)) ++violations;
        encroached += brute_1b_encroached(store, s);
      }
      CHECK(violations == 0);
      CHECK(encroached == 0);
    }
  }
}

TEST_CASE("1b variants: the box's subsegments left alone, box points not witnesses") {
  // The pyramid in its box (margin 0.1): the input points and the box's own points
  // encroach box subsegments in 1b.
  SubsegmentLevelOptions paper = stage1b_level_options(), no_box = paper;
  no_box.box_witnesses = no_box.refine_box_segments = false;
  auto box_points = [](const MeshStore& store) {
    std::size_t n = 0;
    for (Index s = 0; s < store.plc().num_segments(); ++s)
      if (store.plc().segment(s).box) n += store.num_interior_vertices(s);
    return n;
  };
  const std::string name = "pyramid";
  const Pipeline with = run_1b_variant(name, paper);
  const Pipeline without = run_1b_variant(name, no_box);
  // Step 0 puts the 12 box edge midpoints on the box segments; 1b adds to them only
  // when the box is refined.
  CHECK(box_points(with.store()) > 12);
  CHECK(box_points(without.store()) == 12);
}

TEST_CASE("1b's split observer sees every split with its reason and witness") {
  const Plc plc = load_plc("needle");
  PipelineOptions po;
  po.log_progress = false;
  Pipeline p(plc, po);
  auto level = std::make_unique<SubsegmentLevel>(stage1b_level_options());
  std::size_t seen = 0, bad = 0;
  level->set_split_observer([&](const MeshStore& store, const Subsegment& s,
                                const SubsegmentLevel::Encroachment& why) {
    ++seen;
    if (why.reason == SubsegmentLevel::Reason::witness) {
      // q is an endpoint of s and p a Delaunay neighbour of q within |s| that witnesses s.
      std::vector<Index> nb;
      store.neighbors(why.endpoint, nb);
      const bool neighbour = std::find(nb.begin(), nb.end(), why.witness) != nb.end();
      const bool close = (store.point(why.witness) - store.point(why.endpoint)).norm() < store.length(s);
      if ((why.endpoint != s.a && why.endpoint != s.b) || !neighbour || !close ||
          !brute_fs1_witness(store, why.witness, s))
        ++bad;
    } else if (why.reason != SubsegmentLevel::Reason::balance) {
      ++bad;
    }
  });
  std::vector<std::unique_ptr<RefinementLevel>> levels;
  levels.push_back(std::move(level));
  p.add(make_stage0()).add(make_stage1a()).add(std::make_unique<RefinementStage>("1b", std::move(levels)));
  p.run();
  CHECK(seen > 0);
  CHECK(seen == p.reports().back().counter("subsegments splits"));
  CHECK(bad == 0);
}
