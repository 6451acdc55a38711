#include "sharpmesh/io/write_gmsh.hpp"

#include "sharpmesh/io/detail/text_out.hpp"
#include "sharpmesh/io/detail/writers.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <vector>

namespace sharpmesh {
namespace detail {
namespace {

// The elements of one dimension grouped by value (region or marker), in increasing order
// of the value; group k gets entity tag and physical tag k + 1.
struct Groups {
  std::vector<int> values;               // value of group k
  std::vector<std::vector<std::size_t>> members;  // element indices of group k
  std::vector<int> tag_of;               // entity tag of element i
};

template <class ValueOf>
Groups group(std::size_t count, ValueOf value_of) {
  std::map<int, std::vector<std::size_t>> by_value;
  for (std::size_t i = 0; i < count; ++i) by_value[value_of(i)].push_back(i);
  Groups g;
  g.tag_of.resize(count);
  for (auto& [value, members] : by_value) {
    const int tag = static_cast<int>(g.values.size()) + 1;
    for (std::size_t i : members) g.tag_of[i] = tag;
    g.values.push_back(value);
    g.members.push_back(std::move(members));
  }
  return g;
}

struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  void add(const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
};

}  // namespace

static void gmsh(std::ostream& os, const TetMesh& mesh) {
  const auto& pts = mesh.points;
  const Groups curves = group(mesh.edges.size(), [&](std::size_t i) { return mesh.edges[i].marker; });
  const Groups surfaces = group(mesh.faces.size(), [&](std::size_t i) { return mesh.faces[i].marker; });
  const Groups volumes = group(mesh.tets.size(), [&](std::size_t i) {
    return mesh.tet_region.empty() ? 0 : mesh.tet_region[i];
  });

  // Classify each node on the lowest-dimensional element containing it.
  constexpr int kNone = -1;
  std::vector<int> node_dim(pts.size(), kNone), node_tag(pts.size(), 0);
  auto classify = [&](auto const& vertices, int dim, int tag) {
    for (auto v : vertices)
      if (node_dim[v] == kNone) {
        node_dim[v] = dim;
        node_tag[v] = tag;
      }
  };
  for (std::size_t i = 0; i < mesh.edges.size(); ++i) classify(mesh.edges[i].v, 1, curves.tag_of[i]);
  for (std::size_t i = 0; i < mesh.faces.size(); ++i) classify(mesh.faces[i].v, 2, surfaces.tag_of[i]);
  for (std::size_t i = 0; i < mesh.tets.size(); ++i) classify(mesh.tets[i], 3, volumes.tag_of[i]);
  std::vector<std::size_t> isolated;  // nodes in no element: one point entity each
  for (std::size_t v = 0; v < pts.size(); ++v)
    if (node_dim[v] == kNone) {
      isolated.push_back(v);
      node_dim[v] = 0;
      node_tag[v] = static_cast<int>(isolated.size());
    }

  TextOut out(os);
  out << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";

  out << "$PhysicalNames\n"
      << curves.values.size() + surfaces.values.size() + volumes.values.size() << '\n';
  auto names = [&](const Groups& g, int dim, const char* prefix) {
    for (std::size_t k = 0; k < g.values.size(); ++k)
      out << dim << ' ' << k + 1 << " \"" << prefix << g.values[k] << "\"\n";
  };
  names(curves, 1, "segment_");
  names(surfaces, 2, "face_");
  names(volumes, 3, "region_");
  out << "$EndPhysicalNames\n";

  out << "$Entities\n"
      << isolated.size() << ' ' << curves.values.size() << ' ' << surfaces.values.size() << ' '
      << volumes.values.size() << '\n';
  for (std::size_t k = 0; k < isolated.size(); ++k) {
    const auto& p = pts[isolated[k]];
    out << k + 1 << ' ' << p.x() << ' ' << p.y() << ' ' << p.z() << " 0\n";
  }
  auto entities = [&](const Groups& g, auto const& vertices_of) {
    for (std::size_t k = 0; k < g.values.size(); ++k) {
      Box box;
      for (std::size_t i : g.members[k])
        for (auto v : vertices_of(i)) box.add(pts[v]);
      out << k + 1 << ' ' << box.lo.x() << ' ' << box.lo.y() << ' ' << box.lo.z() << ' '
          << box.hi.x() << ' ' << box.hi.y() << ' ' << box.hi.z() << " 1 " << k + 1 << " 0\n";
    }
  };
  entities(curves, [&](std::size_t i) { return mesh.edges[i].v; });
  entities(surfaces, [&](std::size_t i) { return mesh.faces[i].v; });
  entities(volumes, [&](std::size_t i) { return mesh.tets[i]; });
  out << "$EndEntities\n";

  // Nodes, bucketed by entity: points, then curves, surfaces, volumes, by tag.
  const std::size_t base[4] = {0, isolated.size(), isolated.size() + curves.values.size(),
                               isolated.size() + curves.values.size() + surfaces.values.size()};
  const std::size_t num_entities = base[3] + volumes.values.size();
  std::vector<std::size_t> start(num_entities + 1, 0);
  auto key = [&](std::size_t v) { return base[node_dim[v]] + std::size_t(node_tag[v] - 1); };
  for (std::size_t v = 0; v < pts.size(); ++v) ++start[key(v) + 1];
  for (std::size_t e = 0; e < num_entities; ++e) start[e + 1] += start[e];
  std::vector<std::size_t> order(pts.size());
  {
    std::vector<std::size_t> fill(start.begin(), start.end() - 1);
    for (std::size_t v = 0; v < pts.size(); ++v) order[fill[key(v)]++] = v;
  }
  std::size_t blocks = 0;
  for (std::size_t e = 0; e < num_entities; ++e) blocks += start[e + 1] > start[e] ? 1 : 0;
  out << "$Nodes\n" << blocks << ' ' << pts.size() << ' ' << (pts.empty() ? 0 : 1) << ' '
      << pts.size() << '\n';
  for (int dim = 0; dim <= 3; ++dim) {
    const std::size_t end = dim < 3 ? base[dim + 1] : num_entities;
    for (std::size_t e = base[dim]; e < end; ++e) {
      if (start[e + 1] == start[e]) continue;
      out << dim << ' ' << e - base[dim] + 1 << " 0 " << start[e + 1] - start[e] << '\n';
      for (std::size_t j = start[e]; j < start[e + 1]; ++j) out << order[j] + 1 << '\n';
      for (std::size_t j = start[e]; j < start[e + 1]; ++j) {
        const auto& p = pts[order[j]];
        out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
      }
    }
  }
  out << "$EndNodes\n";

  const std::size_t num_elements = mesh.edges.size() + mesh.faces.size() + mesh.tets.size();
  out << "$Elements\n"
      << curves.values.size() + surfaces.values.size() + volumes.values.size() << ' '
      << num_elements << ' ' << (num_elements ? 1 : 0) << ' ' << num_elements << '\n';
  std::size_t element_tag = 0;
  auto elements = [&](const Groups& g, int dim, int type, auto const& vertices_of) {
    for (std::size_t k = 0; k < g.values.size(); ++k) {
      out << dim << ' ' << k + 1 << ' ' << type << ' ' << g.members[k].size() << '\n';
      for (std::size_t i : g.members[k]) {
        out << ++element_tag;
        for (auto v : vertices_of(i)) out << ' ' << v + 1;
        out << '\n';
      }
    }
  };
  elements(curves, 1, 1, [&](std::size_t i) { return mesh.edges[i].v; });
  elements(surfaces, 2, 2, [&](std::size_t i) { return mesh.faces[i].v; });
  elements(volumes, 3, 4, [&](std::size_t i) { return mesh.tets[i]; });
  out << "$EndElements\n";
  out.flush();
}

void add_gmsh(WriteSet& set, const TetMesh& mesh, const std::string& path) {
  set.add(path, [&mesh](std::ostream& os) { gmsh(os, mesh); });
}

}  // namespace detail

void write_gmsh(std::ostream& os, const TetMesh& mesh) {
  validate(mesh);
  detail::gmsh(os, mesh);
}

void write_gmsh(const TetMesh& mesh, const std::string& path) {
  validate(mesh);
  detail::WriteSet set;
  detail::add_gmsh(set, mesh, path);
  set.commit();
}

}  // namespace sharpmesh
