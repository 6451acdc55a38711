// What the readers and Plc::build say about bad or doubtful input (issue 15): vertices by
// the file's own ids, the line of the defect, warnings for hole points that remove
// nothing and for unknown Medit sections, refusal of a node header claiming more
// attributes than the file holds and of files that are not regular files; and the
// streaming reader reads every format exactly as the in-memory parser does.
#include "sharpmesh/io/read_input.hpp"
#include "sharpmesh/io/read_surface.hpp"
#include "sharpmesh/io/read_tetgen.hpp"
#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/log.hpp"
#include "sharpmesh/modules/plc.hpp"

#include <doctest/doctest.h>
#include <spdlog/sinks/ostream_sink.h>

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

using namespace sharpmesh;
namespace fs = std::filesystem;

namespace {

fs::path scratch() {
  static const fs::path dir = [] {
    const fs::path d = fs::temp_directory_path() / ("sharpmesh-reader-messages-" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

fs::path write(const std::string& name, const std::string& text) {
  const fs::path p = scratch() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p;
}

bool contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// The message of the InputError that `f` throws (empty if none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

// Captures the library's log while alive.
struct LogCapture {
  std::ostringstream text;
  std::shared_ptr<spdlog::logger> previous = logger();
  LogCapture() {
    auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(text);
    auto l = std::make_shared<spdlog::logger>("capture", sink);
    l->set_level(spdlog::level::warn);
    set_logger(l);
  }
  ~LogCapture() { set_logger(previous); }
};

const char* kPyramidNodes = "5 3 0 0\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n5 0.5 0.5 1\n";
const char* kPyramidFacets =
    "5 0\n1\n4 1 2 3 4\n1\n3 1 5 2\n1\n3 2 3 5\n1\n3 3 4 5\n1\n3 4 5 1\n";

}  // namespace

TEST_CASE("Plc::build names vertices by the file's own ids") {
  // 1-based .poly: the fifth node repeats the second.
  std::string what = error_of([] {
    Plc::build(parse_tetgen("5 3 0 0\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n5 1 0 0\n0\n0\n0\n",
                            "dup.poly", TetgenFormat::poly));
  });
  CHECK(contains(what, "dup.poly:6: duplicate points: vertex 2 (line 3) and vertex 5 (line 6)"));
  // 0-based: the same file numbered from 0.
  what = error_of([] {
    Plc::build(parse_tetgen("5 3 0 0\n0 0 0 0\n1 1 0 0\n2 1 1 0\n3 0 1 0\n4 1 0 0\n0\n0\n0\n",
                            "dup0.poly", TetgenFormat::poly));
  });
  CHECK(contains(what, "vertex 1 (line 3) and vertex 4 (line 6)"));
  // OBJ (1-based; v4 is on no face, so the PLC drops it): v5 touches the first triangle
  // inside, and is named 5, not by its PLC id 3.
  const PlcInput obj = parse_input(
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 9 9 9\nv 0.2 0.2 0\nv 0.2 0.2 1\nv 0.3 0.2 1\n"
      "f 1 2 3\nf 5 6 7\n",
      "touch.obj", ReadOptions{});
  CHECK(obj.point_ids == std::vector<std::int64_t>{1, 2, 3, 5, 6, 7});
  what = error_of([&] { Plc::build(obj); });
  CHECK(contains(what, "vertex 5 (line 5) (0.2, 0.2, 0) lies in face 0"));
  // A facet edge through another vertex of it, in the file's ids.
  what = error_of([] {
    Plc::build(parse_tetgen("4 3 0 0\n1 0 0 0\n2 2 0 0\n3 1 1 0\n4 1 0 0\n1 0\n2\n3 1 2 3\n1 4\n0\n0\n",
                            "on.poly", TetgenFormat::poly));
  });
  CHECK(contains(what, "vertex 4 (line 5) lies on edge (1, 2)"));
}

TEST_CASE("hole points that remove nothing are warned about with their lines") {
  LogCapture log;
  // A facet hole point outside its facet (line 10).
  Plc::build(parse_tetgen(std::string(kPyramidNodes) +
                              "5 0\n1 1\n4 1 2 3 4\n1 7 7 0\n1\n3 1 5 2\n1\n3 2 3 5\n1\n3 3 4 5\n"
                              "1\n3 4 5 1\n0\n0\n",
                          "fh.poly", TetgenFormat::poly));
  CHECK(contains(log.text.str(), "fh.poly:10: facet 0: hole point 0 (7, 7, 0) lies outside the facet"));
  // A hole point inside its facet removes a region and is not reported.
  log.text.str("");
  Plc::build(parse_tetgen("8 3 0 0\n1 0 0 0\n2 4 0 0\n3 4 4 0\n4 0 4 0\n5 1 1 0\n6 3 1 0\n7 3 3 0\n"
                          "8 1 3 0\n1 0\n2 1\n4 1 2 3 4\n4 5 6 7 8\n1 2 2 0\n0\n0\n",
                          "in.poly", TetgenFormat::poly));
  CHECK(!contains(log.text.str(), "hole point"));
  // A volume hole outside the input's bounding box (line 19).
  log.text.str("");
  Plc::build(parse_tetgen(std::string(kPyramidNodes) + kPyramidFacets + "1\n1 5 5 5\n0\n",
                          "vh.poly", TetgenFormat::poly));
  CHECK(contains(log.text.str(), "vh.poly:19: volume hole 1 at (5, 5, 5) lies outside"));
}

TEST_CASE("a node header claiming more attributes than the file holds is refused") {
  const std::string what = error_of([] {
    parse_tetgen("5 3 1000000000 0\n1 0 0 0\n2 1 0 0\n3 1 1 0\n4 0 1 0\n5 0.5 0.5 1\n", "a.node",
                 TetgenFormat::node);
  });
  CHECK(contains(what, "a.node:1: the header claims 1000000000 attributes"));
  // Attributes left out at the end of the lines are still fine (TetGen fills 0).
  CHECK_NOTHROW(parse_tetgen("2 3 2 0\n1 0 0 0\n2 1 0 0 5\n", "b.node", TetgenFormat::node));
}

TEST_CASE("an OFF face short of indices is reported on its own line") {
  const std::string what = error_of([] {
    parse_off("OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n4 0 1 2\n3 0 1 3\n3 0 2 3\n3 1 2 3\n",
              "short.off");
  });
  CHECK(contains(what, "short.off:7: face 0 has fewer than its 4 vertex indices"));
  // A list wrapped onto the next line, and ending there, is still read.
  const SurfaceMesh m =
      parse_off("OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1\n2 3\n", "wrapped.off");
  REQUIRE(m.faces.size() == 1);
  CHECK(m.faces[0].vertices.size() == 4);
}

TEST_CASE("an unknown Medit section is a warning, once per keyword") {
  LogCapture log;
  const SurfaceMesh m = parse_medit(
      "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\n"
      "FancyThing\n1 2 3\nTriangles\n1\n1 2 3 1\nFancyThing\n4 5\nEnd\n",
      "u.mesh");
  CHECK(m.faces.size() == 1);
  const std::string text = log.text.str();
  CHECK(contains(text, "u.mesh:9: unknown Medit section 'FancyThing' skipped"));
  CHECK(text.find("FancyThing") == text.rfind("FancyThing"));
  // Known sections that are skipped say nothing.
  log.text.str("");
  parse_medit("MeshVersionFormatted 2\nDimension 3\nVertices\n3\n0 0 0 0\n1 0 0 0\n0 1 0 0\n"
              "Corners\n1\n1\nTriangles\n1\n1 2 3 1\nEnd\n",
              "k.mesh");
  CHECK(log.text.str().empty());
}

TEST_CASE("a FIFO, a directory or a device is refused at once, not read") {
  const fs::path fifo = scratch() / "f.poly";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  const auto start = std::chrono::steady_clock::now();
  std::string what = error_of([&] { read_input(fifo.string()); });
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(5));
  CHECK(contains(what, "not a regular file (a FIFO)"));
  fs::create_directories(scratch() / "d.off");
  what = error_of([&] { read_input((scratch() / "d.off").string()); });
  CHECK(contains(what, "it is a directory"));
  fs::create_symlink("/dev/null", scratch() / "dev.poly");
  what = error_of([&] { read_input((scratch() / "dev.poly").string()); });
  CHECK(contains(what, "not a regular file (a device)"));
}

TEST_CASE("reading a file streams it and gives what parsing its bytes gives") {
  const auto same = [](const PlcInput& a, const PlcInput& b) {
    if (a.points != b.points || a.point_lines != b.point_lines || a.point_ids != b.point_ids ||
        a.facets.size() != b.facets.size() || a.index_base != b.index_base)
      return false;
    for (std::size_t f = 0; f < a.facets.size(); ++f)
      if (a.facets[f].polygons != b.facets[f].polygons || a.facets[f].line != b.facets[f].line ||
          a.facets[f].marker != b.facets[f].marker)
        return false;
    return true;
  };
  const auto check = [&](const std::string& name, const std::string& text) {
    CAPTURE(name);
    const fs::path p = write(name, text);
    const PlcInput streamed = read_input(p.string());
    const PlcInput parsed = parse_input(text, p.string(), ReadOptions{});
    CHECK(same(streamed, parsed));
    CHECK(streamed.files == std::vector<std::string>{p.string()});
    return streamed;
  };
  // A comment line longer than the reader's 1 MiB chunk, and enough lines to cross chunks.
  std::string poly = "# " + std::string((1 << 20) + 17, 'c') + "\n" + kPyramidNodes;
  for (int i = 0; i < 40000; ++i) poly += "# filler line " + std::to_string(i) + "\n";
  poly += std::string(kPyramidFacets) + "0\n0\n";
  CHECK(check("long.poly", poly).points.size() == 5);
  check("p.smesh", std::string(kPyramidNodes) +
                       "5 0\n4 1 2 3 4\n3 1 5 2\n3 2 3 5\n3 3 4 5\n3 4 5 1\n0\n0\n");
  check("t.off", "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 3\n3 0 2 3\n3 1 2 3\n");
  check("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 3 4\nf 2 3 4\n");
  check("t.mesh",
        "MeshVersionFormatted 2\nDimension 3\nVertices\n4\n0 0 0 0\n1 0 0 0\n0 1 0 0\n0 0 1 0\n"
        "Triangles\n4\n1 2 3 1\n1 2 4 1\n1 3 4 1\n2 3 4 1\nEnd\n");
  check("a.stl",
        "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
        "endloop\nendfacet\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
        "vertex 0 0 1\nendloop\nendfacet\nendsolid t\n");
  // A binary STL of more records than one read chunk (4096): a strip of 5000 triangles.
  std::string stl(80, ' ');
  const std::uint32_t n = 5000;
  stl.append(reinterpret_cast<const char*>(&n), 4);  // little-endian (x86)
  for (std::uint32_t i = 0; i < n; ++i) {
    const float x = static_cast<float>(i / 2), y = static_cast<float>(i % 2);
    const float v[12] = {0, 0, 1, x, y, 0, x + 1, 1 - y, 0, x + 1, y, 0};
    stl.append(reinterpret_cast<const char*>(v), sizeof v);
    stl.append(2, '\0');
  }
  check("b.stl", stl);
}
