#include "sharpmesh/modules/conformity.hpp"

#include "sharpmesh/kernels/predicates.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <utility>

namespace sharpmesh {

namespace {

std::uint64_t key(Index a, Index b) { return (std::uint64_t(a) << 32) | b; }
std::uint64_t undirected(Index a, Index b) { return a < b ? key(a, b) : key(b, a); }

bool has(const std::vector<std::uint64_t>& sorted, std::uint64_t k) {
  return std::binary_search(sorted.begin(), sorted.end(), k);
}

double projected_area(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& normal) {
  return 0.5 * std::abs((b - a).cross(c - a).dot(normal));
}

// The undirected keys of the subsegments of `segments`.
std::vector<std::uint64_t> subsegment_keys(const MeshStore& store,
                                           std::span<const Index> segments) {
  std::vector<std::uint64_t> out;
  std::vector<Subsegment> subs;
  for (Index s : segments) {
    store.subsegments(s, subs);
    for (const Subsegment& sub : subs) out.push_back(undirected(sub.a, sub.b));
  }
  std::sort(out.begin(), out.end());
  return out;
}

ConformityReport::FaceDefect check_face(const MeshStore& store, Index f,
                                        std::span<const MeshTriangleOnFace> tris, double far,
                                        std::size_t& mesh_only) {
  const Plc& plc = store.plc();
  const PlcFace& face = plc.face(f);
  ConformityReport::FaceDefect d;
  d.face = f;
  d.triangles = tris.size();

  std::vector<std::uint64_t> directed;
  directed.reserve(3 * tris.size());
  double area = 0;
  std::vector<std::array<Index, 3>> sorted_tris;
  sorted_tris.reserve(tris.size());
  for (const MeshTriangleOnFace& t : tris) {
    std::array<Index, 3> v = t.v;
    sorted_tris.push_back(v);
    const Vec3 a = store.point(v[0]), b = store.point(v[1]), c = store.point(v[2]);
    const Vec3 apex = (a + b + c) / 3.0 + far * face.normal;
    // Shewchuk: orient3d(a,b,c,apex) < 0 iff a, b, c run counterclockwise seen from apex.
    const Sign s = orient3d(a.data(), b.data(), c.data(), apex.data());
    if (s == Sign::zero) {
      ++d.flat_triangles;
      continue;
    }
    if (s == Sign::positive) std::swap(v[1], v[2]);
    directed.push_back(key(v[0], v[1]));
    directed.push_back(key(v[1], v[2]));
    directed.push_back(key(v[2], v[0]));
    area += projected_area(a, b, c, face.normal);
  }
  std::sort(directed.begin(), directed.end());
  for (std::size_t i = 1; i < directed.size(); ++i)
    if (directed[i] == directed[i - 1]) ++d.repeated_edges;
  directed.erase(std::unique(directed.begin(), directed.end()), directed.end());

  const std::vector<std::uint64_t> boundary = subsegment_keys(store, face.boundary_segments);
  const std::vector<std::uint64_t> interior = subsegment_keys(store, face.interior_segments);
  for (std::uint64_t e : directed) {
    const Index u = static_cast<Index>(e >> 32), w = static_cast<Index>(e & 0xFFFFFFFFu);
    if (!has(directed, key(w, u)) && !has(boundary, undirected(u, w))) ++d.open_edges;
  }
  for (std::uint64_t e : boundary) {
    const Index u = static_cast<Index>(e >> 32), w = static_cast<Index>(e & 0xFFFFFFFFu);
    const int uses = int(has(directed, key(u, w))) + int(has(directed, key(w, u)));
    if (uses != 1) ++d.uncovered_boundary;
  }
  for (std::uint64_t e : interior) {
    const Index u = static_cast<Index>(e >> 32), w = static_cast<Index>(e & 0xFFFFFFFFu);
    if (!has(directed, key(u, w)) || !has(directed, key(w, u))) ++d.uncovered_interior;
  }

  double face_area = 0;
  for (const auto& t : plc.face_triangles(f))
    face_area += projected_area(plc.point(t[0]), plc.point(t[1]), plc.point(t[2]), face.normal);
  d.area_deviation = face_area > 0 ? std::abs(area - face_area) / face_area : 1.0;

  // Information: face-mesh triangles that the 3D mesh does not have.
  std::sort(sorted_tris.begin(), sorted_tris.end());
  if (store.face_meshes().built() && f < store.face_meshes().size()) {
    const FaceTriangulation& fm = store.face_meshes().mesh(f);
    fm.for_each_inside_triangle([&](FaceTriangulation::TriangleId t) {
      std::array<Index, 3> g{};
      for (int i = 0; i < 3; ++i) g[i] = static_cast<Index>(fm.global_id(fm.vertex(t, i)));
      std::sort(g.begin(), g.end());
      if (!std::binary_search(sorted_tris.begin(), sorted_tris.end(), g)) ++mesh_only;
    });
  }
  return d;
}

bool defective(const ConformityReport::FaceDefect& d, double tolerance) {
  return d.triangles == 0 || d.open_edges || d.uncovered_boundary || d.uncovered_interior ||
         d.repeated_edges || d.flat_triangles || !(d.area_deviation <= tolerance);
}

}  // namespace

ConformityReport check_conformity(const MeshStore& store,
                                  std::span<const MeshTriangleOnFace> face_triangles,
                                  const ConformityOptions& options) {
  ConformityReport r;
  const Plc& plc = store.plc();

  std::vector<Subsegment> subs;
  const Delaunay3& d3 = store.delaunay();
  for (Index s = 0; s < plc.num_segments(); ++s) {
    if (!options.box && plc.segment(s).box) continue;
    store.subsegments(s, subs);
    for (const Subsegment& sub : subs) {
      ++r.num_subsegments;
      // From the newer endpoint: input vertices can have huge stars.
      if (d3.find_edge(std::max(sub.a, sub.b), std::min(sub.a, sub.b)) == Delaunay3::kNoTet) {
        ++r.missing_subsegments;
        if (r.missing_examples.size() < options.max_examples) r.missing_examples.push_back(sub);
      }
    }
  }

  // face_triangles may come in any order: group them by face.
  std::vector<MeshTriangleOnFace> tris(face_triangles.begin(), face_triangles.end());
  std::stable_sort(
      tris.begin(), tris.end(),
      [](const MeshTriangleOnFace& a, const MeshTriangleOnFace& b) { return a.face < b.face; });
  r.num_face_triangles = tris.size();
  const double far = std::max(1.0, (plc.box_hi() - plc.box_lo()).norm());
  r.num_faces = 0;
  std::size_t begin = 0;
  for (Index f = 0; f < plc.num_faces(); ++f) {
    std::size_t end = begin;
    while (end < tris.size() && tris[end].face == f) ++end;
    if (!options.box && plc.face(f).box) {
      begin = end;
      continue;
    }
    ++r.num_faces;
    const ConformityReport::FaceDefect d =
        check_face(store, f, std::span(tris).subspan(begin, end - begin), far,
                   r.face_mesh_triangles_not_in_mesh);
    begin = end;
    if (std::isfinite(d.area_deviation))
      r.max_area_deviation = std::max(r.max_area_deviation, d.area_deviation);
    if (defective(d, options.area_tolerance)) {
      ++r.uncovered_faces;
      if (r.uncovered_examples.size() < options.max_examples) r.uncovered_examples.push_back(d);
    }
  }

  // Tets lying flat in a face: two of their triangles on the same face.
  {
    std::vector<std::pair<std::array<Index, 3>, Index>> on_face;
    on_face.reserve(tris.size());
    for (const MeshTriangleOnFace& t : tris) on_face.push_back({t.v, t.face});  // v sorted
    std::sort(on_face.begin(), on_face.end());
    const Delaunay3& dt = store.delaunay();
    dt.for_each_finite_tet([&](Delaunay3::TetId t) {
      // Only a tet with four vertices on input features can have two triangles on a face.
      for (int j = 0; j < 4; ++j)
        if (store.vertex(dt.tet_vertex(t, j)).owner.dim == FeatureDim::volume) return;
      std::array<Index, 4> faces{kNoIndex, kNoIndex, kNoIndex, kNoIndex};
      for (int i = 0; i < 4; ++i) {
        std::array<Index, 3> v{};
        int k = 0;
        for (int j = 0; j < 4; ++j)
          if (j != i) v[k++] = dt.tet_vertex(t, j);
        std::sort(v.begin(), v.end());
        const auto it =
            std::lower_bound(on_face.begin(), on_face.end(), std::make_pair(v, Index(0)));
        if (it != on_face.end() && it->first == v) faces[i] = it->second;
      }
      std::sort(faces.begin(), faces.end());
      for (int i = 0; i + 1 < 4; ++i)
        if (faces[i] != kNoIndex && faces[i] == faces[i + 1]) {
          ++r.flat_tets_on_faces;
          break;
        }
    });
  }

  if (options.check_mesh_validity) {
    r.mesh_checked = true;
    r.mesh_valid = store.delaunay().is_valid(&r.mesh_invalid_reason);
  }
  return r;
}

ConformityReport check_conformity(const MeshStore& store, const ConformityOptions& options) {
  const std::vector<MeshTriangleOnFace> faces = mesh_face_triangles(store);
  return check_conformity(store, faces, options);
}

std::string ConformityReport::summary() const {
  std::ostringstream os;
  os.precision(3);
  if (conforms()) {
    os << "conformity: ok (" << num_subsegments << " subsegments are mesh edges, " << num_faces
       << " faces are unions of " << num_face_triangles << " mesh triangles"
       << (mesh_checked ? ", the 3D mesh is valid" : ", validity of the 3D mesh not checked")
       << ")";
    return os.str();
  }
  os << "conformity: FAILED";
  if (missing_subsegments) {
    os << "\n  " << missing_subsegments << " of " << num_subsegments
       << " subsegments are not edges of the 3D mesh, e.g.";
    for (const Subsegment& s : missing_examples)
      os << " segment " << s.segment << " (" << s.a << "-" << s.b << ")";
  }
  if (uncovered_faces) {
    os << "\n  " << uncovered_faces << " of " << num_faces
       << " faces are not unions of 3D mesh triangles, e.g.";
    for (const FaceDefect& d : uncovered_examples) {
      os << "\n    face " << d.face << ": " << d.triangles << " mesh triangles";
      if (d.open_edges) os << ", " << d.open_edges << " open edges";
      if (d.uncovered_boundary)
        os << ", " << d.uncovered_boundary << " boundary subsegments uncovered";
      if (d.uncovered_interior)
        os << ", " << d.uncovered_interior << " interior subsegments uncovered";
      if (d.repeated_edges) os << ", " << d.repeated_edges << " overlapping edges";
      if (d.flat_triangles) os << ", " << d.flat_triangles << " triangles perpendicular to it";
      os << ", area off by " << d.area_deviation << " (relative)";
    }
  }
  if (flat_tets_on_faces)
    os << "\n  " << flat_tets_on_faces
       << " tets lie flat in an input face (all four vertices on it)";
  if (!mesh_valid) os << "\n  the 3D mesh is not valid: " << mesh_invalid_reason;
  return os.str();
}

}  // namespace sharpmesh
