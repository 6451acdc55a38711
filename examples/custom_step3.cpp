// A custom Step 3 chain: the tetrahedra level dropped.
//
// Step 3 is a RefinementStage: a chain of levels [collar segments, subsegments not
// protected by a collar, face triangles, tetrahedra], lower dimensions first; a level
// takes a step only when the levels before it are drained, and they may veto its points.
// make_stage3_levels() hands out the chain, so a user can drop, replace or add a level.
// Without the tetrahedra level nothing is split for quality: Step 3 only makes the mesh
// conform (every subsegment an edge and every face a union of triangles of the Delaunay
// tetrahedralization) -- a conforming Delaunay mesh with as few points as these rules
// need, the kind a Voronoi finite-volume code starting from its own sizing may want.
// The program runs both chains and writes the conforming-only mesh (the whole box,
// TetGen files) to OUTPUT_PREFIX. Usage: example_custom_step3 INPUT OUTPUT_PREFIX
#include <sharpmesh/io/read_input.hpp>
#include <sharpmesh/io/to_tet_mesh.hpp>
#include <sharpmesh/io/write_mesh.hpp>
#include <sharpmesh/modules/conformity.hpp>
#include <sharpmesh/stages/default_pipeline.hpp>
#include <sharpmesh/stages/stage3_quality.hpp>

#include <cstdio>
#include <exception>
#include <memory>

using namespace sharpmesh;

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s INPUT OUTPUT_PREFIX\n", argv[0]);
    return 2;
  }
  try {
    MeshOptions options;
    options.pipeline.log_progress = false;
    const Plc plc = Plc::build(read_input(argv[1]), options.plc_options());

    // The paper's Step 3, for comparison.
    Pipeline quality = make_default_pipeline(plc, options);
    quality.run();

    // Steps 0 to 2c, then a Step 3 without its last level (the tetrahedra).
    Pipeline conforming = make_default_pipeline(plc, options, "2c");
    std::vector<std::unique_ptr<RefinementLevel>> levels = make_stage3_levels(options.quality);
    levels.pop_back();
    conforming.add(std::make_unique<RefinementStage>("3 (conforming only)", std::move(levels)));
    conforming.run();

    for (const Pipeline* p : {&quality, &conforming}) {
      const bool ok = check_conformity(p->store()).conforms();
      std::printf("%-22s %8zu vertices, %8zu tets; %s\n", p->reports().back().stage.c_str(),
                  p->store().num_vertices(), p->reports().back().tets,
                  ok ? "conforming" : "NOT conforming");
      if (!ok) return 1;
    }
    write_mesh(to_tet_mesh(conforming.store()), argv[2], {"node"});
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
