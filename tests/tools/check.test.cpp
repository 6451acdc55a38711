// `sharpmesh check INPUT PREFIX`, run as a child process: exit 0 for a valid mesh, 1 for
// each kind of corruption (caught by the right check, as the --json report says), 2 for
// unreadable files (naming the file and the line) and bad usage.
#include "sharpmesh/io/tet_mesh.hpp"
#include "sharpmesh/io/write_tetgen.hpp"
#include "tests/io/check_fixture.hpp"

#include "tests/tools/tool_runner.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace sharpmesh::tool_test;
using check_test::grid_id;
using check_test::kuhn_grid;
using sharpmesh::TetMesh;

namespace {

// The input .poly and a mesh written with write_tetgen under PREFIX = scratch()/name.
std::string poly() {
  const fs::path p = scratch() / "cube_square.poly";
  if (!fs::exists(p)) write_file(p, check_test::kCubeWithSquarePoly);
  return p.string();
}
std::string write_mesh(const TetMesh& m, const std::string& name) {
  const std::string prefix = (scratch() / name).string();
  sharpmesh::write_tetgen(m, prefix);
  return prefix;
}

Result check_json(const std::string& input, const std::string& prefix) {
  return run("check " + quote(input) + " " + quote(prefix) + " --json");
}

}  // namespace

TEST_CASE("a valid mesh: exit 0, a summary, or one JSON line with --json") {
  const std::string prefix = write_mesh(kuhn_grid(4), "grid");
  Result r = run("check " + quote(poly()) + " " + quote(prefix));
  CHECK(r.code == 0);
  CHECK(r.err == "");
  CHECK(contains(r.out, "(a) triangulation of the convex hull: ok"));
  CHECK(contains(r.out, "(b) Delaunay: ok"));
  CHECK(contains(r.out, "(c) conformity to the input: ok"));
  CHECK(contains(r.out, "result: valid"));

  r = check_json(poly(), prefix);
  CHECK(r.code == 0);
  const std::string j = r.last_line();
  CHECK(j.rfind("{\"valid\":true,\"counts\":{\"vertices\":125,\"tets\":384,", 0) == 0);
  CHECK(j.back() == '}');
  CHECK(contains(j, "\"kappa\":2,"));

  // PREFIX may name one of the files; --kappa sets the quality threshold; -q prints nothing.
  r = run("check " + quote(poly()) + " " + quote(prefix + ".ele") + " --json --kappa 0.5");
  CHECK(r.code == 0);
  CHECK(contains(r.last_line(), "\"above_kappa\":{\"count\":384,"));
  r = run("-q check " + quote(poly()) + " " + quote(prefix));
  CHECK(r.code == 0);
  CHECK(r.out == "");
}

TEST_CASE("each corruption exits 1, caught by the check it breaks") {
  struct Case {
    const char* name;
    TetMesh mesh;
    const char* failing;  // the section that must fail
  };
  std::vector<Case> cases;
  {
    TetMesh m = kuhn_grid(4);  // swapped coordinates
    std::swap(m.points[grid_id(4, 2, 2, 2)], m.points[grid_id(4, 0, 0, 0)]);
    cases.push_back({"swapped", m, "\"triangulation\":{\"passed\":false"});
  }
  {
    TetMesh m = kuhn_grid(4);  // a dropped tet
    m.tets.erase(m.tets.begin() + 100);
    cases.push_back({"dropped", m, "\"triangulation\":{\"passed\":false"});
  }
  {
    TetMesh m = kuhn_grid(4);  // a Steiner point moved off its face
    m.points[grid_id(4, 2, 2, 2)].z() += 1e-9;
    cases.push_back({"moved", m, "\"conformity\":{\"passed\":false"});
  }
  for (const auto& c : cases) {
    CAPTURE(c.name);
    const Result r = check_json(poly(), write_mesh(c.mesh, c.name));
    CHECK(r.code == 1);
    CHECK(contains(r.last_line(), "{\"valid\":false,"));
    CHECK(contains(r.last_line(), c.failing));
  }

  // A 2-3 flip in the Delaunay mesh of 5 points in convex position: valid triangulation,
  // not Delaunay.
  const fs::path points = scratch() / "bipyramid.node";
  write_file(points, "5 3 0 0\n1 0 0 0\n2 1 0 0\n3 0 1 0\n4 0.3 0.3 1\n5 0.3 0.3 -1\n");
  TetMesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.3, 1}, {0.3, 0.3, -1}};
  m.tets = {{0, 1, 2, 3}, {0, 2, 1, 4}};
  CHECK(check_json(points.string(), write_mesh(m, "two")).code == 0);
  m.tets = {{3, 4, 1, 0}, {3, 4, 2, 1}, {3, 4, 0, 2}};
  const Result r = check_json(points.string(), write_mesh(m, "three"));
  CHECK(r.code == 1);
  CHECK(contains(r.last_line(), "\"triangulation\":{\"passed\":true"));
  CHECK(contains(r.last_line(), "\"delaunay\":{\"passed\":false,\"violations\":{\"count\":3,"));
  CHECK(contains(r.last_line(), "\"conformity\":{\"passed\":true"));
}

TEST_CASE("unreadable input: exit 2 naming the file and the line") {
  const std::string prefix = write_mesh(kuhn_grid(4), "trunc");
  std::string ele = slurp(prefix + ".ele");
  ele.resize(ele.size() / 2);  // cut in the middle of a line
  ele = ele.substr(0, ele.rfind('\n') + 1);
  const int lines = static_cast<int>(std::count(ele.begin(), ele.end(), '\n'));
  write_file(prefix + ".ele", ele);
  Result r = check_json(poly(), prefix);
  CHECK(r.code == 2);
  CHECK(r.out == "");
  CHECK_MESSAGE(contains(r.err, prefix + ".ele:" + std::to_string(lines) +
                                    ": unexpected end of file, expected tetrahedron "),
                r.err);

  r = check_json(poly(), (scratch() / "nothing").string());
  CHECK(r.code == 2);
  CHECK(contains(r.err, "nothing.node: cannot open file"));

  const std::string good = write_mesh(kuhn_grid(4), "good");
  r = check_json((scratch() / "missing.poly").string(), good);
  CHECK(r.code == 2);
  CHECK(contains(r.err, "missing.poly"));

  std::string node = slurp(good + ".node");
  node.replace(node.find("\n1 0 0 0"), 8, "\n1 0 x 0");
  write_file(good + ".node", node);
  r = check_json(poly(), good);
  CHECK(r.code == 2);
  CHECK(contains(r.err, good + ".node:2: expected a node coordinate (a finite number), found 'x'"));

  r = run("check " + quote(poly()) + " " + quote(good) + " --kappa 0");
  CHECK(r.code == 2);
  r = run("check " + quote(poly()));
  CHECK(r.code == 2);
}

TEST_CASE("TetGen's own output (Debian tetgen -pq): (a) and (c) hold"
          * doctest::test_suite("needs:tetgen")) {
  struct Case {
    const char* input;
    const char* switches;
  };
  for (const Case c : {Case{"cube.poly", "-pq"}, Case{"pyramid.poly", "-pqa0.005"}}) {
    const std::string stem = std::string(c.input).substr(0, std::string(c.input).rfind('.'));
    CAPTURE(c.input);
    const fs::path dir = scratch() / (std::string("tg-") + c.input);
    fs::create_directories(dir);
    const std::string input = input_file(stem);
    fs::copy_file(input, dir / c.input);
    const std::string cmd = "cd " + quote(dir.string()) + " && tetgen " + c.switches + " " +
                            c.input + " >/dev/null 2>&1";
    REQUIRE(std::system(cmd.c_str()) == 0);
    const Result r = check_json(input, (dir / (stem + ".1")).string());
    CHECK((r.code == 0 || r.code == 1));
    CHECK(contains(r.last_line(), "\"triangulation\":{\"passed\":true"));
    CHECK(contains(r.last_line(), "\"conformity\":{\"passed\":true"));
    // (b) holds exactly when the exit code is 0 (TetGen's meshes are constrained Delaunay).
    CHECK(contains(r.last_line(), "\"delaunay\":{\"passed\":true") == (r.code == 0));
  }
}

TEST_CASE("a face planar only within the input tolerance: sharpmesh's mesh of it passes check") {
  // A unit cube whose top quad has one corner raised by 1e-7 (accepted: the planarity
  // tolerance is 1e-5 of the diagonal). Steiner points on the top face lie on one plane,
  // up to ~1e-7 off the quad's two triangles: far beyond the rounding tolerance, within
  // the face's own band, which check adds to its tolerance for that face.
  const fs::path p = scratch() / "bent_cube.poly";
  write_file(p,
             "8 3 0 0\n"
             "1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n"
             "5 0 0 1\n6 1 0 1\n7 1 1 1.0000001\n8 0 1 1\n"
             "6 0\n"
             "1\n4 1 2 3 4\n1\n4 5 6 7 8\n1\n4 1 2 6 5\n"
             "1\n4 2 3 7 6\n1\n4 3 4 8 7\n1\n4 4 1 5 8\n"
             "0\n0\n");
  const std::string prefix = (scratch() / "bent_cube").string();
  const Result m = run("-q mesh " + quote(p.string()) + " -o " + quote(prefix) + " --kappa 2");
  INFO(m.err);
  REQUIRE(m.code == 0);
  const Result r = check_json(p.string(), prefix);
  INFO(r.last_line());
  CHECK(r.code == 0);
  CHECK(contains(r.last_line(), "\"conformity\":{\"passed\":true"));
  CHECK(contains(r.last_line(), "\"uncovered_faces\":{\"count\":0"));
  CHECK(contains(r.last_line(), "\"crossing_edges\":{\"count\":0"));
}
