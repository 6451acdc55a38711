// Step 2a: every subsegment into 4 (or 2) equal parts; Lemma 5 where the paper claims it.
#include "sharpmesh/stages/stage2a_split.hpp"

#include "stage_test_util.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

using namespace sharpmesh;
using namespace sharpmesh::test;

namespace {

bool from_stage(const MeshStore& store, Index v, const char* stage) {
  return store.stage_names()[store.vertex(v).stage] == stage;
}

}  // namespace

TEST_CASE("2a splits every subsegment into equal parts") {
  for (const int parts : {4, 2}) {
    CAPTURE(parts);
    const Plc plc = load_plc("wheel12");
    Pipeline p = make_default_pipeline(plc, quiet_options(parts), "2a");
    p.run_until("1b");
    const std::vector<Subsegment> before = all_subsegments(p.store());
    const std::size_t vertices_before = p.store().num_vertices();
    p.run_until("2a");
    const MeshStore& store = p.store();
    CHECK(store.num_vertices() == vertices_before + (parts - 1) * before.size());
    for (const Subsegment& parent : before) {
      const double len = store.length(parent);
      Index cur = parent.a;
      for (int k = 0; k < parts; ++k) {
        const Index nxt = store.next_on_segment(parent.segment, cur);
        REQUIRE(nxt != kNoIndex);
        CHECK(std::abs(store.length({parent.segment, cur, nxt}) - len / parts) <= kLemmaSlack * len);
        if (k + 1 < parts) CHECK(from_stage(store, nxt, "2a"));
        cur = nxt;
      }
      CHECK(cur == parent.b);
    }
  }
}

// Lemma 5: |s| <= fs_1(s) / (2 sqrt 2). The paper's remark after it: a non-end piece cut
// from an end segment has fs_1 = mfs_1, which can be much smaller than the parent's
// lfs_1, so the bound is not claimed there. It holds for the end pieces (subsets of the
// parent, lfs_1 can only grow) and for the pieces of non-end subsegments (mfs_1 likewise).
namespace {

void check_lemma5(const std::string& name) {
  CAPTURE(name);
  const Pipeline& p = cached_run(name, "2a", 4);
  const Plc& plc = p.store().plc();
  const MeshStore& store = p.store();
  const std::vector<Feature> features = dim1_features(plc);
  std::size_t checked = 0, violations = 0;
  for (const Subsegment& s : all_subsegments(store)) {
    // The 1b subsegment this piece was cut from: between the nearest vertices before 2a.
    Index a = s.a, b = s.b;
    while (from_stage(store, a, "2a")) a = store.prev_on_segment(s.segment, a);
    while (from_stage(store, b, "2a")) b = store.next_on_segment(s.segment, b);
    const bool parent_end = store.is_plc_vertex(a) || store.is_plc_vertex(b);
    if (parent_end && !store.is_end(s)) continue;
    ++checked;
    if (store.length(s) > fs1(store, features, s) / (2 * std::sqrt(2.0)) * (1 + kLemmaSlack))
      ++violations;
  }
  CHECK(checked > 0);
  CHECK(violations == 0);
}

}  // namespace

TEST_CASE("after 2a with 4 parts Lemma 5 holds except for non-end pieces of end segments") {
  for (const std::string& name : small_generated()) check_lemma5(name);
}

TEST_CASE("after 2a with 4 parts Lemma 5 holds except for non-end pieces of end segments (real inputs)"
          * doctest::test_suite("needs:corpus")) {
  for (const std::string& name : small_real()) check_lemma5(name);
}

TEST_CASE("the paper's remark after Lemma 5: non-end pieces of end segments can exceed it") {
  // On the needle (a 1 degree dihedral angle) the pieces cut from an end segment away
  // from its input vertex have a 1-mesh feature size far below the parent's 1-local
  // feature size, so the bound of Lemma 5 fails for some of them (it is not claimed there).
  const Pipeline& p = cached_run("needle", "2a", 4);
  const MeshStore& store = p.store();
  const std::vector<Feature> features = dim1_features(store.plc());
  double worst = 0;
  for (const Subsegment& s : all_subsegments(store)) {
    Index a = s.a, b = s.b;
    while (from_stage(store, a, "2a")) a = store.prev_on_segment(s.segment, a);
    while (from_stage(store, b, "2a")) b = store.next_on_segment(s.segment, b);
    if (!(store.is_plc_vertex(a) || store.is_plc_vertex(b)) || store.is_end(s)) continue;
    worst = std::max(worst, store.length(s) * 2 * std::sqrt(2.0) / fs1(store, features, s));
  }
  CHECK(worst > 2);
}
