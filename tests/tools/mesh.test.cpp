// `sharpmesh mesh`, run as a child process: outputs, --until, --stats, --snapshots, the
// vertex limit (exit 1 with the partial mesh written) and bad input or usage (exit 2).
#include <doctest/doctest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

const fs::path& scratch() {
  struct Dir {
    fs::path path;
    Dir() {
      path = fs::temp_directory_path() / ("sharpmesh-mesh-test-" + std::to_string(::getpid()));
      fs::remove_all(path);
      fs::create_directories(path);
    }
    ~Dir() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const Dir dir;
  return dir.path;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

struct Result {
  int code = -1;
  std::string out, err;
};

Result run(const std::string& args) {
  static int counter = 0;
  const fs::path out = scratch() / ("stdout." + std::to_string(counter));
  const fs::path err = scratch() / ("stderr." + std::to_string(counter++));
  const std::string cmd = quote(SHARPMESH_TOOL) + " " + args + " >" + quote(out.string()) +
                          " 2>" + quote(err.string());
  const int status = std::system(cmd.c_str());
  Result r;
  if (status != -1 && WIFEXITED(status)) r.code = WEXITSTATUS(status);
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

std::string corpus(const std::string& rel) { return std::string(SHARPMESH_CORPUS_DIR) + "/" + rel; }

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

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST_CASE("mesh writes the TetGen files (and the formats asked for) up to the last stage") {
  const fs::path prefix = scratch() / "pyr";
  const fs::path stats = scratch() / "pyr.json";
  const Result r = run("mesh " + quote(corpus("generated/pyramid.poly")) + " -o " +
                       quote(prefix.string()) + " --format vtu,msh --stats " + quote(stats.string()) +
                       " --threads 2");
  CAPTURE(r.err);
  REQUIRE(r.code == 0);
  for (const char* ext : {".node", ".ele", ".face", ".edge", ".vtu", ".msh"})
    CHECK_MESSAGE(fs::exists(prefix.string() + ext), ext);
  const std::string json = slurp(stats);
  for (const char* stage : {"\"0\"", "\"1a\"", "\"1b\"", "\"2a\""})
    CHECK_MESSAGE(contains(json, std::string("\"stage\": ") + stage), stage);
  CHECK(contains(json, "\"completed\": true"));
  CHECK(contains(json, "\"plc\": {\"vertices\": 5, \"segments\": 8, \"faces\": 5}"));
  // The mesh written is the mesh after the last stage.
  const long n = node_count(prefix.string() + ".node");
  CHECK(contains(json, "\"vertices\": " + std::to_string(n) + ",\n  \"tets\""));
  CHECK(contains(r.out, "stage 2a:"));
}

TEST_CASE("--until stops after the named stage; --snapshots writes a .vtu per stage") {
  const fs::path prefix = scratch() / "until";
  const fs::path snaps = scratch() / "snaps";
  const Result r = run("mesh " + quote(corpus("generated/wheel12.poly")) + " -o " +
                       quote(prefix.string()) + " --until 1a --snapshots " + quote(snaps.string()));
  CAPTURE(r.err);
  REQUIRE(r.code == 0);
  CHECK(fs::exists(snaps / "stage_0.vtu"));
  CHECK(fs::exists(snaps / "stage_1a.vtu"));
  CHECK_FALSE(fs::exists(snaps / "stage_1b.vtu"));
  // wheel12: 30 input points + 26 box points, then 2 per input segment (41).
  CHECK(node_count(prefix.string() + ".node") == 30 + 26 + 82);
}

TEST_CASE("--split-parts 2 gives fewer vertices after 2a than 4") {
  const fs::path p4 = scratch() / "p4", p2 = scratch() / "p2";
  REQUIRE(run("mesh " + quote(corpus("generated/cube.poly")) + " --until 2a -o " + quote(p4.string())).code == 0);
  REQUIRE(run("mesh " + quote(corpus("generated/cube.poly")) + " --until 2a -o " + quote(p2.string()) +
              " --split-parts 2").code == 0);
  CHECK(node_count(p2.string() + ".node") < node_count(p4.string() + ".node"));
}

TEST_CASE("the vertex limit exits 1 with the partial mesh and the stats written") {
  const fs::path prefix = scratch() / "limited";
  const fs::path stats = scratch() / "limited.json";
  const Result r = run("mesh " + quote(corpus("generated/pyramid.poly")) + " -o " +
                       quote(prefix.string()) + " --max-vertices 60 --stats " + quote(stats.string()));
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
  CHECK(run("mesh " + quote((scratch() / "missing.poly").string()) + " -o " + quote(prefix.string())).code == 2);
  CHECK(run("mesh " + quote(corpus("generated/cube.poly")) + " --split-parts 3 -o " + quote(prefix.string())).code == 2);
  CHECK(run("mesh " + quote(corpus("generated/cube.poly")) + " --until 9z -o " + quote(prefix.string())).code == 2);
  CHECK(run("mesh " + quote(corpus("generated/cube.poly")) + " --format xyz -o " + quote(prefix.string())).code == 2);
  CHECK(run("mesh " + quote(corpus("generated/cube.poly")) + " -o " +
            quote((scratch() / "no-such-dir" / "x").string())).code == 2);
  CHECK_FALSE(fs::exists(prefix.string() + ".node"));
}
