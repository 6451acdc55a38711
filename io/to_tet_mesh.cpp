#include "sharpmesh/io/to_tet_mesh.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

namespace sharpmesh {

TetMesh to_tet_mesh(const MeshStore& store, const Regions& regions,
                    std::span<const MeshTriangleOnFace> face_triangles) {
  TetMesh m;
  const Delaunay3& dt = store.delaunay();
  const std::size_t n = store.num_vertices();
  m.points.reserve(n);
  m.point_owner_dim.reserve(n);
  m.point_owner_id.reserve(n);
  m.point_kind.reserve(n);
  // The store works in the Plc's normalised coordinates; the mesh is written in the
  // input's (Plc::to_input: an exact power of two, the identity for ordinary inputs).
  // Vertices the coarsening stage removed (MeshStore::is_removed) are left out and the
  // others numbered densely, in id order.
  const Plc& plc = store.plc();
  std::vector<std::uint32_t> id(n, ~std::uint32_t(0));
  for (Index v = 0; v < n; ++v) {
    if (store.is_removed(v)) continue;
    id[v] = static_cast<std::uint32_t>(m.points.size());
    m.points.push_back(plc.to_input(store.point(v)));
    const VertexRecord& r = store.vertex(v);
    m.point_owner_dim.push_back(static_cast<std::int8_t>(r.owner.dim));
    m.point_owner_id.push_back(
        r.owner.dim == FeatureDim::volume ? -1 : static_cast<std::int32_t>(r.owner.id));
    m.point_kind.push_back(static_cast<TetMesh::PointKind>(r.kind));
  }
  m.tets.reserve(dt.num_finite_tets());
  dt.for_each_finite_tet([&](Delaunay3::TetId t) {
    // Delaunay3's finite tets have orient3d(a,b,c,d) > 0; TetMesh wants the opposite
    // (right-handed), so two vertices swap.
    m.tets.push_back({id[dt.tet_vertex(t, 0)], id[dt.tet_vertex(t, 1)], id[dt.tet_vertex(t, 3)],
                      id[dt.tet_vertex(t, 2)]});
  });
  m.tet_region = regions.tet_attributes(dt);  // the same enumeration order
  for (const MeshEdgeOnSegment& e : mesh_subsegment_edges(store))
    m.edges.push_back({{id[e.v[0]], id[e.v[1]]}, static_cast<int>(e.segment)});
  for (const MeshTriangleOnFace& f : face_triangles)
    m.faces.push_back({{id[f.v[0]], id[f.v[1]], id[f.v[2]]}, static_cast<int>(f.face)});
  return m;
}

TetMesh to_tet_mesh(const MeshStore& store) {
  const std::vector<MeshTriangleOnFace> faces = mesh_face_triangles(store);
  return to_tet_mesh(store, compute_regions(store, faces), faces);
}

TetMesh drop_regions(const TetMesh& full, const Regions& regions, const Delaunay3& dt) {
  std::vector<char> keep;
  keep.reserve(full.tets.size());
  dt.for_each_finite_tet([&](Delaunay3::TetId t) {
    keep.push_back(!regions.regions()[regions.region_of_tet(t)].dropped());
  });
  TetMesh m;
  std::vector<std::uint32_t> id(full.points.size(), ~std::uint32_t(0));
  std::vector<std::array<std::uint32_t, 3>> kept_faces;
  std::vector<std::array<std::uint32_t, 2>> kept_edges;
  for (std::size_t i = 0; i < full.tets.size(); ++i) {
    if (!keep[i]) continue;
    const auto& t = full.tets[i];
    for (std::uint32_t v : t)
      if (id[v] == ~std::uint32_t(0)) id[v] = 0;
    for (int a = 0; a < 4; ++a) {
      std::array<std::uint32_t, 3> f{};
      int k = 0;
      for (int b = 0; b < 4; ++b)
        if (b != a) f[k++] = t[b];
      std::sort(f.begin(), f.end());
      kept_faces.push_back(f);
      for (int b = a + 1; b < 4; ++b)
        kept_edges.push_back({std::min(t[a], t[b]), std::max(t[a], t[b])});
    }
  }
  std::sort(kept_faces.begin(), kept_faces.end());
  kept_faces.erase(std::unique(kept_faces.begin(), kept_faces.end()), kept_faces.end());
  std::sort(kept_edges.begin(), kept_edges.end());
  kept_edges.erase(std::unique(kept_edges.begin(), kept_edges.end()), kept_edges.end());
  std::uint32_t next = 0;
  for (std::size_t v = 0; v < full.points.size(); ++v) {
    if (id[v] == ~std::uint32_t(0)) continue;
    id[v] = next++;
    m.points.push_back(full.points[v]);
    if (!full.point_owner_dim.empty()) {
      m.point_owner_dim.push_back(full.point_owner_dim[v]);
      m.point_owner_id.push_back(full.point_owner_id[v]);
    }
    if (!full.point_kind.empty()) m.point_kind.push_back(full.point_kind[v]);
    if (!full.point_marker.empty()) m.point_marker.push_back(full.point_marker[v]);
  }
  for (std::size_t i = 0; i < full.tets.size(); ++i) {
    if (!keep[i]) continue;
    const auto& t = full.tets[i];
    m.tets.push_back({id[t[0]], id[t[1]], id[t[2]], id[t[3]]});
    if (!full.tet_region.empty()) m.tet_region.push_back(full.tet_region[i]);
    if (!full.tet_quality.empty()) m.tet_quality.push_back(full.tet_quality[i]);
  }
  for (const TetMesh::Face& f : full.faces) {
    std::array<std::uint32_t, 3> s = f.v;
    std::sort(s.begin(), s.end());
    if (std::binary_search(kept_faces.begin(), kept_faces.end(), s))
      m.faces.push_back({{id[f.v[0]], id[f.v[1]], id[f.v[2]]}, f.marker});
  }
  for (const TetMesh::Edge& e : full.edges) {
    const std::array<std::uint32_t, 2> s{std::min(e.v[0], e.v[1]), std::max(e.v[0], e.v[1])};
    if (std::binary_search(kept_edges.begin(), kept_edges.end(), s))
      m.edges.push_back({{id[e.v[0]], id[e.v[1]]}, e.marker});
  }
  return m;
}

TetMesh domain_mesh(const MeshStore& store) {
  const std::vector<MeshTriangleOnFace> faces = mesh_face_triangles(store);
  const Regions regions = compute_regions(store, faces);
  TetMesh full = to_tet_mesh(store, regions, faces);
  if (!regions.encloses_volume()) return full;
  return drop_regions(full, regions, store.delaunay());
}

}  // namespace sharpmesh
