// `sharpmesh mesh` (and convert, check) under the faults of issue 15, run as a child
// process: it never writes over an input file, a failed run leaves existing files alone
// (only the vertex limit writes a partial mesh), the answer does not depend on the input's
// scale, --threads is bounded, every bad option or input is exit 2 naming it, inputs that
// were silently accepted are refused or warned about, messages use the file's own ids and
// lines, outputs are checked before meshing, and a run stopped by a signal leaves no
// temporaries behind (or the next run removes them).
#include "tests/tools/tool_runner.hpp"

#include <doctest/doctest.h>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <charconv>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
using namespace sharpmesh::tool_test;

namespace {

// A fresh directory under the scratch directory.
fs::path fresh_dir(const std::string& name) {
  const fs::path d = scratch() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string real(double x) {
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

// The paper's pyramid (base [0,1]^2 at z = 0, apex (0.5, 0.5, 1)) as a 1-based .poly,
// every coordinate times `scale`, the apex's z replaced by `apex_z` (times scale) when
// given, plus `extra_nodes` and `extra_facets` (TetGen text, numbered on from 6).
std::string pyramid_poly(double scale = 1, double apex_z = 1, const std::string& extra_nodes = "",
                         int num_extra_nodes = 0, const std::string& extra_facets = "",
                         int num_extra_facets = 0, const std::string& holes = "0\n") {
  const double p[5][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, apex_z}};
  std::string s = std::to_string(5 + num_extra_nodes) + " 3 0 0\n";
  for (int i = 0; i < 5; ++i)
    s += std::to_string(i + 1) + " " + real(p[i][0] * scale) + " " + real(p[i][1] * scale) + " " +
         real(p[i][2] * scale) + "\n";
  s += extra_nodes;
  s += std::to_string(5 + num_extra_facets) + " 0\n";
  s += "1\n4 1 2 3 4\n1\n3 1 5 2\n1\n3 2 3 5\n1\n3 3 4 5\n1\n3 4 5 1\n";
  s += extra_facets;
  s += holes;
  s += "0\n";
  return s;
}

// The pyramid plus a standalone segment from (0.5, 0.5, 0.4) of the given length.
std::string pyramid_with_segment(double length) {
  return pyramid_poly(1, 1, "6 0.5 0.5 0.4\n7 0.5 0.5 " + real(0.4 + length) + "\n", 2,
                      "1\n2 6 7\n", 1);
}

// Runs `sharpmesh ARGS` in directory `dir`.
Result run_in(const fs::path& dir, const std::string& args) {
  const fs::path old = fs::current_path();
  fs::current_path(dir);
  Result r = run(args);
  fs::current_path(old);
  return r;
}

// The lines of a TetGen file without its comments.
std::vector<std::string> entries(const fs::path& file) {
  std::istringstream in(slurp(file));
  std::vector<std::string> out;
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') out.push_back(line);
  return out;
}

long node_count(const fs::path& node) {
  const auto e = entries(node);
  return e.empty() ? -1 : std::stol(e[0]);
}

// True when the .node file `scaled` holds the points of `unit` times 2^k, bit for bit,
// with the same attributes.
bool nodes_scaled(const fs::path& unit, const fs::path& scaled, int k) {
  const auto a = entries(unit), b = entries(scaled);
  if (a.size() != b.size() || a.empty() || a[0] != b[0]) return false;
  for (std::size_t i = 1; i < a.size(); ++i) {
    std::istringstream sa(a[i]), sb(b[i]);
    std::string ia, ib;
    sa >> ia;
    sb >> ib;
    if (ia != ib) return false;
    for (int c = 0; c < 3; ++c) {
      std::string xa, xb;
      sa >> xa;
      sb >> xb;
      if (std::ldexp(std::stod(xa), k) != std::stod(xb)) return false;
    }
    std::string rest_a, rest_b;
    std::getline(sa, rest_a);
    std::getline(sb, rest_b);
    if (rest_a != rest_b) return false;
  }
  return true;
}

// The contents of every file of a mesh set, to compare before and after.
std::string mesh_set(const fs::path& prefix) {
  std::string all;
  for (const char* ext : {".node", ".ele", ".face", ".edge"}) all += slurp(prefix.string() + ext);
  return all;
}

bool any_temporary(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir))
    if (contains(e.path().filename().string(), ".tmp-")) return true;
  return false;
}

// Starts `sharpmesh ARGS...` (no shell), output to /dev/null; returns its pid.
pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    std::string exe = SHARPMESH_TOOL;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    ::execv(SHARPMESH_TOOL, argv.data());
    ::_exit(127);
  }
  return pid;
}

}  // namespace

TEST_CASE("mesh never writes over its input: the default prefix becomes TetGen's p.1") {
  const fs::path dir = fresh_dir("overwrite");
  const std::string node_text = "5 3 0 0\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n5 0.5 0.5 1\n";
  write_file(dir / "p.node", node_text);

  Result r = run_in(dir, "mesh p.node --until 1a");
  INFO(r.err);
  CHECK(r.code == 0);
  CHECK(slurp(dir / "p.node") == node_text);  // the input is intact
  CHECK(fs::exists(dir / "p.1.node"));
  CHECK(fs::exists(dir / "p.1.ele"));
  CHECK(contains(r.out, "wrote p.1.node"));

  // An explicit prefix over the input is refused before any work.
  r = run_in(dir, "mesh p.node -o p");
  CHECK(r.code == 2);
  CHECK(contains(r.err, "would write over the input file p.node"));
  CHECK(!contains(r.out, "stage 0"));
  CHECK(slurp(dir / "p.node") == node_text);
  // So is a --stats file over it.
  r = run_in(dir, "mesh p.node -o other --stats p.node");
  CHECK(r.code == 2);
  CHECK(contains(r.err, "--stats"));
  CHECK(slurp(dir / "p.node") == node_text);

  // TetGen's numbering goes on: p.1.node meshes to p.2.*.
  r = run_in(dir, "mesh p.1.node --until 0");
  CHECK(r.code == 0);
  CHECK(fs::exists(dir / "p.2.node"));

  // A .poly whose node list is empty reads p.node: that is an input too.
  write_file(dir / "p.poly", "0 3 0 0\n5 0\n1\n4 1 2 3 4\n1\n3 1 5 2\n1\n3 2 3 5\n1\n3 3 4 5\n"
                             "1\n3 4 5 1\n0\n0\n");
  fs::remove(dir / "p.1.node");
  r = run_in(dir, "mesh p.poly --until 1a");
  INFO(r.err);
  CHECK(r.code == 0);
  CHECK(slurp(dir / "p.node") == node_text);
  CHECK(fs::exists(dir / "p.1.node"));

  // A Medit input with --format mesh.
  write_file(dir / "q.mesh",
             "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 0\n1 0 0 0\n0 1 0 0\n"
             "0 0 1 0\nTriangles\n4\n1 2 3 1\n1 2 4 1\n1 3 4 1\n2 3 4 1\nEnd\n");
  const std::string mesh_text = slurp(dir / "q.mesh");
  r = run_in(dir, "mesh q.mesh --format mesh --until 1a");
  INFO(r.err);
  CHECK(r.code == 0);
  CHECK(slurp(dir / "q.mesh") == mesh_text);
  CHECK(fs::exists(dir / "q.1.mesh"));
  r = run_in(dir, "mesh q.mesh --format mesh -o q");
  CHECK(r.code == 2);
  CHECK(slurp(dir / "q.mesh") == mesh_text);

  // convert refuses its input as its output.
  r = run_in(dir, "convert q.mesh -o q.mesh");
  CHECK(r.code == 2);
  CHECK(contains(r.err, "would write over the input file"));
  CHECK(slurp(dir / "q.mesh") == mesh_text);
}

TEST_CASE("a failed run leaves good files alone; only the vertex limit writes a partial mesh") {
  const fs::path dir = fresh_dir("failed");
  write_file(dir / "p.poly", pyramid_poly());
  const fs::path good = dir / "g";
  Result r = run("mesh " + quote((dir / "p.poly").string()) + " -o " + quote(good.string()) +
                 " --until 1b");
  REQUIRE(r.code == 0);
  const std::string before = mesh_set(good);

  // The pyramid plus a 1e-15 segment: features closer than doubles resolve (exit 2, the
  // segment and its line named), before any meshing.
  write_file(dir / "bad.poly", pyramid_with_segment(1e-15));
  r = run("mesh " + quote((dir / "bad.poly").string()) + " -o " + quote(good.string()));
  INFO(r.err);
  CHECK(r.code == 2);
  CHECK(contains(r.err, "bad.poly:20: segment 8 from vertex 6 (line 7) to vertex 7 (line 8)"));
  CHECK(contains(r.err, "closer than double precision can separate"));
  CHECK(mesh_set(good) == before);

  // A point 1e-17 above the base: the refinement reaches the resolution of doubles (a
  // PrecisionError): bad input, nothing written.
  write_file(dir / "near.poly", pyramid_poly(1, 1, "6 0.3 0.4 1e-17\n", 1, "1\n1 6\n", 1));
  // (The paper's steps: Step 3 alone meshes this input; the set-up steps split the
  // segment next to the point until the arithmetic cannot separate them.)
  r = run("mesh " + quote((dir / "near.poly").string()) + " --strategy paper -o " +
          quote(good.string()));
  INFO(r.err);
  CHECK(r.code == 2);
  CHECK(contains(r.err, "near.poly: features closer than double precision can separate"));
  CHECK(contains(r.err, "(nothing written)"));
  CHECK(mesh_set(good) == before);

  // The vertex limit: the partial mesh is written, and the message says so.
  r = run("mesh " + quote((dir / "p.poly").string()) + " -o " + quote(good.string()) +
          " --strategy paper --max-vertices 60");
  CHECK(r.code == 1);
  CHECK(contains(r.err, "vertex limit"));
  CHECK(contains(r.err, "The partial mesh is written"));
  CHECK(node_count(good.string() + ".node") <= 60);
}

TEST_CASE("the pyramid scaled by a power of two meshes to the unit mesh scaled, bit for bit") {
  const fs::path dir = fresh_dir("scale");
  write_file(dir / "unit.poly", pyramid_poly());
  Result r = run("mesh " + quote((dir / "unit.poly").string()) + " -o " + quote((dir / "unit").string()));
  REQUIRE(r.code == 0);
  const long unit_vertices = node_count(dir / "unit.node");
  for (int k : {-332, -1000, 300}) {
    CAPTURE(k);
    const std::string name = "p" + std::to_string(k);
    write_file(dir / (name + ".poly"), pyramid_poly(std::ldexp(1.0, k)));
    r = run("mesh " + quote((dir / (name + ".poly")).string()) + " -o " +
            quote((dir / name).string()) + " --max-vertices 100000");
    INFO(r.err);
    CHECK(r.code == 0);
    CHECK(nodes_scaled(dir / "unit.node", dir / (name + ".node"), k));
    CHECK(slurp(dir / (name + ".ele")) == slurp(dir / "unit.ele"));
    CHECK(slurp(dir / (name + ".face")) == slurp(dir / "unit.face"));
  }
  // Other scales (not powers of two, so the coordinates round differently): no failure,
  // no runaway to the vertex limit.
  for (double s : {1e-300, 1e-100, 1e300}) {
    CAPTURE(s);
    write_file(dir / "s.poly", pyramid_poly(s));
    r = run("mesh " + quote((dir / "s.poly").string()) + " -o " + quote((dir / "s").string()) +
            " --max-vertices 100000");
    INFO(r.err);
    CHECK(r.code == 0);
    const long n = node_count(dir / "s.node");
    CHECK(std::abs(n - unit_vertices) <= unit_vertices / 10);
  }
  // The apex at z = 1e300 over a unit base: the base is below what the arithmetic can
  // represent beside the apex. Refused, naming a vertex and its line, not a Step 0 failure.
  write_file(dir / "apex.poly", pyramid_poly(1, 1e300));
  r = run("mesh " + quote((dir / "apex.poly").string()) + " -o " + quote((dir / "apex").string()));
  CHECK(r.code == 2);
  CHECK(contains(r.err, "apex.poly:3: vertex 2 (line 3)"));
  CHECK(contains(r.err, "too small beside the input's size"));
  // --box-margin 1e300: refused as an option, before the box overflows.
  r = run("mesh " + quote((dir / "unit.poly").string()) + " -o " + quote((dir / "m").string()) +
          " --box-margin 1e300");
  CHECK(r.code == 2);
  CHECK(contains(r.err, "--box-margin"));
}

TEST_CASE("--threads is bounded (65537 crashed oneTBB)") {
  const fs::path dir = fresh_dir("threads");
  write_file(dir / "p.poly", pyramid_poly());
  const std::string in = quote((dir / "p.poly").string()), out = quote((dir / "t").string());
  Result r = run("mesh " + in + " -o " + out + " --until 0 --threads 65537");
  CHECK(r.code == 2);
  CHECK(contains(r.err, "--threads"));
  CHECK(contains(r.err, "1024"));
  r = run("mesh " + in + " -o " + out + " --until 0 --threads 1024");
  CHECK(r.code == 0);
  CHECK(!contains(r.err, "TBB Warning"));
}

TEST_CASE("every bad option value is exit 2 with a message naming the option") {
  const fs::path dir = fresh_dir("options");
  write_file(dir / "p.poly", pyramid_poly());
  const std::string in = quote((dir / "p.poly").string()), out = quote((dir / "o").string());
  struct Case {
    std::string args, option;
  };
  for (const Case& c : {Case{"--max-vertices -5", "--max-vertices"},
                        Case{"--max-vertices 99999999999999999999", "--max-vertices"},
                        Case{"--max-vertices 4000000001", "--max-vertices"},
                        Case{"--kappa nan", "--kappa"}, Case{"--kappa inf", "--kappa"},
                        Case{"--box-margin 0", "--box-margin"},
                        Case{"--box-margin nan", "--box-margin"},
                        Case{"--threads -1", "--threads"}}) {
    CAPTURE(c.args);
    const Result r = run("mesh " + in + " -o " + out + " " + c.args);
    CHECK(r.code == 2);
    CHECK(contains(r.err, c.option));
    CHECK(!contains(r.err, "1.79769"));  // not the whole of DBL_MAX as the range
    CHECK(!contains(r.err, "internal error"));
  }
  // check: --tolerance nan was exit 1 "internal error".
  REQUIRE(run("mesh " + in + " -o " + out + " --until 1a").code == 0);
  for (const Case& c : {Case{"--tolerance nan", "--tolerance"}, Case{"--tolerance -1", "--tolerance"},
                        Case{"--kappa nan", "--kappa"}}) {
    CAPTURE(c.args);
    const Result r = run("check " + in + " " + out + " " + c.args);
    CHECK(r.code == 2);
    CHECK(contains(r.err, c.option));
    CHECK(!contains(r.err, "internal error"));
  }
  // A box margin so small that the box is within rounding of the input.
  const Result r = run("mesh " + in + " -o " + out + " --box-margin 1e-300");
  CHECK(r.code == 2);
  CHECK(contains(r.err, "enclosing box"));
}

TEST_CASE("inputs that were accepted silently are refused or warned about, naming the line") {
  const fs::path dir = fresh_dir("silent");
  const std::string out = quote((dir / "out.poly").string());
  // A facet hole point outside its facet (line 14).
  write_file(dir / "fh.poly",
             "5 3 0 0\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n5 0.5 0.5 1\n5 0\n"
             "1 1\n4 1 2 3 4\n1 7 7 0\n"
             "1\n3 1 5 2\n1\n3 2 3 5\n1\n3 3 4 5\n1\n3 4 5 1\n0\n0\n");
  Result r = run("convert " + quote((dir / "fh.poly").string()) + " -o " + out);
  CHECK(r.code == 0);
  CHECK(contains(r.err, "fh.poly:10: facet 0: hole point 0 (7, 7, 0) lies outside the facet"));
  // A volume hole outside the domain (line 23).
  write_file(dir / "vh.poly", pyramid_poly(1, 1, "", 0, "", 0, "1\n1 5 5 5\n"));
  r = run("convert " + quote((dir / "vh.poly").string()) + " -o " + out);
  CHECK(r.code == 0);
  CHECK(contains(r.err, "vh.poly:19: volume hole 1 at (5, 5, 5) lies outside"));
  // A node header claiming 10^9 attributes, none on the lines.
  write_file(dir / "attr.node", "5 3 1000000000 0\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n5 0.5 0.5 1\n");
  r = run("convert " + quote((dir / "attr.node").string()) + " -o " + out);
  CHECK(r.code == 2);
  CHECK(contains(r.err, "attr.node:1:"));
  CHECK(contains(r.err, "1000000000 attributes"));
  // Unknown Medit sections: one warning per keyword, naming its line.
  write_file(dir / "u.mesh",
             "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 0\n1 0 0 0\n0 1 0 0\n"
             "0 0 1 0\nFancyThing\n1 2 3\nTriangles\n4\n1 2 3 1\n1 2 4 1\n1 3 4 1\n2 3 4 1\n"
             "FancyThing\n4 5\nEnd\n");
  r = run("convert " + quote((dir / "u.mesh").string()) + " -o " + out);
  CHECK(r.code == 0);
  CHECK(contains(r.err, "u.mesh:9: unknown Medit section 'FancyThing'"));
  CHECK(r.err.find("FancyThing") == r.err.rfind("FancyThing"));  // once
}

TEST_CASE("messages name the file's own ids and the line of the defect") {
  const fs::path dir = fresh_dir("messages");
  const std::string out = quote((dir / "out.poly").string());
  // A 1-based .poly whose fifth node repeats the second: "vertex 5 (line 6)", not 4.
  write_file(dir / "dup.poly", "5 3 0 0\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n5 1 0 0\n0\n0\n0\n");
  Result r = run("convert " + quote((dir / "dup.poly").string()) + " -o " + out);
  CHECK(r.code == 2);
  CHECK(contains(r.err, "vertex 2 (line 3) and vertex 5 (line 6)"));
  // An OFF face with fewer indices than its count (line 7) is reported on its line.
  write_file(dir / "short.off",
             "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n4 0 1 2\n3 0 1 3\n3 0 2 3\n3 1 2 3\n");
  r = run("convert " + quote((dir / "short.off").string()) + " -o " + out);
  CHECK(r.code == 2);
  CHECK(contains(r.err, "short.off:7: face 0"));
}

TEST_CASE("outputs are checked before meshing; a FIFO input is refused at once") {
  const fs::path dir = fresh_dir("outputs");
  write_file(dir / "p.poly", pyramid_poly());
  const std::string in = quote((dir / "p.poly").string());
  Result r = run("mesh " + in + " -o " + quote((dir / "missing" / "dir" / "p").string()));
  CHECK(r.code == 2);
  CHECK(contains(r.err, "does not exist"));
  CHECK(!contains(r.out, "stage 0"));  // before the run, not after it
  r = run("mesh " + in + " -o " + quote((dir / "p").string()) + " --stats " +
          quote((dir / "no" / "s.json").string()));
  CHECK(r.code == 2);
  CHECK(!contains(r.out, "stage 0"));
  CHECK(!fs::exists(dir / "p.node"));

  const fs::path fifo = dir / "f.poly";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const auto start = std::chrono::steady_clock::now();
  r = run_program("timeout", "20 " + quote(SHARPMESH_TOOL) + " mesh " + quote(fifo.string()) +
                                 " -o " + quote((dir / "x").string()));
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(10));
  CHECK(r.code == 2);
  CHECK(contains(r.err, "not a regular file"));
}

TEST_CASE("a run stopped by a signal while writing leaves no temporaries over good files") {
  const fs::path dir = fresh_dir("signals");
  write_file(dir / "p.poly", pyramid_poly());
  const fs::path good = dir / "g";
  REQUIRE(run("mesh " + quote((dir / "p.poly").string()) + " -o " + quote(good.string()) +
              " --until 1b")
              .code == 0);
  const std::string before = mesh_set(good);
  const std::vector<std::string> args = {"mesh", (dir / "p.poly").string(), "-o", good.string(),
                                         "--format", "vtu,mesh,msh", "-q"};
  // Sends `sig` once a temporary of the run appears (retrying a few times: the writes are
  // quick); returns how the run ended (the signal, or 0 if it finished first).
  const auto interrupt = [&](int sig) {
    for (int attempt = 0; attempt < 10; ++attempt) {
      const pid_t pid = spawn(args);
      bool sent = false;
      int status = 0;
      for (;;) {
        if (!sent && any_temporary(dir)) {
          ::kill(pid, sig);
          sent = true;
        }
        if (::waitpid(pid, &status, WNOHANG) == pid) break;
      }
      if (sent && WIFSIGNALED(status)) return WTERMSIG(status);
      // It finished before the signal: put the good files back and try again.
      REQUIRE(run("mesh " + quote((dir / "p.poly").string()) + " -o " + quote(good.string()) +
                  " --until 1b")
                  .code == 0);
    }
    return 0;
  };

  // What the run writes when it is not interrupted (the same files under another prefix).
  const fs::path full = dir / "full";
  REQUIRE(run("mesh " + quote((dir / "p.poly").string()) + " -o " + quote(full.string()) +
              " --format vtu,mesh,msh -q")
              .code == 0);
  const std::string after = mesh_set(full);
  REQUIRE(after != before);

  // SIGINT: the handler removes the temporaries; the good files stay, or, when the signal
  // came while the renames were under way (it waits for them), every file is the new one:
  // never a mix.
  const int got = interrupt(SIGINT);
  REQUIRE(got == SIGINT);
  CHECK(!any_temporary(dir));
  const std::string now = mesh_set(good);
  CHECK((now == before || now == after));

  // SIGKILL leaves its temporaries; the next run writing the same files removes them.
  // (SIGKILL cannot wait for the renames: one landing between two of them leaves a mixed
  // set, which is why the set is not compared here.)
  REQUIRE(interrupt(SIGKILL) == SIGKILL);
  CHECK(any_temporary(dir));
  REQUIRE(run("mesh " + quote((dir / "p.poly").string()) + " -o " + quote(good.string()) +
              " --until 0 --format vtu,mesh,msh")
              .code == 0);
  CHECK(!any_temporary(dir));
}
