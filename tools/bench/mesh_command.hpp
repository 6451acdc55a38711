// `sharpmesh-bench mesh`: the meshing benchmark of issue 7 section 3. For every corpus
// input (converted once by `sharpmesh convert`, so both programs mesh the same validated
// PLC) and every kappa, runs `sharpmesh mesh` and Debian's `tetgen -pq<kappa>` (on the PLC
// wrapped in sharpmesh's enclosing box) as child processes with a timeout, validates both
// results with `sharpmesh check`, prints one JSON line per (input, kappa, engine) and a
// table after them (docs/benchmarks.md, "Meshing benchmark against TetGen").
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace sharpmesh::bench {

struct MeshBenchOptions {
  std::string corpus;                 // CORPUS_DIR: inputs are generated/*.poly and real/*
  std::vector<double> kappas{2};      // radius-edge bounds, each run by both programs
  double timeout = 120;               // seconds per child process (killed after)
  std::vector<std::string> files;     // only these inputs (file names or corpus-relative paths)
  std::string tool;                   // the sharpmesh executable (default: beside this one)
  std::string tetgen = "tetgen";      // the TetGen executable (searched on PATH)
  std::string json;                   // also write the JSON lines to this file
  std::string work;                   // keep the outputs here (default: a removed temp dir)
  bool no_tetgen = false;             // sharpmesh only
  double box_margin = 0.1;            // sharpmesh's --box-margin, used for TetGen's box too
};

// Registers the subcommand; when it runs, its exit status is stored in exit_code.
void add_mesh_command(CLI::App& app, const char* argv0, int& exit_code);

// Runs the benchmark; returns 0 when every run was made (whatever its outcome), 2 when
// the corpus or an executable is missing.
int run_mesh_bench(const MeshBenchOptions& options, const char* argv0);

}  // namespace sharpmesh::bench
