// `sharpmesh-bench delaunay`: construction of the 3D Delaunay tetrahedralization of one
// point set by sharpmesh's Delaunay3, TetGen and CGAL, reported as one JSON line
// (docs/benchmarks.md describes every field).
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>

namespace sharpmesh::bench {

struct DelaunayBenchOptions {
  std::uint64_t points = 100000;  // uniform / sphere point count
  std::uint64_t seed = 1;         // std::mt19937_64 seed of the point generator
  std::uint64_t grid = 0;         // > 0: the grid x grid x grid integer grid, shuffled
  bool sphere = false;            // points on the unit sphere instead of in the cube
  std::string input;              // a TetGen .node file instead of generated points
  int threads = 1;                // sharpmesh's threads (the peers are single-threaded)
  int repeat = 1;                 // constructions per engine; the median time is reported
  bool no_peers = false;          // sharpmesh only
  bool no_tetgen = false;
  bool no_cgal = false;
  bool validate = false;          // exact validity check after each engine's first build
  bool callgrind = false;         // toggle callgrind collection around construction
  std::string save_points;        // also write the points here (binary, for bench-cgal)
  std::string save_node;          // also write the points here as a TetGen .node file
};

// Registers the subcommand; when it runs, its exit status is stored in exit_code.
void add_delaunay_command(CLI::App& app, const char* argv0, int& exit_code);

// Runs the benchmark and prints its JSON line; returns the exit status.
int run_delaunay_bench(const DelaunayBenchOptions& options, const char* argv0);

}  // namespace sharpmesh::bench
