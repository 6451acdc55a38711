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

#include "modules/refinement_stage.hpp"

#include <cstdint>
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

struct SubsegmentLevelOptions {
  WitnessRule witnesses = WitnessRule::fs1;
  WitnessScope fs1_scope = WitnessScope::subsegment;
  // The End Segment Balance rule (the paper's Fig. 4 shows why Lemma 4 needs it).
  bool end_segment_balance = true;
  // Split all end segments at a Plc vertex together (see above).
  bool common_end_length = true;
};

class SubsegmentLevel : public RefinementLevel {
 public:
  enum class Reason : std::uint8_t { none, witness, balance };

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
  Reason encroachment(const MeshStore& store, const Subsegment& s) const;
  // The points splitting s: its midpoint, plus the common-length points when s is an end
  // segment (see above).
  Refinement split(const MeshStore& store, const Subsegment& s) const;

 private:
  struct Entry {
    double length;
    Index segment;
    double t;  // parameter of `a`
    Index a, b;
  };
  struct Before {  // priority_queue puts the "largest" on top: longest, then smallest key
    bool operator()(const Entry& x, const Entry& y) const {
      if (x.length != y.length) return x.length < y.length;
      if (x.segment != y.segment) return x.segment > y.segment;
      return x.t > y.t;
    }
  };
  void push(const MeshStore& store, const Subsegment& s);
  bool is_witness(const MeshStore& store, Index p, const Subsegment& s) const;

  SubsegmentLevelOptions options_;
  std::priority_queue<Entry, std::vector<Entry>, Before> queue_;
  Entry last_{};
  std::vector<Subsegment> scratch_;
  mutable std::vector<Index> neighbors_;
  std::uint64_t witness_splits_ = 0, balance_splits_ = 0, common_points_ = 0, stale_ = 0;
};

}  // namespace sharpmesh
