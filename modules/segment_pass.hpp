// SegmentPass: a step made of one pass over the input segments (Rand & Walkington's
// Steps 1a, 2a and 2c; docs/architecture.md, "Stages"). For every segment the pass
// computes the points to add from a read-only view of the store -- concurrently, with
// tbb::parallel_for, each segment writing only its own output list -- then inserts all
// of them in one batch (MeshStore::insert_batch, BRIO/Hilbert order). The batch is put
// together in segment order, each segment's points as the segment produced them, so it
// is the same for every thread count; the mesh is the unique (perturbed) Delaunay
// tetrahedralization of its points whatever the order, and vertex numbering follows the
// batch. So the result does not depend on the number of threads.
#pragma once

#include "sharpmesh/modules/mesh_store.hpp"
#include "sharpmesh/modules/stage.hpp"

#include <span>
#include <vector>

namespace sharpmesh {

class SegmentPass : public Stage {
 public:
  // Report counters: "segments visited", "points on input segments", "points on box
  // segments", "points on faces", "points in the volume", then the pass's own (report()).
  StageReport run(MeshStore& store, const RunContext& context) final;

 protected:
  // Whether the pass visits segment s (default: every segment, box segments included).
  virtual bool visits(const MeshStore& /*store*/, Index /*segment*/) const { return true; }
  // Appends the points to add for segment s. Called concurrently for different segments
  // on the same store: read only, no shared mutable state. Segment points must be
  // strictly inside the chain's subsegments and distinct.
  virtual void points_for(const MeshStore& store, Index segment,
                          std::vector<PointRequest>& out) const = 0;
  // Called after the batch was inserted; may add counters.
  virtual void report(const MeshStore& /*store*/, std::span<const PointRequest> /*batch*/,
                      StageReport& /*report*/) const {}
};

}  // namespace sharpmesh
