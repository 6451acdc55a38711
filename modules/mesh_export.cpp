#include "sharpmesh/modules/mesh_export.hpp"

#include "sharpmesh/kernels/predicates.hpp"

#include <algorithm>
#include <iterator>

namespace sharpmesh {

std::vector<MeshEdgeOnSegment> mesh_subsegment_edges(const MeshStore& store) {
  std::vector<MeshEdgeOnSegment> out;
  std::vector<Subsegment> subs;
  std::vector<Index> nb;
  for (Index s = 0; s < store.plc().num_segments(); ++s) {
    store.subsegments(s, subs);
    for (const Subsegment& sub : subs) {
      store.neighbors(sub.a, nb);
      if (std::binary_search(nb.begin(), nb.end(), sub.b)) out.push_back({{sub.a, sub.b}, s});
    }
  }
  return out;
}

namespace {

// The input faces containing vertex v (sorted ids), by its owner.
void faces_of_vertex(const MeshStore& store, Index v, std::vector<Index>& out) {
  out.clear();
  const FeatureRef o = store.vertex(v).owner;
  const Plc& plc = store.plc();
  switch (o.dim) {
    case FeatureDim::vertex: {
      const auto f = plc.faces_at(o.id);
      out.assign(f.begin(), f.end());
      break;
    }
    case FeatureDim::segment: {
      const auto f = plc.faces_of_segment(o.id);
      out.assign(f.begin(), f.end());
      break;
    }
    case FeatureDim::face: out.push_back(o.id); break;
    case FeatureDim::volume: break;
  }
  std::sort(out.begin(), out.end());
}

bool centroid_in_face(const Plc& plc, Index f, const Vec3& c) {
  const PlcFace& face = plc.face(f);
  auto project = [&](const Vec3& p) {
    const Vec3 d = p - face.origin;
    return std::array<double, 2>{d.dot(face.u), d.dot(face.v)};
  };
  const auto pc = project(c);
  for (const auto& tri : plc.face_triangles(f)) {
    const auto a = project(plc.point(tri[0])), b = project(plc.point(tri[1])),
               d = project(plc.point(tri[2]));
    // Triangles run counterclockwise about the normal: inside or on the boundary.
    if (orient2d(a.data(), b.data(), pc.data()) != Sign::negative &&
        orient2d(b.data(), d.data(), pc.data()) != Sign::negative &&
        orient2d(d.data(), a.data(), pc.data()) != Sign::negative)
      return true;
  }
  return false;
}

}  // namespace

std::vector<MeshTriangleOnFace> mesh_face_triangles(const MeshStore& store) {
  std::vector<MeshTriangleOnFace> out;
  const Delaunay3& dt = store.delaunay();
  std::vector<Index> f0, f1, f2, f01, common;
  dt.for_each_finite_face([&](Delaunay3::TetId t, int i) {
    std::array<Index, 3> v{};
    int k = 0;
    for (int j = 0; j < 4; ++j)
      if (j != i) v[k++] = dt.tet_vertex(t, j);
    faces_of_vertex(store, v[0], f0);
    if (f0.empty()) return;
    faces_of_vertex(store, v[1], f1);
    faces_of_vertex(store, v[2], f2);
    f01.clear();
    common.clear();
    std::set_intersection(f0.begin(), f0.end(), f1.begin(), f1.end(), std::back_inserter(f01));
    std::set_intersection(f01.begin(), f01.end(), f2.begin(), f2.end(), std::back_inserter(common));
    if (common.empty()) return;
    const Vec3 c = (store.point(v[0]) + store.point(v[1]) + store.point(v[2])) / 3.0;
    for (Index f : common)
      if (centroid_in_face(store.plc(), f, c)) {
        std::sort(v.begin(), v.end());
        out.push_back({v, f});
        break;
      }
  });
  std::sort(out.begin(), out.end(), [](const MeshTriangleOnFace& x, const MeshTriangleOnFace& y) {
    return x.face != y.face ? x.face < y.face : x.v < y.v;
  });
  return out;
}

}  // namespace sharpmesh
