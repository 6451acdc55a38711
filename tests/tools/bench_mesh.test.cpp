// `sharpmesh-bench mesh` (tools/bench/mesh_command.cpp): sharpmesh and Debian's tetgen on
// corpus inputs in one run, both results checked by `sharpmesh check`, one JSON line per
// (input, kappa, engine).
#include "tests/tools/tool_runner.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

using namespace sharpmesh::tool_test;

namespace {

Result run_bench(const std::string& args) { return run_program(SHARPMESH_BENCH, args); }

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) out.push_back(l);
  return out;
}

bool tetgen_available() { return std::system("command -v tetgen >/dev/null 2>&1") == 0; }

}  // namespace

TEST_CASE("bench mesh: sharpmesh (and tetgen) on a corpus input, checked, one JSON line each") {
  const fs::path json = scratch() / "bench.jsonl";
  const bool tetgen = tetgen_available();
  const Result r = run_bench("mesh " + quote(SHARPMESH_CORPUS_DIR) +
                             " --files generated/lshape_hole.poly --kappa 2,4 --timeout 120 " +
                             std::string(tetgen ? "" : "--no-tetgen ") + "--tool " +
                             quote(SHARPMESH_TOOL) + " --json " + quote(json.string()));
  INFO(r.err);
  REQUIRE(r.code == 0);
  const std::vector<std::string> rows = lines_of(slurp(json));
  REQUIRE(rows.size() == (tetgen ? 4u : 2u));
  int sharpmesh_rows = 0, tetgen_rows = 0;
  for (const std::string& row : rows) {
    CAPTURE(row);
    CHECK(contains(row, "\"input\":\"generated/lshape_hole.poly\""));
    if (contains(row, "\"engine\":\"sharpmesh\"")) {
      ++sharpmesh_rows;
      // sharpmesh's result terminates, conforms and is Delaunay: check passes.
      CHECK(contains(row, "\"terminated\":\"yes\""));
      CHECK(contains(row, "\"valid\":true"));
      CHECK(contains(row, "\"delaunay_passed\":true"));
      CHECK(contains(row, "\"conformity_passed\":true"));
      CHECK(contains(row, "\"non_delaunay_triangles\":0"));
      CHECK(contains(row, "\"step3_rate_vs_tetgen\""));
    } else if (contains(row, "\"engine\":\"tetgen\"")) {
      ++tetgen_rows;
      CHECK(contains(row, "\"terminated\":\"yes\""));
    }
  }
  CHECK(sharpmesh_rows == 2);
  CHECK(tetgen_rows == (tetgen ? 2 : 0));
  // The table on stdout names both kappas.
  CHECK(contains(r.out, "lshape_hole"));
}

TEST_CASE("bench mesh: a timeout is recorded as such, not as a result") {
  const fs::path json = scratch() / "bench-timeout.jsonl";
  const Result r = run_bench("mesh " + quote(SHARPMESH_CORPUS_DIR) +
                             " --files generated/multiwheel.poly --kappa 2 --timeout 1 --no-tetgen --tool " +
                             quote(SHARPMESH_TOOL) + " --json " + quote(json.string()));
  INFO(r.err);
  REQUIRE(r.code == 0);
  const std::vector<std::string> rows = lines_of(slurp(json));
  REQUIRE(rows.size() == 1u);
  CHECK(contains(rows[0], "\"terminated\":\"timeout\""));
  CHECK(contains(rows[0], "\"engine\":\"sharpmesh\""));
}
