// The subsegment level of a RefinementStage: Rand & Walkington's segment rules of Steps
// 1b and 2b (Section 4). A subsegment s is encroached when
//  - (Segment Encroachment) an endpoint q of s has a Delaunay neighbour p that is a
//    witness for s (Definition 3: 1-feature-size witness in Step 1b; 1-feature-size or
//    local-feature-size witness in Step 2b) with |p - q| < |s|; or
//  - (End Segment Balance) s is a non-end subsegment adjacent to an end segment s_e with
//    |s_e| < |s|.
// Priority: longer subsegments first (ties by segment id, then position along the
// segment, so the order never depends on pointers or threads). Split point: the
// midpoint. Common end length: when an end segment at a Plc vertex q is split at distance
// d from q, every other end segment at q longer than d is split at distance d from q in
// the same step, so the end segments at q keep one common length (Step 2c's collar arcs
// rely on it). No rejection policy of its own (1b and 2b have none for subsegments).
#pragma once

#include "sharpmesh/modules/refinement_stage.hpp"

#include <cstdint>
#include <functional>
#include <queue>
#include <vector>

namespace sharpmesh {

// Which points witness the encroachment of a subsegment (Definition 3).
enum class WitnessRule : std::uint8_t {
  fs1,         // 1-feature-size witnesses (Step 1b)
  fs1_or_lfs,  // 1-feature-size or local-feature-size witnesses (Step 2b)
};

// What a 1-feature-size witness's feature must be disjoint from. The paper's Definition 3
// says "disjoint from s", the subsegment: then a point on a segment that meets s's
// segment at an input vertex q witnesses the subsegments of s's segment away from q, and
// q itself every subsegment not ending at q -- which is what makes Lemma 4 hold for
// non-end subsegments near small angles, where fs_1 is the 1-mesh feature size. The
// stricter reading "disjoint from the input segment containing s" is kept for comparison
// (docs/results.md); it under-refines near sharp vertices.
enum class WitnessScope : std::uint8_t {
  subsegment,     // Definition 3 as written (default)
  input_segment,  // the feature must be disjoint from s's whole input segment
};

// Which endpoints of s must have a witness neighbour for Segment Encroachment. The
// paper's "it has an endpoint q with a Delaunay neighbor p" is either; both is kept for
// comparison (docs/results.md).
enum class WitnessEndpoints : std::uint8_t { either, both };

// How ties between subsegments of equal length are broken in the longest-first queue.
enum class TieOrder : std::uint8_t {
  ascending,   // smaller segment id first, then smaller position along it (default)
  descending,  // larger segment id first, then larger position
};

struct SubsegmentLevelOptions {
  WitnessRule witnesses = WitnessRule::fs1;
  WitnessScope fs1_scope = WitnessScope::subsegment;
  // The End Segment Balance rule (the paper's Fig. 4 shows why Lemma 4 needs it).
  bool end_segment_balance = true;
  // Split all end segments at a Plc vertex together (see above). Ours, not the paper's
  // Step 1b text: our collar (Step 2c, docs/collar.md) needs one common length at each vertex.
  bool common_end_length = true;

  // Readings the paper's text admits, kept to measure their effect (docs/results.md,
  // `sharpmesh-bench stage-variants`); the defaults are the ones Lemma 4 is tested with.
  WitnessEndpoints witness_endpoints = WitnessEndpoints::either;
  // |p - q| < |s| (the paper's strict test) or, when false, |p - q| <= |s|.
  bool strict_distance = true;
  // When encroachment is decided: when the subsegment is popped, with the Delaunay
  // neighbours of the mesh at that time (true, lazy); or when it is queued, with the
  // neighbours just after the insertion that queued it (false: a subsegment found
  // encroached is split when popped if it still exists, even if its witness is no longer
  // a Delaunay neighbour -- what an eager queue without a re-check does).
  bool recheck_on_pop = true;
  TieOrder ties = TieOrder::ascending;
  // Whether points owned by the enclosing box (its corners and the points on its edges)
  // are witnesses, and whether the box's subsegments are refined at all. The box is a
  // feature of the complex here (docs/architecture.md); in the paper it may be 26 points only.
  bool box_witnesses = true;
  bool refine_box_segments = true;
};

class SubsegmentLevel : public RefinementLevel {
 public:
  enum class Reason : std::uint8_t { none, witness, balance };
  // Why a subsegment is encroached: the reason, and for a witness the endpoint q of s and
  // the witness p (a Delaunay neighbour of q); for balance, q is the endpoint next to the
  // end segment and p the Plc vertex ending that end segment.
  struct Encroachment {
    Reason reason = Reason::none;
    Index endpoint = kNoIndex;
    Index witness = kNoIndex;
  };
  // Called for every subsegment the level splits, just before its refinement is returned
  // (a profiling hook for benchmarks and tests; empty by default).
  using SplitObserver =
      std::function<void(const MeshStore&, const Subsegment&, const Encroachment&)>;

  explicit SubsegmentLevel(SubsegmentLevelOptions options = {});

  std::string_view name() const override { return "subsegments"; }
  void initialize(const MeshStore& store) override;
  std::size_t queue_size() const override { return queue_.size(); }
  std::optional<Refinement> next(const MeshStore& store) override;
  void defer() override;
  void inserted(const MeshStore& store, const Insertion& insertion) override;
  // Counters: "witness splits", "balance splits", "common-length points", "stale pops".
  void report(StageReport& report) const override;

  // Whether (and why) subsegment s is encroached under these options.
  Reason encroachment(const MeshStore& store, const Subsegment& s) const {
    return explain(store, s).reason;
  }
  // The same, with the endpoint and the witness (the first found).
  Encroachment explain(const MeshStore& store, const Subsegment& s) const;
  void set_split_observer(SplitObserver observer) { observer_ = std::move(observer); }
  // The points splitting s: its midpoint, plus the common-length points when s is an end
  // segment (see above).
  Refinement split(const MeshStore& store, const Subsegment& s) const;

 private:
  struct Entry {
    double length;
    Index segment;
    double t;  // parameter of `a`
    Index a, b;
    Encroachment why;  // decided when queued (recheck_on_pop == false only)
  };
  struct Before {  // priority_queue puts the "largest" on top: longest, then by the ties
    bool descending = false;
    bool operator()(const Entry& x, const Entry& y) const {
      if (x.length != y.length) return x.length < y.length;
      if (x.segment != y.segment) return descending ? x.segment < y.segment : x.segment > y.segment;
      return descending ? x.t < y.t : x.t > y.t;
    }
  };
  // Queues s (with recheck_on_pop == false: only if it is encroached now; `known` is
  // the caller's verdict when it has one).
  void push(const MeshStore& store, const Subsegment& s, const Encroachment* known = nullptr);
  bool is_witness(const MeshStore& store, Index p, const Subsegment& s) const;
  bool closer(double d2, double len2) const {
    return options_.strict_distance ? d2 < len2 : d2 <= len2;
  }
  // The first witness p of s among q's Delaunay neighbours with |p - q| < |s|.
  Index witness_at(const MeshStore& store, Index q, const Subsegment& s, double len2) const;

  SubsegmentLevelOptions options_;
  SplitObserver observer_;
  std::priority_queue<Entry, std::vector<Entry>, Before> queue_;
  Entry last_{};
  std::vector<Subsegment> scratch_;
  mutable std::vector<Index> neighbors_;
  std::uint64_t witness_splits_ = 0, balance_splits_ = 0, common_points_ = 0, stale_ = 0;
};

}  // namespace sharpmesh
