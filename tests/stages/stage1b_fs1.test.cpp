// Step 1b: Lemma 4 and the properties the later steps rely on, by brute force.
#include "stages/stage1b_fs1.hpp"

#include "stage_test_util.hpp"
#include "stages/stage0_delaunay.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

using namespace sharpmesh;
using namespace sharpmesh::test;

namespace {

std::vector<std::string> small_and_sharp() {
  std::vector<std::string> v = small_corpus();
  for (const std::string& s : sharp_corpus()) v.push_back(s);
  return v;
}

}  // namespace

TEST_CASE("after 1b every subsegment satisfies Lemma 4: |s| <= sqrt(2) fs_1(s)") {
  for (const std::string& name : small_and_sharp()) {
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
}

TEST_CASE("after 1b no subsegment is still encroached") {
  for (const std::string& name : small_and_sharp()) {
    CAPTURE(name);
    const Pipeline& p = cached_run(name, "1b");
    const MeshStore& store = p.store();
    std::size_t encroached = 0;
    for (const Subsegment& s : all_subsegments(store)) encroached += brute_1b_encroached(store, s);
    CHECK(encroached == 0);
  }
}

TEST_CASE("after 1b the end segments at each input vertex have one common length") {
  for (const std::string& name : small_and_sharp()) {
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
  const Plc plc = load_plc("generated/needle.poly");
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
