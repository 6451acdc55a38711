// `sharpmesh mesh`, run as a child process: outputs, --until, --stats, --snapshots, the
// vertex limit (exit 1 with the partial mesh written), bad input or usage (exit 2), the
// Step 2c/3 options, region ids and --drop-exterior, --check and --figures, and the
// complete pipeline (conformity after Step 3, Theorem 4 in --stats).
#include "tests/tools/tool_runner.hpp"

#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace sharpmesh::tool_test;

namespace {

// The vertex count in a TetGen .node file's header.
long node_count(const fs::path& node) {
  std::istringstream in(slurp(node));
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    return std::stol(line);
  }
  return -1;
}

// Tets per region attribute in a TetGen .ele file written with one attribute column.
std::map<long, long> ele_regions(const fs::path& ele) {
  std::istringstream in(slurp(ele));
  std::string line;
  std::map<long, long> out;
  long n = -1, attrs = 0;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    if (n < 0) {
      long per = 0;
      ls >> n >> per >> attrs;
      continue;
    }
    long id = 0, v = 0, region = 0;
    ls >> id >> v >> v >> v >> v >> region;
    if (attrs == 1) ++out[region];
  }
  return out;
}

// The values of attribute `name` of every element of class `cls` in an SVG text.
std::vector<long> svg_attribute(const std::string& svg, const std::string& cls,
                                const std::string& name) {
  std::vector<long> out;
  const std::regex element("<[a-z]+ class=\"" + cls + "\"[^>]*>");
  const std::regex attribute(" " + name + "=\"([0-9]+)\"");
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), element);
       it != std::sregex_iterator(); ++it) {
    std::smatch m;
    const std::string e = it->str();
    if (std::regex_search(e, m, attribute)) out.push_back(std::stol(m[1].str()));
  }
  return out;
}

bool well_formed_svg(const std::string& svg) {
  return svg.rfind("<?xml", 0) == 0 && contains(svg, "<svg ") && svg.size() > 7 &&
         svg.compare(svg.size() - 7, 7, "</svg>\n") == 0;
}

}  // namespace

TEST_CASE("mesh writes the TetGen files (and the formats asked for) up to the last stage") {
  // Up to 2b: this case is about the outputs, the complete pipeline has its own below.
  const fs::path prefix = scratch() / "pyr";
  const fs::path stats = scratch() / "pyr.json";
  const Result r = run("mesh " + quote(input_file("pyramid")) + " --until 2b -o " +
                       quote(prefix.string()) + " --format vtu,msh --stats " +
                       quote(stats.string()) + " --threads 2");
  CAPTURE(r.err);
  REQUIRE(r.code == 0);
  for (const char* ext : {".node", ".ele", ".face", ".edge", ".vtu", ".msh"})
    CHECK_MESSAGE(fs::exists(prefix.string() + ext), ext);
  const std::string json = slurp(stats);
  for (const char* stage : {"\"0\"", "\"1a\"", "\"1b\"", "\"2a\""})
    CHECK_MESSAGE(contains(json, std::string("\"stage\": ") + stage), stage);
  CHECK(contains(json, "\"completed\": true"));
  CHECK(contains(json, "\"plc\": {\"vertices\": 5, \"segments\": 8, \"faces\": 5}"));
  // The mesh written is the mesh after the last stage (of the domain the pyramid encloses).
  const long n = node_count(prefix.string() + ".node");
  CHECK(contains(json, "\"written\": {\"vertices\": " + std::to_string(n) + ","));
  CHECK(contains(r.out, "stage 2a:"));
}

TEST_CASE("--until stops after the named stage; --snapshots writes a .vtu per stage") {
  const fs::path prefix = scratch() / "until";
  const fs::path snaps = scratch() / "snaps";
  const Result r = run("mesh " + quote(input_file("wheel12")) + " -o " +
                       quote(prefix.string()) + " --until 1a --snapshots " + quote(snaps.string()));
  CAPTURE(r.err);
  REQUIRE(r.code == 0);
  CHECK(fs::exists(snaps / "stage_0.vtu"));
  CHECK(fs::exists(snaps / "stage_1a.vtu"));
  CHECK_FALSE(fs::exists(snaps / "stage_1b.vtu"));
  // wheel12: 30 input points + 26 box points, then 2 per input segment (41).
  CHECK(node_count(prefix.string() + ".node") == 30 + 26 + 82);
}

TEST_CASE("--split-parts 2 (the default) gives fewer vertices after 2a than 4") {
  const fs::path p4 = scratch() / "p4", p2 = scratch() / "p2";
  REQUIRE(
      run("mesh " + quote(input_file("cube")) + " --until 2a -o " + quote(p4.string()) +
          " --split-parts 4")
          .code == 0);
  REQUIRE(run("mesh " + quote(input_file("cube")) + " --until 2a -o " +
              quote(p2.string()) + " --split-parts 2")
              .code == 0);
  CHECK(node_count(p2.string() + ".node") < node_count(p4.string() + ".node"));
}

TEST_CASE("the vertex limit exits 1 with the partial mesh and the stats written") {
  const fs::path prefix = scratch() / "limited";
  const fs::path stats = scratch() / "limited.json";
  const Result r =
      run("mesh " + quote(input_file("pyramid")) + " -o " + quote(prefix.string()) +
          " --strategy paper --max-vertices 60 --stats " + quote(stats.string()));
  CHECK(r.code == 1);
  CHECK(contains(r.err, "stage 1b: vertex limit of 60 vertices reached"));
  REQUIRE(fs::exists(prefix.string() + ".node"));
  CHECK(node_count(prefix.string() + ".node") <= 60);
  const std::string json = slurp(stats);
  CHECK(contains(json, "\"completed\": false"));
  CHECK(contains(json, "vertex limit of 60"));
}

TEST_CASE("bad input and bad usage exit 2 and write nothing") {
  const fs::path prefix = scratch() / "bad";
  const fs::path broken = scratch() / "broken.poly";
  {
    std::ofstream out(broken);
    out << "3 3 0 0\n1 0 0 0\n";
  }
  CHECK(run("mesh " + quote(broken.string()) + " -o " + quote(prefix.string())).code == 2);
  CHECK(
      run("mesh " + quote((scratch() / "missing.poly").string()) + " -o " + quote(prefix.string()))
          .code == 2);
  CHECK(run("mesh " + quote(input_file("cube")) + " --split-parts 3 -o " +
            quote(prefix.string()))
            .code == 2);
  CHECK(run("mesh " + quote(input_file("cube")) + " --until 9z -o " +
            quote(prefix.string()))
            .code == 2);
  CHECK(run("mesh " + quote(input_file("cube")) + " --format xyz -o " +
            quote(prefix.string()))
            .code == 2);
  CHECK(run("mesh " + quote(input_file("cube")) + " -o " +
            quote((scratch() / "no-such-dir" / "x").string()))
            .code == 2);
  CHECK_FALSE(fs::exists(prefix.string() + ".node"));
}

TEST_CASE(
    "the Step 2c and Step 3 options are accepted, reported in --stats, and refused out of range") {
  const fs::path prefix = scratch() / "opts";
  const fs::path stats = scratch() / "opts.json";
  const Result r = run(
      "mesh " + quote(input_file("cube")) + " --until 1b -o " + quote(prefix.string()) +
      " --kappa 3.5 --collar everywhere --keep-2b-mesh --stats " + quote(stats.string()));
  CAPTURE(r.err);
  REQUIRE(r.code == 0);
  const std::string json = slurp(stats);
  CHECK(contains(json,
                 "\"kappa\": 3.5, \"collar\": \"everywhere\", \"keep_2b_mesh\": true, "
                 "\"face_witnesses\": \"off-face\", \"drop_exterior\": false"));
  for (const char* policy : {"where-needed", "none"})
    CHECK_MESSAGE(run("mesh " + quote(input_file("cube")) + " --until 0 -o " +
                      quote(prefix.string()) + " --collar " + policy)
                          .code == 0,
                  policy);

  const std::string base = "mesh " + quote(input_file("cube")) + " --until 0 -o " +
                           quote((scratch() / "refused").string());
  Result bad = run(base + " --kappa 1.5");
  CHECK(bad.code == 2);
  CHECK(contains(bad.err, "kappa"));
  CHECK(contains(bad.err, "1.5"));
  CHECK(run(base + " --kappa nan").code == 2);
  CHECK(run(base + " --kappa inf").code == 2);
  CHECK(run(base + " --kappa two").code == 2);
  CHECK(run(base + " --collar sometimes").code == 2);
  CHECK(run(base + " --figure-faces 0").code == 2);  // needs --figures
  bad =
      run(base + " --figures " + quote((scratch() / "figs-bad").string()) + " --figure-faces 0,99");
  CHECK(bad.code == 2);
  CHECK(contains(bad.err, "--figure-faces: there is no face 99"));
  CHECK(run(base + " --figures " + quote((scratch() / "figs-bad").string()) + " --figure-faces x")
            .code == 2);
  CHECK_FALSE(fs::exists(scratch() / "refused.node"));
  // --kappa 2 (TetGen's -q default) is accepted.
  CHECK(run(base + " --kappa 2").code == 0);
}

TEST_CASE("tets carry region ids from the flood fill; --drop-exterior leaves out the exterior") {
  // The cube conforms after Step 2b: the exterior (0) and the cube (1), all written with
  // --keep-box.
  const fs::path full = scratch() / "regions-full", kept = scratch() / "regions-kept";
  const fs::path stats = scratch() / "regions.json";
  // One box margin for both runs, so that they make the same mesh.
  Result r = run("mesh " + quote(input_file("cube")) + " --until 2b --keep-box --box-margin 0.1 -o " +
                 quote(full.string()) + " --stats " + quote(stats.string()));
  CAPTURE(r.err);
  REQUIRE(r.code == 0);
  const std::map<long, long> all = ele_regions(full.string() + ".ele");
  REQUIRE(all.size() == 2);
  REQUIRE(all.count(0) == 1);
  REQUIRE(all.count(1) == 1);
  const std::string json = slurp(stats);
  CHECK(contains(
      json,
      "\"regions\": {\"count\": 2, \"exterior\": 1, \"holes\": 0, \"encloses_volume\": true, "
      "\"dropped_tets\": " +
          std::to_string(all.at(0))));
  CHECK(contains(
      json, "{\"attribute\": 1, \"tets\": " + std::to_string(all.at(1)) + ", \"exterior\": false"));
  CHECK(contains(json, "\"conformity\": {\"after\": \"2b\", \"conforms\": true"));
  CHECK(contains(r.out, "conformity: ok"));

  r = run("mesh " + quote(input_file("cube")) + " --until 2b --drop-exterior --box-margin 0.1 -o " +
          quote(kept.string()) + " --stats " + quote(stats.string()));
  REQUIRE(r.code == 0);
  const std::map<long, long> inside = ele_regions(kept.string() + ".ele");
  REQUIRE(inside.size() == 1);
  CHECK(inside.at(1) == all.at(1));
  // The vertices of the dropped tets only are gone (the cube's are all kept).
  CHECK(node_count(kept.string() + ".node") < node_count(full.string() + ".node"));
  CHECK(contains(slurp(stats), "\"exterior_dropped\": true"));
  CHECK(contains(slurp(stats), "\"drop_exterior\": true"));
}

TEST_CASE("--drop-exterior on a PLC that encloses no volume is refused with exit 2") {
  // wheel12: twelve spokes and a base face, all open.
  const fs::path prefix = scratch() / "open";
  const Result r = run("mesh " + quote(input_file("wheel12")) +
                       " --until 1a --drop-exterior -o " + quote(prefix.string()));
  CHECK(r.code == 2);
  CHECK(contains(r.err, "wheel12.poly: the input encloses no volume"));
  CHECK(contains(r.err, "--drop-exterior"));
  CHECK(contains(r.err, "refused before meshing"));
  CHECK_FALSE(fs::exists(prefix.string() + ".node"));
  CHECK_FALSE(fs::exists(prefix.string() + ".ele"));
}

TEST_CASE("--check validates the written mesh: exit 0 when valid, 1 when not") {
  const fs::path prefix = scratch() / "checked";
  Result r = run("mesh " + quote(input_file("cube")) + " --until 2b --keep-box --check -o " +
                 quote(prefix.string()));
  CAPTURE(r.err);
  CHECK(r.code == 0);
  CHECK(contains(r.out, "checked " + prefix.string() + " against "));
  CHECK(contains(r.out, "(c) conformity to the input: ok"));
  CHECK(contains(r.out, "result: valid"));
  // With --drop-exterior the domain written is what is checked, as a domain bounded by
  // the input faces.
  r = run("mesh " + quote(input_file("cube")) +
          " --until 2b --check --drop-exterior -o " + quote(prefix.string()));
  CHECK(r.code == 0);
  CHECK(contains(r.out, "checked " + prefix.string() + " against "));
  CHECK(contains(r.out, "(a) triangulation of a domain bounded by input faces: ok"));
  CHECK(contains(r.out, "result: valid"));
  // After Step 0 the pyramid's segments are not all mesh edges: the check fails, exit 1,
  // the mesh and the stats are written all the same.
  const fs::path stats = scratch() / "checked.json";
  r = run("mesh " + quote(input_file("pyramid")) + " --until 0 --keep-box --check -o " +
          quote(prefix.string()) + " --stats " + quote(stats.string()));
  CHECK(r.code == 1);
  CHECK(contains(r.out, "result: INVALID"));
  CHECK(fs::exists(prefix.string() + ".ele"));
  CHECK(contains(slurp(stats), "\"check\": {\"valid\":false,"));
}

TEST_CASE("--figures writes the face series, the histograms and the stage chart as SVG") {
  const fs::path dir = scratch() / "figures";
  const fs::path prefix = scratch() / "fig";
  const Result r =
      run("mesh " + quote(input_file("cube")) + " --until 2b --keep-box -o " +
          quote(prefix.string()) + " --figures " + quote(dir.string()) + " --figure-faces 0,3");
  CAPTURE(r.err);
  REQUIRE(r.code == 0);
  for (const char* name :
       {"face0.svg", "face3.svg", "radius_edge.svg", "dihedral.svg", "stages.svg"}) {
    CAPTURE(name);
    REQUIRE(fs::exists(dir / name));
    CHECK(well_formed_svg(slurp(dir / name)));
  }
  // One panel per stage; a square face's triangulation with V vertices of which B on the
  // boundary (its subsegments, drawn bold) has 2 (V - B) + B - 2 triangles.
  const std::string face = slurp(dir / "face3.svg");
  const std::vector<long> v = svg_attribute(face, "panel", "data-vertices");
  const std::vector<long> t = svg_attribute(face, "panel", "data-triangles");
  const std::vector<long> b = svg_attribute(face, "panel", "data-bold-edges");
  REQUIRE(v.size() == 5);
  REQUIRE(t.size() == 5);
  REQUIRE(b.size() == 5);
  CHECK(t[0] == 2);   // Step 0: the square
  CHECK(t[1] == 10);  // 1a: two points on each side
  for (std::size_t i = 0; i < 5; ++i) CHECK(t[i] == 2 * (v[i] - b[i]) + b[i] - 2);
  // The ratio histogram counts every tet written; the dihedral one six angles per tet.
  long tets = 0, angles = 0;
  for (long c : svg_attribute(slurp(dir / "radius_edge.svg"), "bar", "data-count")) tets += c;
  for (long c : svg_attribute(slurp(dir / "dihedral.svg"), "bar", "data-count")) angles += c;
  long written = 0;
  for (const auto& [region, n] : ele_regions(prefix.string() + ".ele")) written += n;
  CHECK(tets == written);
  CHECK(angles == 6 * written);
  const std::vector<long> bars = svg_attribute(slurp(dir / "stages.svg"), "bar", "data-value");
  REQUIRE(bars.size() == 5);
  CHECK(bars.back() == node_count(prefix.string() + ".node"));
  // Default face: the input face with the smallest angle (all the cube's are 90: face 0).
  const fs::path dir2 = scratch() / "figures-default";
  REQUIRE(run("mesh " + quote(input_file("cube")) + " --until 0 -o " +
              quote(prefix.string()) + " --figures " + quote(dir2.string()))
              .code == 0);
  CHECK(fs::exists(dir2 / "face0.svg"));
}

// The complete pipeline (Steps 2c and 3 in the default pipeline).

TEST_CASE("the complete pipeline: a conforming mesh, Theorem 4 in --stats, --check valid") {
  const fs::path prefix = scratch() / "full-cube";
  const fs::path stats = scratch() / "full-cube.json";
  const Result r =
      run("mesh " + quote(input_file("cube")) + " -o " + quote(prefix.string()) +
          " --check --threads 2 --stats " + quote(stats.string()));
  CAPTURE(r.err);
  REQUIRE(r.code == 0);
  CHECK(contains(r.out, "stage 3:"));
  CHECK(contains(r.out, "conformity: ok ("));
  CHECK(contains(r.out, "theorem 4: holds"));
  CHECK(contains(r.out, "result: valid"));
  const std::string json = slurp(stats);
  CHECK(contains(json, "\"conformity\": {\"after\": \"slivers\", \"conforms\": true"));
  CHECK(contains(json, "\"mesh_valid\": true"));
  CHECK(contains(json, "\"theorem4\": {\"kappa\": 2,"));
  CHECK(contains(json, "\"theorem4\": true}"));
  CHECK(contains(json, "\"check\": {\"valid\":true,"));
}

TEST_CASE("the complete pipeline with --drop-exterior keeps the two nested cubes' regions") {
  const fs::path kept = scratch() / "nested-kept";
  const fs::path stats = scratch() / "nested.json";
  const Result r =
      run("mesh " + quote(input_file("nested_cubes")) + " -o " + quote(kept.string()) +
          " --threads 2 --drop-exterior --check --stats " + quote(stats.string()));
  CAPTURE(r.err);
  REQUIRE(r.code == 0);
  CHECK(contains(r.out, "result: valid"));
  // The exterior, the shell between the cubes, the inner cube; the last two written.
  CHECK(contains(slurp(stats), "\"regions\": {\"count\": 3, \"exterior\": 1, \"holes\": 0"));
  const std::map<long, long> inside = ele_regions(kept.string() + ".ele");
  CHECK(inside.size() == 2);
  CHECK(inside.count(0) == 0);
}

TEST_CASE("--kappa, --collar and --keep-2b-mesh change the result") {
  auto vertices = [](const std::string& args) {
    const fs::path prefix = scratch() / "variant";
    const Result r = run("mesh " + args + " -o " + quote(prefix.string()) + " --threads 2");
    CAPTURE(args);
    CAPTURE(r.err);
    REQUIRE(r.code == 0);
    return node_count(prefix.string() + ".node");
  };
  // (The paper's steps: Step 3 alone leaves the cube its 8 corners at every kappa.)
  const std::string cube = quote(input_file("cube")) + " --strategy paper";
  CHECK(vertices(cube + " --kappa 8") < vertices(cube + " --kappa 4"));
  const std::string pyramid = quote(input_file("pyramid"));
  CHECK(vertices(pyramid + " --until 2c --collar none") <
        vertices(pyramid + " --until 2c --collar everywhere"));
  CHECK(vertices(pyramid + " --until 2c --keep-2b-mesh") > vertices(pyramid + " --until 2c"));
}

TEST_CASE("--face-witnesses disjoint: Step 2b on the 1 degree needle stays small") {
  // Under the paper's rule (off-face) Step 2b refines the two faces meeting at 1 degree
  // against each other: 865,056 vertices (docs/results.md); counting only witnesses on
  // disjoint features it ends with about 6,500. The vertex limit makes a regression fail
  // fast instead of running for a minute.
  const fs::path prefix = scratch() / "needle";
  const fs::path stats = scratch() / "needle.json";
  const Result r = run("mesh " + quote(input_file("needle")) + " --until 2b -o " +
                       quote(prefix.string()) + " --face-witnesses disjoint --max-vertices 50000" +
                       " --stats " + quote(stats.string()));
  CAPTURE(r.err);
  REQUIRE(r.code == 0);
  CHECK(node_count(prefix.string() + ".node") < 20000);
  CHECK(contains(slurp(stats), "\"face_witnesses\": \"disjoint\""));
  CHECK(run("mesh " + quote(input_file("needle")) + " --until 0 -o " +
            quote(prefix.string()) + " --face-witnesses nearest")
            .code == 2);
}

TEST_CASE("--figures shades the collar simplices from Step 2c on") {
  const fs::path dir = scratch() / "collar-figures";
  const Result r = run(
      "mesh " + quote(input_file("pyramid")) + " --until 2c --collar everywhere -o " +
      quote((scratch() / "collar-fig").string()) + " --figures " + quote(dir.string()));
  CAPTURE(r.err);
  REQUIRE(r.code == 0);
  // The default face: the one with the smallest angle (a side face: 48.19 degrees at the apex).
  fs::path face;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind("face", 0) == 0) face = e.path();
  REQUIRE_FALSE(face.empty());
  const std::string svg = slurp(face);
  const std::vector<long> collar = svg_attribute(svg, "panel", "data-collar-triangles");
  REQUIRE(collar.size() == 6);
  for (std::size_t i = 0; i < 5; ++i) CHECK(collar[i] == 0);
  CHECK(collar[5] > 0);
}

TEST_CASE("--collar-after-1b: Steps 0, 1a, 1b, 2c, 3 on the slit cube, said in the output and the stats") {
  const fs::path prefix = scratch() / "slit-after-1b";
  const fs::path stats = scratch() / "slit-after-1b.json";
  const Result r = run("mesh " + quote(input_file("cube_slit2deg")) + " --collar-after-1b -o " +
                       quote(prefix.string()) + " --stats " + quote(stats.string()));
  CAPTURE(r.err);
  REQUIRE(r.code == 0);
  CHECK(contains(r.out, "strategy: Steps 0, 1a, 1b, 2c, 3 where Lemma 7 then holds"));
  CHECK(contains(r.out, "stage lemma 7:"));
  CHECK_FALSE(contains(r.out, "stage 2b:"));
  CHECK(contains(r.out, "conformity: ok ("));
  CHECK(contains(r.out, "theorem 4: holds"));
  const std::string json = slurp(stats);
  CHECK(contains(json, "\"collar_after_1b\": true"));
  CHECK(contains(json, "\"strategy\": \"collar after 1b\""));
}
