// `sharpmesh-bench size`: mesh size and shape against TetGen, side by side. For every
// generated input (`sharpmesh gen NAME`) and, with --corpus, every file of CORPUS/real/
// (converted once by `sharpmesh convert`), runs `sharpmesh mesh` with its default options
// and Debian's `tetgen -pq<kappa>` on the same .poly (the plain PLC: TetGen meshes its
// domain) as child processes with a timeout; records vertices, tets, wall and CPU seconds,
// peak memory, sharpmesh's per-stage vertex counts, and the shape of both meshes (smallest
// dihedral angle, tets below 1, 5, 10 degrees, numerically flat tets, worst radius-edge
// ratio; `sharpmesh check` on both). Prints one JSON line per (input, engine), a table,
// and the multiwheel's vertices after each step beside the paper's Table 1
// (docs/benchmarks.md, "Size and shape against TetGen").
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace sharpmesh::bench {

struct SizeBenchOptions {
  std::vector<std::string> names;  // only these inputs: generated names, real file names
  std::string corpus;              // CORPUS: also every input file of CORPUS/real/
  double kappa = 2;                // radius-edge bound of both programs
  double timeout = 300;            // seconds per meshing child process (killed after)
  std::string tool;                // the sharpmesh executable (default: beside this one)
  std::string tetgen = "tetgen";   // the TetGen executable (searched on PATH)
  bool no_tetgen = false;          // sharpmesh only
  std::string sharpmesh_args;      // more options for `sharpmesh mesh`, split at spaces
  std::string json;                // also write the JSON lines to this file
  std::string work;                // keep the outputs here (default: a removed temp dir)
};

// Registers the subcommand; when it runs, its exit status is stored in exit_code.
void add_size_command(CLI::App& app, const char* argv0, int& exit_code);

// Runs the benchmark; returns 0 when every run was made (whatever its outcome), 2 for an
// unknown name, a missing corpus or a missing executable.
int run_size_bench(const SizeBenchOptions& options, const char* argv0);

}  // namespace sharpmesh::bench
