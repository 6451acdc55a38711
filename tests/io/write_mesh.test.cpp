// write_mesh: every format of the list, as one set that is replaced completely or not at
// all; clear errors for missing directories and bad arguments, nothing left behind.
#include "sharpmesh/io/write_mesh.hpp"

#include "sharpmesh/io/detail/write_set.hpp"
#include "sharpmesh/io/write_gmsh.hpp"
#include "sharpmesh/io/write_medit.hpp"
#include "sharpmesh/io/write_tetgen.hpp"
#include "sharpmesh/io/write_vtu.hpp"
#include "tests/io/writer_fixture.hpp"

#include <doctest/doctest.h>
#include <sys/resource.h>

#include <csignal>
#include <map>
#include <sstream>
#include <system_error>

using namespace writer_test;
using sharpmesh::TetMesh;

namespace {

const std::vector<std::string> kAll = {"node", "vtu", "mesh", "msh"};

std::map<std::string, std::string> snapshot(const TempDir& dir) {
  std::map<std::string, std::string> out;
  for (const auto& name : entries(dir.path())) out[name] = read_file(dir.path() / name);
  return out;
}

// A larger mesh (a row of Kuhn cubes) whose files are all bigger than the small one's.
TetMesh row_mesh(int cubes) {
  TetMesh m;
  for (int c = 0; c <= cubes; ++c)
    for (int v = 0; v < 4; ++v) m.points.emplace_back(c * 0.7, (v & 1) * 1.1, (v >> 1) * 1.3);
  for (int c = 0; c < cubes; ++c) {
    const TetMesh cube = cube_mesh();
    auto map = [&](std::uint32_t v) { return std::uint32_t(4 * c + 4 * (v & 1) + (v >> 1)); };
    for (const auto& t : cube.tets) m.tets.push_back({map(t[0]), map(t[1]), map(t[2]), map(t[3])});
    for (const auto& f : cube.faces) m.faces.push_back({{map(f.v[0]), map(f.v[1]), map(f.v[2])}, f.marker});
  }
  return m;
}

// RLIMIT_FSIZE for the scope: a write beyond `bytes` fails with EFBIG (SIGXFSZ ignored).
class FileSizeLimit {
 public:
  explicit FileSizeLimit(rlim_t bytes) {
    old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
    REQUIRE(::getrlimit(RLIMIT_FSIZE, &old_) == 0);
    rlimit lim = old_;
    lim.rlim_cur = bytes;
    REQUIRE(::setrlimit(RLIMIT_FSIZE, &lim) == 0);
  }
  ~FileSizeLimit() {
    ::setrlimit(RLIMIT_FSIZE, &old_);
    std::signal(SIGXFSZ, old_handler_);
  }

 private:
  rlimit old_{};
  void (*old_handler_)(int) = nullptr;
};

}  // namespace

TEST_CASE("write_mesh writes every listed format, each file as its own writer writes it") {
  const TetMesh m = cube_mesh();
  TempDir dir("mesh");
  const auto paths = sharpmesh::write_mesh(m, dir / "out", {"msh", "node", "vtu", "mesh", "vtu"});
  const std::vector<std::string> expected = {dir / "out.node", dir / "out.ele", dir / "out.face",
                                             dir / "out.edge", dir / "out.vtu", dir / "out.mesh",
                                             dir / "out.msh"};
  CHECK(paths == expected);
  CHECK(sharpmesh::mesh_files(dir / "out", kAll) == expected);
  CHECK(entries(dir.path()) == std::vector<std::string>{"out.edge", "out.ele", "out.face", "out.mesh",
                                                       "out.msh", "out.node", "out.vtu"});
  auto stream = [&](auto write) {
    std::ostringstream os;
    write(os, m);
    return os.str();
  };
  CHECK(read_file(dir / "out.node") == stream([](auto& os, auto& x) { sharpmesh::write_tetgen_node(os, x); }));
  CHECK(read_file(dir / "out.ele") == stream([](auto& os, auto& x) { sharpmesh::write_tetgen_ele(os, x); }));
  CHECK(read_file(dir / "out.face") == stream([](auto& os, auto& x) { sharpmesh::write_tetgen_face(os, x); }));
  CHECK(read_file(dir / "out.edge") == stream([](auto& os, auto& x) { sharpmesh::write_tetgen_edge(os, x); }));
  CHECK(read_file(dir / "out.vtu") == stream([](auto& os, auto& x) { sharpmesh::write_vtu(os, x); }));
  CHECK(read_file(dir / "out.mesh") == stream([](auto& os, auto& x) { sharpmesh::write_medit(os, x); }));
  CHECK(read_file(dir / "out.msh") == stream([](auto& os, auto& x) { sharpmesh::write_gmsh(os, x); }));

  CHECK(sharpmesh::write_mesh(m, dir / "none", {}).empty());
  CHECK(sharpmesh::write_mesh(m, dir / "v", {"vtu"}) == std::vector<std::string>{dir / "v.vtu"});
  CHECK(entries(dir.path()).size() == 8);
  CHECK(sharpmesh::mesh_formats().size() == 4);
}

TEST_CASE("an unknown format or a malformed mesh is refused before anything is written") {
  TempDir dir("mesh-args");
  CHECK_THROWS_WITH_AS(sharpmesh::write_mesh(cube_mesh(), dir / "out", {"vtu", "stl"}),
                       "unknown mesh format 'stl' (known: node, vtu, mesh, msh)", std::invalid_argument);
  CHECK_THROWS_AS(sharpmesh::mesh_files(dir / "out", {"VTU"}), std::invalid_argument);
  TetMesh bad = cube_mesh();
  bad.faces[0].v[0] = 1000;
  CHECK_THROWS_AS(sharpmesh::write_mesh(bad, dir / "out", kAll), std::invalid_argument);
  CHECK(entries(dir.path()).empty());
}

TEST_CASE("a missing directory is a std::runtime_error naming the file and the cause; nothing is created") {
  TempDir dir("mesh-nodir");
  const std::string prefix = dir / "no/such/dir/out";
  try {
    sharpmesh::write_mesh(cube_mesh(), prefix, kAll);
    FAIL("no exception");
  } catch (const std::system_error& e) {  // a std::runtime_error
    const std::string what = e.what();
    CHECK(what.find(prefix + ".node") != std::string::npos);
    CHECK(what.find("No such file or directory") != std::string::npos);
    CHECK(e.code() == std::errc::no_such_file_or_directory);
  }
  CHECK(entries(dir.path()).empty());
  CHECK_THROWS_AS(sharpmesh::write_vtu(cube_mesh(), dir / "no/x.vtu"), std::runtime_error);
  CHECK_THROWS_AS(sharpmesh::write_tetgen(cube_mesh(), dir / "no/x"), std::runtime_error);
  CHECK(entries(dir.path()).empty());
}

TEST_CASE("a write that fails midway (file size limit: EFBIG) leaves every old file of the set intact") {
  TempDir dir("mesh-efbig");
  const TetMesh small = cube_mesh();
  const TetMesh big = row_mesh(400);
  sharpmesh::write_mesh(small, dir / "out", kAll);
  const auto before = snapshot(dir);
  REQUIRE(before.size() == 7);

  // The new files' sizes; every one is larger than the old one of the same name.
  std::vector<std::size_t> sizes;
  {
    TempDir probe("mesh-probe");
    for (const auto& p : sharpmesh::write_mesh(big, probe / "out", kAll))
      sizes.push_back(std::filesystem::file_size(p));
  }
  REQUIRE(sizes.size() == 7);
  std::size_t largest = 0, largest_at = 0, smallest = sizes[0];
  for (std::size_t i = 0; i < sizes.size(); ++i) {
    if (sizes[i] > largest) largest = sizes[i], largest_at = i;
    smallest = std::min(smallest, sizes[i]);
  }
  REQUIRE(largest_at > 0);  // the failure then happens after earlier files were written

  // Limit 1: the first file already fails. Limit 2: only the largest (a later) file fails.
  std::size_t below_largest = 0;
  for (std::size_t i = 0; i < sizes.size(); ++i)
    if (i != largest_at) below_largest = std::max(below_largest, sizes[i]);
  REQUIRE(below_largest < largest);
  for (rlim_t limit : {rlim_t(smallest / 2), rlim_t(below_largest + (largest - below_largest) / 2)}) {
    CAPTURE(limit);
    {
      FileSizeLimit guard(limit);
      try {
        sharpmesh::write_mesh(big, dir / "out", kAll);
        FAIL("no exception");
      } catch (const std::system_error& e) {
        CHECK(e.code() == std::errc::file_too_large);
        CHECK(std::string(e.what()).find(dir / "out.") != std::string::npos);
      }
    }
    CHECK(snapshot(dir) == before);  // same names (no temporaries) and same content
  }
  // Without the limit the same call succeeds and replaces all seven.
  sharpmesh::write_mesh(big, dir / "out", kAll);
  const auto after = snapshot(dir);
  REQUIRE(after.size() == 7);
  for (const auto& [name, content] : after) CHECK(content != before.at(name));
}

TEST_CASE("an exception from a later file's writer replaces no file of the set") {
  TempDir dir("mesh-throw");
  write_text(dir / "a", "old a");
  write_text(dir / "b", "old b");
  write_text(dir / "c", "old c");
  sharpmesh::detail::WriteSet set;
  set.add(dir / "a", [](std::ostream& os) { os << "new a"; });
  set.add(dir / "b", [](std::ostream& os) { os << "new b"; });
  set.add(dir / "c", [](std::ostream& os) {
    os << "half of c";
    throw std::runtime_error("writer failed");
  });
  CHECK_THROWS_WITH_AS(set.commit(), "writer failed", std::runtime_error);
  CHECK(entries(dir.path()) == std::vector<std::string>{"a", "b", "c"});
  CHECK(read_file(dir / "a") == "old a");
  CHECK(read_file(dir / "b") == "old b");
  CHECK(read_file(dir / "c") == "old c");
  CHECK_THROWS_AS(set.add(dir / "b", [](std::ostream&) {}), std::invalid_argument);
}

TEST_CASE("a directory in the way of one file is refused before any file of the set is replaced") {
  TempDir dir("mesh-dir");
  sharpmesh::write_mesh(cube_mesh(), dir / "out", {"node"});
  const auto before = snapshot(dir);
  std::filesystem::create_directory(dir / "out.vtu");
  CHECK_THROWS_AS(sharpmesh::write_mesh(row_mesh(3), dir / "out", kAll), std::system_error);
  CHECK(std::filesystem::is_directory(dir / "out.vtu"));
  std::filesystem::remove(dir / "out.vtu");
  CHECK(snapshot(dir) == before);
}
