// `sharpmesh-bench stage-variants (INPUT | --wheel K [--hub H]) [--variant NAME ...] [--lemma4]
// [--components]`: Steps 0, 1a and
// then 1b under each reading of the paper's Step 1b that SubsegmentLevelOptions can
// express (witness at either or both endpoints, < or <=, re-check on pop or not, tie
// order, the box as a feature or not, the common end length rule, ...), one JSON line per
// variant with the vertex counts and a profile of 1b's splits (docs/results.md).
#pragma once

#include <CLI/CLI.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace sharpmesh::bench {

struct StageVariantsOptions {
  std::string input;                  // the PLC, or
  int wheel = 0;                      // a wheel of this many unit spokes (no base) ...
  double hub = 1;                     // ... on a hub of this length
  std::vector<std::string> variants;  // empty: all
  double box_margin = 0.1;
  int threads = 0;
  std::size_t max_vertices = 50'000'000;
  bool lemma4 = false;      // brute-force Lemma 4 after 1b
  bool components = false;  // per-component segment and point counts
};

void add_stage_variants_command(CLI::App& app, int& exit_code);
int run_stage_variants(const StageVariantsOptions& options);

}  // namespace sharpmesh::bench
