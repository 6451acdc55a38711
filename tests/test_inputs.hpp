// The inputs the tests mesh, and the optional resources some tests need.
//
// Synthetic inputs ("cube", "wheel12", "cube_slit2deg", ...: every name of
// gen::example_names()) are made by the project's own generators (tools/gen/), so a clone
// of the repository tests itself. Third-party files ("real/example.poly", ...) come from
// the corpus directory of the CMake cache variable SHARPMESH_CORPUS_DIR; they are never
// part of the repository.
//
// A test case that needs an optional resource says so with a doctest suite named
// "needs:<resource>" (corpus, gmsh, meshio, vtk, tetgen):
//
//   TEST_CASE("every real input builds" * doctest::test_suite("needs:corpus")) { ... }
//
// tests/CMakeLists.txt registers such cases as their own ctest test
// (`<unit>/needs:<resource>`), and the test main (tests/test_main.cpp) reports it as
// skipped (exit code 77, ctest's SKIP_RETURN_CODE) where the resource is missing: never
// failed, never silently passed. Every other case runs everywhere.
#pragma once

#include "sharpmesh/modules/plc.hpp"
#include "sharpmesh/modules/plc_input.hpp"

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace sharpmesh::test {

// The corpus directory (SHARPMESH_CORPUS_DIR) if it holds the third-party inputs.
std::optional<std::string> corpus_dir();

// Path of a corpus file ("real/example.poly"); throws std::runtime_error if the corpus is
// absent (only test cases in the needs:corpus suite may call it).
std::string corpus_path(std::string_view relative);

// The raw input `name`: a generator name (gen::example) or "real/<file>" (read from the
// corpus with read_input).
PlcInput test_input(std::string_view name);

// test_input(name) built into a Plc with the given box margin.
Plc test_plc(std::string_view name, double box_margin = 0.1);

// A file holding input `name`: a generated input written as TetGen .poly (the validated
// PLC, as `sharpmesh gen NAME` writes it) into this process's scratch directory, once; a
// corpus input's own path.
std::string input_file(std::string_view name);

// This process's scratch directory (one per test executable: the pid tells them apart),
// created on first use and removed at exit.
const std::filesystem::path& scratch_dir();

// Whether optional resource `name` (corpus, gmsh, meshio, vtk, tetgen) is present, and
// if not, why (for the skip message).
struct Availability {
  bool present = false;
  std::string why_not;
};
Availability resource(std::string_view name);

// A Python interpreter that can import `module` (Debian's python3-* packages live in the
// system interpreter, which another python3 on PATH may hide).
std::optional<std::string> python_with(std::string_view module);

}  // namespace sharpmesh::test
