// RefinementStage: a Delaunay refinement step as a chain of levels, in the shape of
// CGAL's Mesher_level (docs/architecture.md, "Stages"). Steps 1b, 2b
// and 3 of Rand & Walkington are chains: 1b = [subsegments], 2b = [face triangles,
// subsegments], 3 = [collar segments, unprotected subsegments, face triangles, tetrahedra].
//
// Each level owns a lazy priority queue of elements of one kind and supplies the
// encroachment predicate, the priority, the split point and the rejection policy of its
// elements. The loop: take the first level in the chain whose queue is not empty (so the
// levels before a level are drained before it takes a step); pop until an element still
// exists and is still bad; let the level screen its own proposal (its rejection policy);
// ask every level before it whether the proposal conflicts with their elements --
// Conflict::none, retry (that level queued the element to split first; the proposer's
// element goes back into its queue) or drop; insert the points through the store; tell
// every level about each insertion so it requeues the elements around the new vertex.
#pragma once

#include "sharpmesh/modules/mesh_store.hpp"
#include "sharpmesh/modules/stage.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sharpmesh {

// Outcome of a rejection or veto test (CGAL's Mesher_level conflict results).
enum class Conflict : std::uint8_t {
  none,   // go ahead
  retry,  // a lower element must be split first (the vetoing level queued it); the
          // proposer's element is queued again
  drop,   // do not insert; the proposer's element is discarded (counted as rejected)
};

// A level's proposal for one bad element: the points to insert, in order. Usually one
// point; Step 1b's common end length splits all end segments at an input vertex at once.
struct Refinement {
  std::vector<PointRequest> points;
};

// One level of a RefinementStage.
class RefinementLevel {
 public:
  virtual ~RefinementLevel() = default;
  virtual std::string_view name() const = 0;

  // Clears the queue and fills it from the store (called when the stage starts).
  virtual void initialize(const MeshStore& store) = 0;
  // Queued elements (lazy: some may be stale); 0 means the queue is empty.
  virtual std::size_t queue_size() const = 0;
  // Pops elements until one still exists and is still bad and returns its refinement;
  // nullopt when the queue ran empty. The popped element is remembered for defer().
  virtual std::optional<Refinement> next(const MeshStore& store) = 0;
  // The level's own rejection policy for the refinement next() just returned.
  virtual Conflict screen(const MeshStore& /*store*/, const Refinement& /*r*/) {
    return Conflict::none;
  }
  // Puts the element of the last next() back into the queue (after a retry veto).
  virtual void defer() = 0;
  // The refinement of the last next() was dropped (by this level's screen or a lower
  // level's veto): its element is discarded. Default: nothing to do.
  virtual void dropped() {}
  // Veto of a refinement proposed by a later level of the chain. Returning retry
  // promises that this level queued at least one element.
  virtual Conflict veto(const MeshStore& /*store*/, const Refinement& /*r*/) {
    return Conflict::none;
  }
  // Inserts one point of this level's refinement (the one next() returned and nobody
  // vetoed). Default: store.insert(p). A level whose points are not plain insertions
  // overrides it (Step 3's collar level splits a collar segment through
  // MeshStore::split_collar_segment).
  virtual Insertion apply(MeshStore& store, const PointRequest& p) { return store.insert(p); }
  // Called after every insertion, by whichever level: queue the elements around the new
  // vertex that may have become bad.
  virtual void inserted(const MeshStore& store, const Insertion& insertion) = 0;
  // Adds the level's own counters to the stage report (e.g. splits by reason).
  virtual void report(StageReport& /*report*/) const {}
};

class RefinementStage : public Stage {
 public:
  RefinementStage(std::string name, std::vector<std::unique_ptr<RefinementLevel>> levels);
  std::string_view name() const override { return name_; }
  // Runs the chain until every queue is empty. Report counters: per level "<level>
  // splits" (refinements inserted), "<level> rejected" (own rejections and vetoes that
  // dropped), "<level> retries" (vetoes that deferred), then the levels' own counters.
  StageReport run(MeshStore& store, const RunContext& context) override;
  // The same counters, as far as the last run() got before it threw.
  StageReport partial_report() const override { return partial_; }

  std::span<const std::unique_ptr<RefinementLevel>> levels() const { return levels_; }

 private:
  std::string name_;
  std::vector<std::unique_ptr<RefinementLevel>> levels_;
  StageReport partial_;
};

}  // namespace sharpmesh
