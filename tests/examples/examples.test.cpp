// Every example program of examples/ runs on generated inputs and writes a mesh that
// `sharpmesh check` (the independent validator, from the files alone) finds valid:
// a triangulation, Delaunay, conforming to the input.
#include "tests/test_inputs.hpp"
#include "tests/tools/tool_runner.hpp"

#include <doctest/doctest.h>

#include <string>

using namespace sharpmesh::tool_test;

namespace {

// Runs example `name` on generated input `input`, then `sharpmesh check` on its output;
// returns the example's stdout.
std::string run_example(const std::string& name, const std::string& input) {
  CAPTURE(name);
  CAPTURE(input);
  const std::string in = input_file(input);
  const std::string prefix = (scratch() / (name + "-" + input)).string();
  const Result r =
      run_program(std::string(SHARPMESH_EXAMPLE_DIR) + "/example_" + name, quote(in) + " " + quote(prefix));
  INFO("stdout: " << r.out);
  INFO("stderr: " << r.err);
  REQUIRE(r.code == 0);
  CHECK(r.err.empty());
  const Result c = run("check " + quote(in) + " " + quote(prefix));
  INFO("check: " << c.out << c.err);
  CHECK(c.code == 0);
  return r.out;
}

}  // namespace

TEST_CASE("example no_collar: 2c with policy none and 2c left out both conform") {
  const std::string out = run_example("no_collar", "cube");
  CHECK(contains(out, "2c with no collar:"));
  CHECK(contains(out, "2c left out:"));
  CHECK(!contains(out, "NOT conforming"));
}

TEST_CASE("example halves: split into 4 and into 2, both conforming") {
  const std::string out = run_example("halves", "pyramid");
  CHECK(contains(out, "split into 4:"));
  CHECK(contains(out, "split into 2:"));
  CHECK(!contains(out, "NOT conforming"));
}

TEST_CASE("example custom_stage: the thirds pass runs between 2a and 2b") {
  const std::string out = run_example("custom_stage", "pyramid");
  CHECK(contains(out, "2a "));
  CHECK(contains(out, "thirds "));
  CHECK(out.find("2a ") < out.find("thirds "));
  CHECK(out.find("thirds ") < out.find("2b "));
  CHECK(contains(out, "conforming"));
}

TEST_CASE("example custom_step3: Step 3 without the tetrahedra level conforms with fewer points") {
  const std::string out = run_example("custom_step3", "pyramid");
  CHECK(contains(out, "3 (conforming only)"));
  CHECK(!contains(out, "NOT conforming"));
}
