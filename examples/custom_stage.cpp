// A stage of one's own, inserted between two of the paper's.
//
// Steps 1a, 2a and 2c are SegmentPasses: one pass over the input segments that computes
// the points to add for each segment from a read-only store (concurrently) and inserts
// them all in one batch, so the result does not depend on the thread count. A user's pass
// needs only points_for(). This one splits every subsegment into thirds; it runs after
// Step 2a (so its pieces are in twelfths) and before Step 2b. The store puts every point
// into each mesh that contains it (the 3D mesh, the segment's chain, the face meshes of
// the faces at the segment), as the paper's partial order asks.
//
// Thirds keep Lemma 5's bound (|s| is only smaller), so the later steps' guarantees hold.
// Usage: example_custom_stage INPUT OUTPUT_PREFIX
#include <sharpmesh/io/read_input.hpp>
#include <sharpmesh/io/to_tet_mesh.hpp>
#include <sharpmesh/io/write_mesh.hpp>
#include <sharpmesh/modules/conformity.hpp>
#include <sharpmesh/modules/segment_pass.hpp>
#include <sharpmesh/stages/default_pipeline.hpp>
#include <sharpmesh/stages/stage0_delaunay.hpp>
#include <sharpmesh/stages/stage1a_groom.hpp>
#include <sharpmesh/stages/stage1b_fs1.hpp>
#include <sharpmesh/stages/stage2a_split.hpp>
#include <sharpmesh/stages/stage2b_lfs.hpp>
#include <sharpmesh/stages/stage2c_collar.hpp>
#include <sharpmesh/stages/stage3_quality.hpp>

#include <cstdio>
#include <exception>
#include <memory>

using namespace sharpmesh;

// Splits every subsegment of every input segment (box segments too) into three.
class SplitIntoThirds : public SegmentPass {
 public:
  std::string_view name() const override { return "thirds"; }

 protected:
  void points_for(const MeshStore& store, Index s, std::vector<PointRequest>& out) const override {
    // Walk the segment's chain: consecutive vertices are the subsegments.
    Index a = store.segment_start(s);
    for (Index b = store.next_on_segment(s, a); b != kNoIndex; a = b, b = store.next_on_segment(s, a)) {
      const double ta = store.parameter(s, a), tb = store.parameter(s, b);
      for (int k = 1; k < 3; ++k)
        out.push_back(PointRequest::on_segment(s, ta + (tb - ta) * k / 3, VertexKind::steiner, a));
    }
  }
};

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s INPUT OUTPUT_PREFIX\n", argv[0]);
    return 2;
  }
  try {
    MeshOptions options;
    options.pipeline.log_progress = false;
    Pipeline p(Plc::build(read_input(argv[1]), options.plc_options()), options.pipeline);
    p.add(make_stage0())
        .add(make_stage1a())
        .add(make_stage1b())
        .add(make_stage2a(options.split_parts))
        .add(std::make_unique<SplitIntoThirds>())
        .add(make_stage2b())
        .add(make_stage2c(options.collar))
        .add(make_stage3(options.quality));
    p.run();
    for (const StageReport& r : p.reports())
      std::printf("%-7s %8zu vertices (+%zu)\n", r.stage.c_str(), r.vertices, r.inserted);
    const bool ok = check_conformity(p.store()).conforms();
    std::printf("%s\n", ok ? "conforming" : "NOT conforming");
    write_mesh(to_tet_mesh(p.store()), argv[2], {"node"});
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
