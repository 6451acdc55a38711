// The paper's pipeline without a collar, two ways.
//
// Rand & Walkington protect small input angles with a collar (Step 2c) so that Step 3,
// Ruppert's refinement, terminates and conforms near them. An input without small angles
// needs no collar. There are two ways to leave it out, and they are not the same:
//
//  - CollarPolicy::none keeps Step 2c as a step: it still halves every non-end
//    subsegment (the paper's |s| < fs_1(s) condition) and, by default
//    (CollarOptions::rebuild), rebuilds the mesh from a blank copy of the input plus the
//    segment vertices, so the face points of Step 2b are gone. Step 3 starts from a mesh
//    with fewer face points and finer segments.
//  - Leaving Step 2c out of the pipeline hands Step 2b's mesh to Step 3 as it is: no
//    halving, the face points of 2b kept.
//
// This program runs both on INPUT and writes the second one's mesh (the whole box,
// TetGen files) to OUTPUT_PREFIX. Usage: example_no_collar INPUT OUTPUT_PREFIX
#include <sharpmesh/io/read_input.hpp>
#include <sharpmesh/io/to_tet_mesh.hpp>
#include <sharpmesh/io/write_mesh.hpp>
#include <sharpmesh/modules/conformity.hpp>
#include <sharpmesh/stages/default_pipeline.hpp>
#include <sharpmesh/stages/stage3_quality.hpp>

#include <cstdio>
#include <exception>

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

    // 1. The default pipeline with the collar policy `none`: 0, 1a, 1b, 2a, 2b, 2c, 3.
    options.collar.policy = CollarPolicy::none;
    Pipeline with_2c = make_default_pipeline(plc, options);
    with_2c.run();

    // 2. Steps 0 to 2b, then Step 3 directly.
    Pipeline without_2c = make_default_pipeline(plc, options, "2b");
    without_2c.add(make_stage3(options.quality));
    without_2c.run();

    for (const Pipeline* p : {&with_2c, &without_2c}) {
      const ConformityReport c = check_conformity(p->store());
      std::printf("%-26s %zu vertices after 2b, %zu at the end; %s\n",
                  p == &with_2c ? "2c with no collar:" : "2c left out:",
                  p->reports()[p->find_stage("2b")].vertices, p->store().num_vertices(),
                  c.conforms() ? "conforming" : "NOT conforming");
      if (!c.conforms()) return 1;
    }
    write_mesh(to_tet_mesh(without_2c.store()), argv[2], {"node"});
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
