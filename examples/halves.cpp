// Step 2a in halves instead of fourths.
//
// Lemma 5 of Rand & Walkington needs every subsegment split into four equal parts after
// Step 1b; their Section 5 reports that halves suffice in practice ("we continue to seek
// an example causing non-termination"). Halves leave fewer segment vertices, so every
// later step starts coarser. MeshOptions::split_parts picks it; this program meshes INPUT
// both ways, prints the sizes after each step, and writes the halves mesh (the whole
// box, TetGen files) to OUTPUT_PREFIX. Usage: example_halves INPUT OUTPUT_PREFIX
#include <sharpmesh/io/read_input.hpp>
#include <sharpmesh/io/to_tet_mesh.hpp>
#include <sharpmesh/io/write_mesh.hpp>
#include <sharpmesh/modules/conformity.hpp>
#include <sharpmesh/stages/default_pipeline.hpp>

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

    Pipeline halves(plc);
    for (const int parts : {4, 2}) {
      options.split_parts = parts;
      Pipeline p = make_default_pipeline(plc, options);
      p.run();
      std::printf("split into %d:", parts);
      for (const StageReport& r : p.reports()) std::printf(" %s %zu", r.stage.c_str(), r.vertices);
      const bool ok = check_conformity(p.store()).conforms();
      std::printf(" vertices; %s\n", ok ? "conforming" : "NOT conforming");
      if (!ok) return 1;
      if (parts == 2) halves = std::move(p);
    }
    write_mesh(to_tet_mesh(halves.store()), argv[2], {"node"});
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
