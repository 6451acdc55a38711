// The written files open in the tools people load them into: gmsh (-check, on .msh and
// .mesh), meshio (all four formats: counts, data, exact coordinates, positive volumes),
// TetGen (-r reconstructs the mesh from .node/.ele/.face/.edge) and VTK's XML reader (what
// ParaView uses). Each case is in the doctest suite needs:<tool>, reported as skipped by
// ctest where the tool is missing (tests/test_inputs.hpp); tools/install-deps.sh installs
// them all.
#include "sharpmesh/io/write_mesh.hpp"

#include "tests/io/writer_fixture.hpp"

#include "tests/test_inputs.hpp"

#include <doctest/doctest.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <optional>
#include <sstream>

using namespace writer_test;
using sharpmesh::test::python_with;
using sharpmesh::TetMesh;

namespace {

// Runs a shell command with stdout and stderr to files; returns the exit status.
int run(const std::string& command, const std::string& out, const std::string& err) {
  const std::string full = command + " >'" + out + "' 2>'" + err + "' </dev/null";
  const int status = std::system(full.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The test mesh with its isolated point at an ordinary position (gmsh's duplicate-node
// check uses a tolerance relative to the bounding box, which the fixture's extreme
// coordinates make infinite).
TetMesh tool_mesh() {
  TetMesh m = cube_mesh();
  m.points[8] = Eigen::Vector3d(0.5, -1000.25, 3.0);
  return m;
}

struct Written {
  TempDir dir{"external"};
  TetMesh mesh = tool_mesh();
  Written() { sharpmesh::write_mesh(mesh, dir / "m", {"node", "vtu", "mesh", "msh"}); }
};

std::vector<std::string> error_lines(const std::string& text) {
  std::vector<std::string> out;
  for (const auto& l : lines_of(text))
    if (l.rfind("Error", 0) == 0) out.push_back(l);
  return out;
}

}  // namespace

TEST_CASE("gmsh -check accepts the .msh and the .mesh file" * doctest::test_suite("needs:gmsh")) {
  Written w;
  for (const std::string name : {"m.msh", "m.mesh"}) {
    CAPTURE(name);
    const int rc = run("gmsh -check '" + (w.dir / name) + "'", w.dir / "gmsh.out", w.dir / "gmsh.err");
    const std::string log = read_file(w.dir / "gmsh.out") + read_file(w.dir / "gmsh.err");
    CAPTURE(log);
    CHECK(rc == 0);
    CHECK(error_lines(log).empty());  // gmsh reports problems as "Error : ..." and exits 0
    CHECK(log.find("Done checking mesh coherence") != std::string::npos);
    CHECK(log.find("Done reading") != std::string::npos);
    if (name == "m.msh") {
      CHECK(log.find("9 nodes") != std::string::npos);
      CHECK(log.find("30 elements") != std::string::npos);
    } else {
      CHECK(log.find("6 tetrahedra") != std::string::npos);
      CHECK(log.find("12 triangles") != std::string::npos);
    }
  }
}

TEST_CASE("meshio reads all four formats: counts, markers, exact coordinates, positive volumes"
          * doctest::test_suite("needs:meshio")) {
  const auto py = python_with("meshio");
  REQUIRE(py);
  Written w;
  const std::string script = R"PY(
import sys, meshio, numpy as np
d = sys.argv[1]
for name in ["m.msh", "m.vtu", "m.mesh", "m.node"]:
    m = meshio.read(d + "/" + name)
    counts = {}
    for block in m.cells:
        counts[block.type] = counts.get(block.type, 0) + len(block.data)
    tets = np.concatenate([b.data for b in m.cells if b.type == "tetra"])
    p = m.points[tets]
    vol = np.einsum("ij,ij->i", np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), p[:, 3] - p[:, 0])
    print(name, len(m.points), counts.get("tetra", 0), counts.get("triangle", 0),
          counts.get("line", 0), int((vol > 0).sum()))
    # Coordinates as exact hex strings, sorted (gmsh files may reorder the points).
    print("coords", name, " ".join(sorted(float(x).hex() for x in m.points.ravel())))
v = meshio.read(d + "/m.vtu")
print("vtu-region", " ".join(str(int(x)) for x in v.cell_data["region"][0]))
print("vtu-quality", " ".join(float(x).hex() for x in v.cell_data["quality"][0]))
print("vtu-owner", " ".join(str(int(x)) for x in v.point_data["owner_id"]))
n = meshio.read(d + "/m.node")
print("node-region", " ".join(str(int(x)) for x in n.cell_data["tetgen:ref"][0]))
print("node-marker", " ".join(str(int(x)) for x in n.point_data["tetgen:ref"]))
g = meshio.read(d + "/m.msh")
print("msh-names", " ".join(sorted(g.field_data.keys())))
)PY";
  write_text(w.dir / "read_meshio.py", script);
  const int rc = run(*py + " '" + (w.dir / "read_meshio.py") + "' '" + w.dir.path().string() + "'",
                     w.dir / "py.out", w.dir / "py.err");
  const std::string out = read_file(w.dir / "py.out");
  CAPTURE(out);
  CAPTURE(read_file(w.dir / "py.err"));
  REQUIRE(rc == 0);

  std::map<std::string, std::vector<std::string>> rows;
  for (const auto& l : lines_of(out)) {
    auto t = split(l);
    if (t.empty()) continue;
    std::string key = t[0];
    if (key == "coords") key += " " + t[1], t.erase(t.begin());
    t.erase(t.begin());
    rows[key] = t;
  }
  const TetMesh& m = w.mesh;
  // points, tets, triangles, lines, tets with positive volume
  CHECK(rows["m.msh"] == std::vector<std::string>{"9", "6", "12", "12", "6"});
  CHECK(rows["m.vtu"] == std::vector<std::string>{"9", "6", "0", "0", "6"});
  CHECK(rows["m.mesh"] == std::vector<std::string>{"9", "6", "12", "12", "6"});
  CHECK(rows["m.node"] == std::vector<std::string>{"9", "6", "0", "0", "6"});

  std::vector<std::string> hex;
  for (const auto& p : m.points)
    for (int k = 0; k < 3; ++k) {
      char buf[64];
      std::snprintf(buf, sizeof buf, "%a", p[k]);
      hex.push_back(buf);
    }
  // Python's float.hex and C's %a spell values alike only up to formatting details;
  // compare values, parsed exactly from the hex digits.
  auto values_of = [](const std::vector<std::string>& v) {
    std::vector<double> out;
    for (const auto& s : v) out.push_back(std::strtod(s.c_str(), nullptr));
    std::sort(out.begin(), out.end());
    return out;
  };
  const auto want = values_of(hex);
  for (const std::string name : {"m.msh", "m.vtu", "m.mesh", "m.node"}) {
    CAPTURE(name);
    const auto got = values_of(rows["coords " + name]);
    REQUIRE(got.size() == want.size());
    for (std::size_t i = 0; i < got.size(); ++i) CHECK(same_bits(got[i], want[i]));
  }

  auto ints = [](const std::vector<std::string>& v) {
    std::vector<long long> out;
    for (const auto& s : v) out.push_back(parse_int(s));
    return out;
  };
  CHECK(ints(rows["vtu-region"]) == std::vector<long long>(m.tet_region.begin(), m.tet_region.end()));
  CHECK(ints(rows["node-region"]) == std::vector<long long>(m.tet_region.begin(), m.tet_region.end()));
  CHECK(ints(rows["vtu-owner"]) == std::vector<long long>(m.point_owner_id.begin(), m.point_owner_id.end()));
  CHECK(ints(rows["node-marker"]) == std::vector<long long>(m.point_marker.begin(), m.point_marker.end()));
  const auto q = values_of(rows["vtu-quality"]);
  auto want_q = m.tet_quality;
  std::sort(want_q.begin(), want_q.end());
  REQUIRE(q.size() == want_q.size());
  for (std::size_t i = 0; i < q.size(); ++i) CHECK(same_bits(q[i], want_q[i]));
  const auto& names = rows["msh-names"];
  CHECK(names.size() == 12 + 6 + 2);
  CHECK(std::find(names.begin(), names.end(), "region_-4") != names.end());
  CHECK(std::find(names.begin(), names.end(), "face_5") != names.end());
  CHECK(std::find(names.begin(), names.end(), "segment_11") != names.end());
}

TEST_CASE("TetGen reconstructs the mesh from .node/.ele/.face/.edge (tetgen -r)"
          * doctest::test_suite("needs:tetgen")) {
  Written w;
  const int rc = run("cd '" + w.dir.path().string() + "' && tetgen -rNEF m", w.dir / "tg.out", w.dir / "tg.err");
  const std::string log = read_file(w.dir / "tg.out") + read_file(w.dir / "tg.err");
  CAPTURE(log);
  CHECK(rc == 0);
  for (const char* f : {"Opening m.node", "Opening m.ele", "Opening m.face", "Opening m.edge",
                        "Input points: 9", "Input tetrahedra: 6", "Mesh tetrahedra: 6"})
    CHECK(log.find(f) != std::string::npos);
}

TEST_CASE("VTK's XML reader (ParaView's) reads the .vtu: counts, cell type, arrays, positive volumes"
          * doctest::test_suite("needs:vtk")) {
  const auto py = python_with("vtk");
  REQUIRE(py);
  Written w;
  const std::string script = R"PY(
import sys, vtk
r = vtk.vtkXMLUnstructuredGridReader()
r.SetFileName(sys.argv[1])
r.Update()
g = r.GetOutput()
print("errors", r.GetErrorCode())
print("counts", g.GetNumberOfPoints(), g.GetNumberOfCells())
print("types", " ".join(str(g.GetCellType(i)) for i in range(g.GetNumberOfCells())))
cd, pd = g.GetCellData(), g.GetPointData()
print("cell", " ".join(sorted(cd.GetArrayName(i) for i in range(cd.GetNumberOfArrays()))))
print("point", " ".join(sorted(pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays()))))
print("region", " ".join(str(int(cd.GetArray("region").GetValue(i))) for i in range(g.GetNumberOfCells())))
q = vtk.vtkMeshQuality()
q.SetInputData(g)
q.SetTetQualityMeasureToVolume()
q.Update()
a = q.GetOutput().GetCellData().GetArray("Quality")
print("positive", sum(1 for i in range(a.GetNumberOfTuples()) if a.GetValue(i) > 0))
)PY";
  write_text(w.dir / "read_vtu.py", script);
  const int rc = run(*py + " '" + (w.dir / "read_vtu.py") + "' '" + (w.dir / "m.vtu") + "'", w.dir / "vtk.out",
                     w.dir / "vtk.err");
  const std::string out = read_file(w.dir / "vtk.out");
  const std::string err = read_file(w.dir / "vtk.err");
  CAPTURE(out);
  CAPTURE(err);
  REQUIRE(rc == 0);
  CHECK(err.find("ERROR") == std::string::npos);
  std::map<std::string, std::string> rows;
  for (const auto& l : lines_of(out)) {
    const auto sp = l.find(' ');
    if (sp != std::string::npos) rows[l.substr(0, sp)] = l.substr(sp + 1);
  }
  CHECK(rows["errors"] == "0");
  CHECK(rows["counts"] == "9 6");
  CHECK(rows["types"] == "10 10 10 10 10 10");
  CHECK(rows["cell"] == "quality region");
  CHECK(rows["point"] == "kind marker owner_dim owner_id");
  CHECK(rows["region"] == "7 7 7 -4 -4 -4");
  CHECK(rows["positive"] == "6");
}
