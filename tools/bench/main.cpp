// sharpmesh-bench: benchmarks of sharpmesh's kernels and pipeline against their peers.
// One subcommand per file (delaunay_command.cpp, ...); each prints JSON lines.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>

#include "sharpmesh/modules/errors.hpp"
#include "tools/bench/delaunay_command.hpp"
#include "tools/bench/mesh_command.hpp"
#include "tools/bench/size_command.hpp"
#include "tools/bench/stage_variants.hpp"

int main(int argc, char** argv) {
  CLI::App app{"sharpmesh benchmarks: each subcommand prints one JSON line on stdout"};
  app.require_subcommand(1, 1);
  int exit_code = 0;
  sharpmesh::bench::add_delaunay_command(app, argv[0], exit_code);
  sharpmesh::bench::add_stage_variants_command(app, exit_code);
  sharpmesh::bench::add_mesh_command(app, argv[0], exit_code);
  sharpmesh::bench::add_size_command(app, argv[0], exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const sharpmesh::InputError& e) {
    std::fprintf(stderr, "sharpmesh-bench: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sharpmesh-bench: %s\n", e.what());
    return 1;
  }
  return exit_code;
}
