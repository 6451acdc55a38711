// `sharpmesh check INPUT PREFIX`, run as a child process: exit 0 for a valid mesh, 1 for
// each kind of corruption (caught by the right check, as the --json report says), 2 for
// unreadable files (naming the file and the line) and bad usage. Domain meshes (`sharpmesh
// mesh --drop-exterior`) of convex and non-convex inputs pass as domains, and their
// corruptions fail with the right offender.
#include "sharpmesh/io/read_tetgen_mesh.hpp"
#include "sharpmesh/io/tet_mesh.hpp"
#include "sharpmesh/io/write_tetgen.hpp"
#include "tests/io/check_fixture.hpp"

#include "tests/tools/tool_runner.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <map>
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
    const std::string name = c.name;
    CAPTURE(name);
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

// ---- domain meshes ----

namespace {

// A hand-written input (check_fixture.hpp) as a file in the scratch directory.
std::string poly_file(const std::string& name, const std::string& text) {
  const fs::path p = scratch() / (name + ".poly");
  if (!fs::exists(p)) write_file(p, text);
  return p.string();
}

// `sharpmesh mesh INPUT -o scratch()/PREFIX`, once per prefix: the domain's tets
// (--drop-exterior), or all tets of the enclosing box (the default, or --keep-box where
// the tool has it, the domain being its default then).
std::string mesh_of(const std::string& input, const std::string& prefix, bool drop) {
  const std::string out = (scratch() / prefix).string();
  if (!fs::exists(out + ".ele")) {
    static const bool keep_box = contains(run("mesh --help").out, "--keep-box");
    const std::string which = drop ? " --drop-exterior" : keep_box ? " --keep-box" : "";
    const Result m = run("-q mesh " + quote(input) + which + " -o " + quote(out));
    INFO(m.err);
    REQUIRE(m.code == 0);
  }
  return out;
}

// The vertices of m's boundary triangles (in one tet).
std::vector<char> boundary_vertices(const TetMesh& m) {
  std::map<std::array<std::uint32_t, 3>, int> count;
  for (const auto& t : m.tets)
    for (int k = 0; k < 4; ++k) {
      std::array<std::uint32_t, 3> f{};
      for (int i = 0, j = 0; i < 4; ++i)
        if (i != k) f[j++] = t[i];
      std::sort(f.begin(), f.end());
      ++count[f];
    }
  std::vector<char> on(m.points.size(), 0);
  for (const auto& [f, n] : count)
    if (n == 1)
      for (auto v : f) on[v] = 1;
  return on;
}

// Points and tets only (a corrupted mesh's other arrays would not match its tets).
TetMesh plain(const TetMesh& m) {
  TetMesh out;
  out.points = m.points;
  out.tets = m.tets;
  return out;
}

std::string lshape() { return poly_file("lshape", check_test::lshape_poly(4)); }
std::string nested_hole() { return poly_file("nested_hole", check_test::nested_cubes_poly(4, true)); }

}  // namespace

TEST_CASE("domain meshes (mesh --drop-exterior) pass check: convex ones as hulls or domains, non-convex as domains") {
  struct Case {
    std::string name, input;
    bool convex;
  };
  const std::vector<Case> cases = {{"pyramid", input_file("pyramid"), true},
                                   {"cube", input_file("cube"), true},
                                   {"nested_cubes", input_file("nested_cubes"), true},
                                   {"tjunction", input_file("tjunction"), true},
                                   {"lshape", lshape(), false},
                                   {"nested_hole", nested_hole(), false}};
  for (const Case& c : cases) {
    CAPTURE(c.name);
    const std::string prefix = mesh_of(c.input, "dom_" + c.name, true);
    Result r = check_json(c.input, prefix);
    INFO(r.last_line());
    CHECK(r.code == 0);
    CHECK(contains(r.last_line(), c.convex ? "\"triangulation\":{\"passed\":true,\"covers\":\"hull\""
                                           : "\"triangulation\":{\"passed\":true,\"covers\":\"domain\""));
    r = run("check " + quote(c.input) + " " + quote(prefix) + " --json --domain");
    INFO(r.last_line());
    CHECK(r.code == 0);
    CHECK(contains(r.last_line(), "\"triangulation\":{\"passed\":true,\"covers\":\"domain\""));
    CHECK(contains(r.last_line(), "\"spheres_tested\":true,\"sphere_violations\":{\"count\":0,"));
    CHECK(contains(r.last_line(), "\"conformity\":{\"passed\":true"));
    if (c.name == "nested_hole") CHECK(contains(r.last_line(), "\"cavities\":1,"));
  }
  const Result text = run("check " + quote(lshape()) + " " + quote(mesh_of(lshape(), "dom_lshape", true)));
  CHECK(contains(text.out, "(a) triangulation of a domain bounded by input faces: ok"));
  CHECK(contains(text.out, "every tet's circumsphere against every vertex: 0 vertices inside"));
  // The full mesh of the box is a hull, and not a domain of the input.
  const std::string full = mesh_of(lshape(), "full_lshape", false);
  CHECK(run("check " + quote(lshape()) + " " + quote(full)).code == 0);
  const Result as_domain = run("check " + quote(lshape()) + " " + quote(full) + " --json --domain");
  CHECK(as_domain.code == 1);
  CHECK(!contains(as_domain.last_line(), "\"boundary_off_faces\":{\"count\":0,"));
  // An L-shaped domain as a hull fails with reflex edges; both flags at once are refused.
  const Result as_hull = run("check " + quote(lshape()) + " " + quote(mesh_of(lshape(), "dom_lshape", true)) + " --json --hull");
  CHECK(as_hull.code == 1);
  CHECK(contains(as_hull.last_line(), "\"triangulation\":{\"passed\":false,\"covers\":\"hull\""));
  CHECK(!contains(as_hull.last_line(), "\"reflex_boundary_edges\":{\"count\":0,"));
  CHECK(run("check " + quote(lshape()) + " " + quote(full) + " --hull --domain").code == 2);
}

TEST_CASE("broken domain meshes exit 1 with the right offender") {
  const std::string input = lshape();
  const TetMesh dom = plain(sharpmesh::read_tetgen_mesh(mesh_of(input, "dom_lshape", true)).mesh);
  // The tet with the fewest boundary vertices (none where the mesh has a middle).
  const auto on = boundary_vertices(dom);
  const auto boundary_count = [&](const auto& t) { return std::count_if(t.begin(), t.end(), [&](auto v) { return on[v] != 0; }); };
  const auto middle = std::min_element(dom.tets.begin(), dom.tets.end(), [&](const auto& a, const auto& b) {
    return boundary_count(a) < boundary_count(b);
  });
  REQUIRE(middle != dom.tets.end());
  const bool inner = boundary_count(*middle) == 0;
  struct Case {
    const char* name;
    TetMesh mesh;
    const char* input;
    std::vector<const char*> report;       // in the JSON line
    std::vector<const char*> absent = {};  // not in it
  };
  std::vector<Case> cases;
  {
    TetMesh m = dom;
    m.tets.erase(m.tets.begin() + (middle - dom.tets.begin()));
    // The triangles it shared are boundary triangles on no face: a cavity in the middle.
    if (inner)
      cases.push_back({"removed", m, "lshape",
                       {"\"covers\":\"domain\"", "\"boundary_off_faces\":{\"count\":4,", "\"cavities_without_holes\":{\"count\":1,"}});
    else
      cases.push_back({"removed", m, "lshape", {"\"covers\":\"domain\"", "\"boundary_off_faces\":{\"count\":"}});
    CHECK(!contains(check_json(input, write_mesh(m, "removed_count")).last_line(), "\"boundary_off_faces\":{\"count\":0,"));
  }
  {
    TetMesh m = dom;
    m.tets.push_back(*middle);
    // Its triangles in three tets, or (on the boundary) in two on the same side.
    cases.push_back({"duplicated", m, "lshape", {"\"triangulation\":{\"passed\":false,\"covers\":\"domain\""},
                     {"\"overshared_triangles\":{\"count\":0,\"first\":[]},\"same_side_triangles\":{\"count\":0,"}});
  }
  {
    // The full mesh's tets of the domain (region attribute 1) and one exterior tet
    // (attribute 0) against them.
    const TetMesh full = sharpmesh::read_tetgen_mesh(mesh_of(input, "full_lshape", false)).mesh;
    REQUIRE(full.tet_region.size() == full.tets.size());
    std::map<std::array<std::uint32_t, 3>, int> domain_faces;
    for (std::size_t i = 0; i < full.tets.size(); ++i)
      if (full.tet_region[i] == 1)
        for (int k = 0; k < 4; ++k) {
          std::array<std::uint32_t, 3> f{};
          for (int a = 0, j = 0; a < 4; ++a)
            if (a != k) f[j++] = full.tets[i][a];
          std::sort(f.begin(), f.end());
          ++domain_faces[f];
        }
    std::size_t index = 0;
    bool added = false;
    const TetMesh m = check_test::keep_tets(full, [&](const TetMesh&, const auto& t) {
      const int region = full.tet_region[index++];
      if (region == 1) return true;
      if (added || region != 0) return false;
      for (int k = 0; k < 4; ++k) {
        std::array<std::uint32_t, 3> f{};
        for (int a = 0, j = 0; a < 4; ++a)
          if (a != k) f[j++] = t[a];
        std::sort(f.begin(), f.end());
        if (domain_faces.count(f)) return added = true;
      }
      return false;
    });
    REQUIRE(added);
    cases.push_back({"exterior", m, "lshape", {"\"covers\":\"domain\"", "\"boundary_off_faces\":{\"count\":3,"}});
  }
  {
    // A vertex of one arm inside the circumspheres of the other arm's tets across the
    // notch (tests/io/mesh_check.test.cpp): (a) and (c) hold, the mesh is not Delaunay.
    TetMesh m = check_test::kuhn_lshape(4);
    REQUIRE(check_test::insert_vertex(m, {1.95, 2.1, 1.5}) != ~std::uint32_t(0));
    cases.push_back({"inserted", m, "lshape",
                     {"\"triangulation\":{\"passed\":true,\"covers\":\"domain\"", "\"delaunay\":{\"passed\":false,",
                      "\"conformity\":{\"passed\":true"}});
  }
  {
    // The hole of nested_hole meshed: a convex mesh, valid as a hull; with --domain the
    // hole point is inside a tet.
    const TetMesh full = sharpmesh::read_tetgen_mesh(mesh_of(nested_hole(), "full_nested_hole", false)).mesh;
    std::size_t index = 0;
    const TetMesh m = check_test::keep_tets(full, [&](const TetMesh&, const auto&) {
      return full.tet_region[index++] != 0;  // the shell (1) and the hole (-1)
    });
    cases.push_back({"filled", m, "nested_hole", {"\"covers\":\"domain\"", "\"filled_holes\":{\"count\":1,\"first\":[[0]]}"}});
    CHECK(check_json(nested_hole(), write_mesh(m, "filled_hull")).code == 0);
  }
  for (const auto& c : cases) {
    const std::string name = c.name;
    CAPTURE(name);
    const std::string in = std::string(c.input) == "lshape" ? input : nested_hole();
    const Result r = run("check " + quote(in) + " " + quote(write_mesh(c.mesh, std::string("broken_") + c.name)) +
                         " --json --domain");
    INFO(r.last_line());
    CHECK(r.code == 1);
    for (const char* part : c.report) CHECK_MESSAGE(contains(r.last_line(), part), part);
    for (const char* part : c.absent) CHECK_MESSAGE(!contains(r.last_line(), part), part);
  }
  // Broken as they are, the automatic choice takes the domain for the non-convex ones.
  const Result r = check_json(input, write_mesh(cases[0].mesh, "broken_removed_auto"));
  CHECK(r.code == 1);
  CHECK(contains(r.last_line(), "\"triangulation\":{\"passed\":false,\"covers\":\"domain\""));
}

TEST_CASE("TetGen's -p mesh of a non-convex input: (a, domain) and (c) hold"
          * doctest::test_suite("needs:tetgen")) {
  const fs::path dir = scratch() / "tg-lshape";
  fs::create_directories(dir);
  fs::copy_file(lshape(), dir / "lshape.poly", fs::copy_options::overwrite_existing);
  REQUIRE(std::system(("cd " + quote(dir.string()) + " && tetgen -pqa0.05 lshape.poly >/dev/null 2>&1").c_str()) == 0);
  const Result r = check_json(lshape(), (dir / "lshape.1").string());
  INFO(r.last_line());
  CHECK((r.code == 0 || r.code == 1));
  CHECK(contains(r.last_line(), "\"triangulation\":{\"passed\":true,\"covers\":\"domain\""));
  CHECK(contains(r.last_line(), "\"conformity\":{\"passed\":true"));
  CHECK(contains(r.last_line(), "\"delaunay\":{\"passed\":true") == (r.code == 0));
}
