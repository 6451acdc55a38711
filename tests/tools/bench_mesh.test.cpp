// `sharpmesh-bench mesh` (tools/bench/mesh_command.cpp): sharpmesh and Debian's tetgen on
// the inputs of a corpus directory in one run, both results checked by `sharpmesh check`, one JSON line per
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

// A corpus directory for the benchmark (it meshes CORPUS_DIR/generated/*.poly and
// CORPUS_DIR/real/*) holding the generated input `name` only.
std::string corpus_of(const std::string& name) {
  const fs::path dir = scratch() / ("corpus-" + name);
  fs::create_directories(dir / "generated");
  fs::copy_file(input_file(name), dir / "generated" / (name + ".poly"),
                fs::copy_options::overwrite_existing);
  return dir.string();
}

// sharpmesh (and, with `tetgen`, Debian's tetgen) on lshape_hole at kappa 2 and 4.
void check_bench_mesh(bool tetgen) {
  const fs::path json = scratch() / (tetgen ? "bench-tetgen.jsonl" : "bench.jsonl");
  const Result r = run_bench("mesh " + quote(corpus_of("lshape_hole")) +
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

}  // namespace

TEST_CASE("bench mesh: sharpmesh on a generated input, checked, one JSON line each") {
  check_bench_mesh(false);
}

TEST_CASE("bench mesh: sharpmesh and tetgen on a generated input, one JSON line each"
          * doctest::test_suite("needs:tetgen")) {
  check_bench_mesh(true);
}

TEST_CASE("bench mesh: a timeout is recorded as such, not as a result") {
  const fs::path json = scratch() / "bench-timeout.jsonl";
  const Result r = run_bench("mesh " + quote(corpus_of("multiwheel")) +
                             " --files generated/multiwheel.poly --kappa 2 --timeout 1 --no-tetgen --tool " +
                             quote(SHARPMESH_TOOL) + " --json " + quote(json.string()));
  INFO(r.err);
  REQUIRE(r.code == 0);
  const std::vector<std::string> rows = lines_of(slurp(json));
  REQUIRE(rows.size() == 1u);
  CHECK(contains(rows[0], "\"terminated\":\"timeout\""));
  CHECK(contains(rows[0], "\"engine\":\"sharpmesh\""));
}
