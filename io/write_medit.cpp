#include "sharpmesh/io/write_medit.hpp"

#include "sharpmesh/io/detail/text_out.hpp"
#include "sharpmesh/io/detail/writers.hpp"

namespace sharpmesh {
namespace detail {

static void medit(std::ostream& os, const TetMesh& mesh) {
  TextOut out(os);
  out << "MeshVersionFormatted 2\n\nDimension 3\n";
  if (!mesh.points.empty()) {
    const bool ref = !mesh.point_marker.empty();
    out << "\nVertices\n" << mesh.points.size() << '\n';
    for (std::size_t i = 0; i < mesh.points.size(); ++i) {
      const auto& p = mesh.points[i];
      out << p.x() << ' ' << p.y() << ' ' << p.z() << ' ' << (ref ? mesh.point_marker[i] : 0)
          << '\n';
    }
  }
  if (!mesh.edges.empty()) {
    out << "\nEdges\n" << mesh.edges.size() << '\n';
    for (const auto& e : mesh.edges)
      out << e.v[0] + 1 << ' ' << e.v[1] + 1 << ' ' << e.marker << '\n';
  }
  if (!mesh.faces.empty()) {
    out << "\nTriangles\n" << mesh.faces.size() << '\n';
    for (const auto& f : mesh.faces)
      out << f.v[0] + 1 << ' ' << f.v[1] + 1 << ' ' << f.v[2] + 1 << ' ' << f.marker << '\n';
  }
  if (!mesh.tets.empty()) {
    const bool ref = !mesh.tet_region.empty();
    out << "\nTetrahedra\n" << mesh.tets.size() << '\n';
    for (std::size_t i = 0; i < mesh.tets.size(); ++i) {
      const auto& t = mesh.tets[i];
      out << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << ' ' << t[3] + 1 << ' '
          << (ref ? mesh.tet_region[i] : 0) << '\n';
    }
  }
  out << "\nEnd\n";
  out.flush();
}

void add_medit(WriteSet& set, const TetMesh& mesh, const std::string& path) {
  set.add(path, [&mesh](std::ostream& os) { medit(os, mesh); });
}

}  // namespace detail

void write_medit(std::ostream& os, const TetMesh& mesh) {
  validate(mesh);
  detail::medit(os, mesh);
}

void write_medit(const TetMesh& mesh, const std::string& path) {
  validate(mesh);
  detail::WriteSet set;
  detail::add_medit(set, mesh, path);
  set.commit();
}

}  // namespace sharpmesh
