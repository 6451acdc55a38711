// `sharpmesh-bench size` (tools/bench/size_command.cpp): sharpmesh's and TetGen's mesh size
// and shape on the generated inputs, side by side, one JSON line per (input, engine), then
// a table and the paper's Table 1 beside the multiwheel run.
#include "tests/tools/tool_runner.hpp"

#include <doctest/doctest.h>

#include <regex>
#include <sstream>
#include <string>
#include <vector>

using namespace sharpmesh::tool_test;

namespace {

Result run_bench(const std::string& args) { return run_program(SHARPMESH_BENCH, args); }

// The JSON lines of the benchmark's stdout (the table follows them).
std::vector<std::string> json_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);)
    if (!l.empty() && l.front() == '{') out.push_back(l);
  return out;
}

// `"key":` followed by a number (not null).
bool has_number(const std::string& row, const std::string& key) {
  return std::regex_search(row, std::regex("\"" + key + "\":-?[0-9]"));
}

// The common fields of every row that produced a mesh.
void check_result_row(const std::string& row) {
  CAPTURE(row);
  CHECK(contains(row, "\"bench\":\"size\""));
  CHECK(contains(row, "\"terminated\":\"yes\""));
  CHECK(contains(row, "\"exit_code\":0"));
  for (const char* key : {"wall_seconds", "cpu_seconds", "peak_rss_mb", "vertices", "tets", "input_diagonal",
                          "min_dihedral_deg", "max_dihedral_deg", "tets_below_1deg", "tets_below_5deg",
                          "tets_below_10deg", "tets_tiny_volume", "worst_ratio"})
    CHECK_MESSAGE(has_number(row, key), key);
  CHECK(contains(row, "\"check\":{\"terminated\":\"yes\""));
  // The child's own peak, traced (ptrace) where allowed.
  CHECK(std::regex_search(row, std::regex("\"peak_rss_source\":\"(VmHWM|ru_maxrss)")));
}

std::string common_args() { return "--tool " + quote(SHARPMESH_TOOL) + " --timeout 120"; }

}  // namespace

TEST_CASE("bench size: sharpmesh on cube and pyramid, measured and checked, one JSON line each") {
  const fs::path json = scratch() / "size.jsonl";
  const Result r = run_bench("size --names cube,pyramid --no-tetgen " + common_args() + " --json " + quote(json.string()));
  INFO(r.err);
  INFO(r.out);
  REQUIRE(r.code == 0);
  const std::vector<std::string> rows = json_lines(r.out);
  REQUIRE(rows.size() == 2u);
  CHECK(json_lines(slurp(json)) == rows);
  CHECK(contains(rows[0], "\"input\":\"cube\""));
  CHECK(contains(rows[1], "\"input\":\"pyramid\""));
  for (const std::string& row : rows) {
    CAPTURE(row);
    CHECK(contains(row, "\"engine\":\"sharpmesh\""));
    CHECK(contains(row, "\"source\":\"generated\""));
    CHECK(contains(row, "\"kappa\":2"));
    check_result_row(row);
    // sharpmesh's mesh is conforming Delaunay: check passes.
    CHECK(contains(row, "\"check_passed\":true"));
    CHECK(contains(row, "\"delaunay_passed\":true"));
    // Its per-stage vertex counts: the cube and the pyramid have no small angle, so
    // sharpmesh runs Step 3 right after Step 0.
    for (const char* stage : {"0", "3"})
      CHECK_MESSAGE(std::regex_search(row, std::regex(std::string("\\{\"stage\":\"") + stage +
                                                      "\",\"completed\":true,\"vertices\":[0-9]")),
                    stage);
    CHECK(contains(row, "\"counts_source\":\"stats"));
  }
  // The table, and the Table 1 section without a multiwheel run.
  CHECK(contains(r.out, "| input | sharpmesh vertices / tets | min dihedral |"));
  CHECK(contains(r.out, "| cube | "));
  CHECK(contains(r.out, "| pyramid | "));
  CHECK(contains(r.out, "(multiwheel not run)"));
}

TEST_CASE("bench size: sharpmesh and tetgen side by side" * doctest::test_suite("needs:tetgen")) {
  const Result r = run_bench("size --names cube,pyramid " + common_args());
  INFO(r.err);
  INFO(r.out);
  REQUIRE(r.code == 0);
  const std::vector<std::string> rows = json_lines(r.out);
  REQUIRE(rows.size() == 4u);
  int tetgen_rows = 0;
  for (const std::string& row : rows) {
    CAPTURE(row);
    check_result_row(row);
    if (contains(row, "\"engine\":\"tetgen\"")) {
      ++tetgen_rows;
      CHECK(contains(row, "\"command\":\""));
      CHECK(contains(row, " -pq2 "));
      CHECK(contains(row, "\"counts_source\":\".1.node/.1.ele headers\""));
      // Its check ran; whether TetGen's constrained mesh passes is recorded, not required.
      CHECK(std::regex_search(row, std::regex("\"check_passed\":(true|false)")));
    } else {
      CHECK(contains(row, "\"engine\":\"sharpmesh\""));
      CHECK(has_number(row, "vertices_vs_tetgen"));
    }
  }
  CHECK(tetgen_rows == 2);
  // One table row per input holds both programs: 7 cells of sharpmesh, 7 of TetGen, the ratio.
  CHECK(contains(r.out, "| TetGen vertices / tets |"));
  CHECK(std::regex_search(r.out, std::regex("\\| cube \\|( [^|]+ \\|){14} [0-9.,]+x \\|")));
  CHECK(std::regex_search(r.out, std::regex("\\| pyramid \\|( [^|]+ \\|){14} [0-9.,]+x \\|")));
}

TEST_CASE("bench size: TetGen's empty domain and its failure are recorded, not fatal" *
          doctest::test_suite("needs:tetgen")) {
  // fan encloses no volume (TetGen's domain is empty); lshape_hole is planar (TetGen
  // aborts). sharpmesh stops after Step 1a (--sharpmesh-args), which keeps this fast.
  const Result r = run_bench("size --names fan,lshape_hole --sharpmesh-args '--until 1a' " + common_args());
  INFO(r.err);
  INFO(r.out);
  REQUIRE(r.code == 0);
  const std::vector<std::string> rows = json_lines(r.out);
  REQUIRE(rows.size() == 4u);
  CHECK(contains(rows[0], "\"engine\":\"sharpmesh\""));
  CHECK(contains(rows[0], " --until 1a\""));
  CHECK(contains(rows[0], "\"stages\":[{\"stage\":\"0\""));
  CHECK_FALSE(contains(rows[0], "\"stage\":\"1b\""));
  CHECK(contains(rows[1], "\"engine\":\"tetgen\""));
  CHECK(contains(rows[1], "\"terminated\":\"yes\""));
  CHECK(contains(rows[1], "\"vertices\":0,\"tets\":0"));
  CHECK(contains(rows[1], "\"note\":\"empty mesh"));
  CHECK(contains(rows[3], "\"input\":\"lshape_hole\",\"source\":\"generated\",\"engine\":\"tetgen\""));
  CHECK(contains(rows[3], "\"terminated\":\"error\""));
  CHECK(std::regex_search(r.out, std::regex("\\| fan \\|( [^|]+ \\|){7} empty \\|")));
}

TEST_CASE("bench size: a timeout is recorded as such, not as a result") {
  const Result r = run_bench("size --names multiwheel --no-tetgen --timeout 1 --tool " + quote(SHARPMESH_TOOL));
  INFO(r.err);
  INFO(r.out);
  REQUIRE(r.code == 0);
  const std::vector<std::string> rows = json_lines(r.out);
  REQUIRE(rows.size() == 1u);
  CAPTURE(rows[0]);
  CHECK(contains(rows[0], "\"input\":\"multiwheel\""));
  CHECK(contains(rows[0], "\"engine\":\"sharpmesh\""));
  CHECK(contains(rows[0], "\"terminated\":\"timeout\""));
  CHECK(contains(rows[0], "\"vertices\":null"));
  CHECK(contains(rows[0], "\"tets\":null"));
  CHECK(contains(rows[0], "\"min_dihedral_deg\":null"));
  CHECK(contains(rows[0], "\"check\":{\"terminated\":\"not run\""));
  // The table says so, and the Table 1 section shows the paper's counts beside none of ours.
  CHECK(contains(r.out, "| multiwheel | timeout ("));
  CHECK(contains(r.out, "| 2b | 105,781 | - |"));
}

TEST_CASE("bench size: bad usage and a missing executable exit 2") {
  CHECK(run_bench("size --names no_such_input --no-tetgen --tool " + quote(SHARPMESH_TOOL)).code == 2);
  CHECK(run_bench("size --names cube --no-tetgen --tool /nonexistent/sharpmesh").code == 2);
  CHECK(run_bench("size --names cube --tetgen /nonexistent/tetgen --tool " + quote(SHARPMESH_TOOL)).code == 2);
}
