#include "sharpmesh/modules/collar_check.hpp"

#include "sharpmesh/kernels/constructions.hpp"
#include "sharpmesh/kernels/face_triangulation.hpp"
#include "sharpmesh/modules/collar.hpp"
#include "sharpmesh/modules/detail/spatial_index.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <utility>

namespace sharpmesh {
namespace {

std::string num(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

std::string name(const MeshStore& store, Index v) {
  const VertexRecord& r = store.vertex(v);
  std::string s = std::to_string(v) + " (" + std::string(to_string(r.kind));
  switch (r.owner.dim) {
    case FeatureDim::vertex:
      s += ", input point " + std::to_string(r.owner.id);
      break;
    case FeatureDim::segment:
      s += ", on segment " + std::to_string(r.owner.id);
      break;
    case FeatureDim::face:
      s += ", in face " + std::to_string(r.owner.id);
      break;
    case FeatureDim::volume:
      s += ", in the volume";
      break;
  }
  return s + ")";
}

std::string simplex_name(const MeshStore& store, const CollarSimplex& x) {
  std::string s = x.dim == 1 ? "collar subsegment of segment " + std::to_string(x.segment)
                             : "collar triangle of piece " + std::to_string(x.piece) + " (face " +
                                   std::to_string(x.face) + ")";
  s += " [";
  for (int i = 0; i <= x.dim; ++i) s += (i ? ", " : "") + name(store, x.vertices[i]);
  return s + "]";
}

// Collects violations of one property, up to the limit.
struct Sink {
  std::vector<CollarViolation>& out;
  std::size_t limit;
  std::size_t count = 0;
  bool full() const { return limit != 0 && count >= limit; }
  void add(int property, Index vertex, std::string what) {
    if (full()) return;
    ++count;
    out.push_back({property, vertex, std::move(what)});
  }
};

Aabb ball_box(const Vec3& c, double r) { return {c - Vec3::Constant(r), c + Vec3::Constant(r)}; }

// The face's pieces, by face.
std::map<Index, std::vector<Index>> pieces_by_face(const CollarRecords& collar) {
  std::map<Index, std::vector<Index>> out;
  for (Index p = 0; p < collar.num_pieces(); ++p) out[collar.piece(p).face].push_back(p);
  return out;
}

// The store ids of a piece's vertices (base and chain), sorted, unique.
std::vector<Index> piece_vertices(const CollarPiece& p) {
  std::vector<Index> v(p.chain.begin(), p.chain.end());
  v.push_back(p.base_a);
  if (p.base_b != kNoIndex) v.push_back(p.base_b);
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  return v;
}

double feature_distance(const Plc& plc, const FeatureRef& f, const Vec3& x) {
  switch (f.dim) {
    case FeatureDim::vertex:
      return (x - plc.point(f.id)).norm();
    case FeatureDim::segment:
      return distance_point_segment(x, plc.point(plc.segment(f.id).a),
                                    plc.point(plc.segment(f.id).b));
    case FeatureDim::face: {
      double best = std::numeric_limits<double>::infinity();
      for (const auto& t : plc.face_triangles(f.id))
        best = std::min(
            best, distance_point_triangle(x, plc.point(t[0]), plc.point(t[1]), plc.point(t[2])));
      return best;
    }
    case FeatureDim::volume:
      break;
  }
  return std::numeric_limits<double>::infinity();
}

std::string feature_name(const FeatureRef& f) {
  switch (f.dim) {
    case FeatureDim::vertex:
      return "input point " + std::to_string(f.id);
    case FeatureDim::segment:
      return "segment " + std::to_string(f.id);
    case FeatureDim::face:
      return "face " + std::to_string(f.id);
    case FeatureDim::volume:
      break;
  }
  return "the volume";
}

double polygon_area(const MeshStore& store, const std::vector<Index>& poly, const Vec3& n) {
  double a = 0;
  const Vec3 o = store.point(poly[0]);
  for (std::size_t i = 1; i + 1 < poly.size(); ++i)
    a += (store.point(poly[i]) - o).cross(store.point(poly[i + 1]) - o).dot(n);
  return 0.5 * std::abs(a);
}

}  // namespace

std::vector<CollarSimplex> collar_simplices(const MeshStore& store) {
  const Plc& plc = store.plc();
  const CollarRecords& collar = store.collar();
  std::vector<CollarSimplex> out;
  std::vector<Subsegment> subs;
  for (Index s = 0; s < plc.num_segments(); ++s) {
    if (plc.segment(s).box) continue;
    store.subsegments(s, subs);
    for (const Subsegment& sub : subs) {
      if (!store.collar().is_collar_subsegment(store, sub)) continue;
      CollarSimplex x;
      x.dim = 1;
      x.vertices = {sub.a, sub.b, kNoIndex};
      x.segment = s;
      x.center = 0.5 * (store.point(sub.a) + store.point(sub.b));
      x.radius = 0.5 * store.length(sub);
      out.push_back(x);
    }
  }
  const FaceMeshes& fm = store.face_meshes();
  for (const auto& [f, pieces] : pieces_by_face(collar)) {
    // Per vertex of the face's pieces: the pieces having it.
    std::map<Index, std::vector<Index>> of_vertex;
    for (Index p : pieces)
      for (Index v : piece_vertices(collar.piece(p))) of_vertex[v].push_back(p);
    const FaceTriangulation& mesh = fm.mesh(f);
    mesh.for_each_inside_triangle([&](FaceTriangulation::TriangleId t) {
      std::array<Index, 3> g{};
      for (int i = 0; i < 3; ++i) g[i] = mesh.global_id(mesh.vertex(t, i));
      const std::vector<Index>* lists[3];
      for (int i = 0; i < 3; ++i) {
        const auto it = of_vertex.find(g[i]);
        if (it == of_vertex.end()) return;
        lists[i] = &it->second;
      }
      Index piece = kNoIndex;
      for (Index p : *lists[0])
        if (std::binary_search(lists[1]->begin(), lists[1]->end(), p) &&
            std::binary_search(lists[2]->begin(), lists[2]->end(), p)) {
          piece = p;
          break;
        }
      if (piece == kNoIndex) {
        // Corners of several pieces: a collar triangle when it lies in the collar region
        // all the same (across the common side of two pieces that the face mesh flipped):
        // its centroid inside one of the corners' pieces.
        const Vec3 centroid = (store.point(g[0]) + store.point(g[1]) + store.point(g[2])) / 3;
        for (int i = 0; i < 3 && piece == kNoIndex; ++i)
          for (Index p : *lists[i])
            if (in_piece_region(store, collar.piece(p), centroid)) {
              piece = p;
              break;
            }
      }
      if (piece == kNoIndex) return;
      CollarSimplex x;
      x.dim = 2;
      x.vertices = g;
      x.face = f;
      x.piece = piece;
      const Vec3 a = store.point(g[0]), b = store.point(g[1]), c = store.point(g[2]);
      x.center = circumcenter(a, b, c);
      x.radius = std::max({(a - x.center).norm(), (b - x.center).norm(), (c - x.center).norm()});
      out.push_back(x);
    });
  }
  return out;
}

std::vector<CollarViolation> check_collar_angles(const MeshStore& store,
                                                 const CollarCheckOptions& options) {
  std::vector<CollarViolation> out;
  Sink sink{out, options.max_violations};
  const CollarRecords& collar = store.collar();
  auto check = [&](Index prev, Index at, Index next, const std::string& what) {
    const Vec3 u = store.point(prev) - store.point(at), w = store.point(next) - store.point(at);
    const double c = u.dot(w) / (u.norm() * w.norm());
    if (!(c <= options.slack))
      sink.add(1, kNoIndex,
               "(i) collar segments meet at an acute angle of " +
                   num(std::acos(std::clamp(c, -1.0, 1.0)) * 180 / std::numbers::pi) +
                   " degrees at " + name(store, at) + ": " + what + ", towards " +
                   name(store, prev) + " and " + name(store, next));
  };
  for (const auto& [f, pieces] : pieces_by_face(collar)) {
    // Within a piece.
    for (Index p : pieces) {
      const CollarPiece& piece = collar.piece(p);
      const auto& ch = piece.chain;
      for (std::size_t j = 1; j + 1 < ch.size(); ++j)
        check(ch[j - 1], ch[j], ch[j + 1], "consecutive edges of piece " + std::to_string(p));
      if (ch.size() > 3 && ch.front() == ch.back())
        check(ch[ch.size() - 2], ch[0], ch[1], "closing edges of piece " + std::to_string(p));
    }
    // Across pieces at a shared collar point, on the collar's boundary.
    std::set<std::pair<Index, Index>> interface;
    for (Index p : pieces) {
      const CollarPiece& piece = collar.piece(p);
      if (piece.kind != CollarPieceKind::strip) continue;
      interface.insert(std::minmax(piece.base_a, piece.chain.front()));
      interface.insert(std::minmax(piece.base_b, piece.chain.back()));
    }
    struct End {
      Index piece, other;
    };
    std::map<Index, std::vector<End>> at;
    for (Index p : pieces) {
      const auto& ch = collar.piece(p).chain;
      for (std::size_t j = 0; j + 1 < ch.size(); ++j) {
        if (interface.count(std::minmax(ch[j], ch[j + 1]))) continue;
        at[ch[j]].push_back({p, ch[j + 1]});
        at[ch[j + 1]].push_back({p, ch[j]});
      }
    }
    for (const auto& [v, ends] : at) {
      if (store.vertex(v).kind != VertexKind::collar) continue;
      for (std::size_t i = 0; i < ends.size(); ++i)
        for (std::size_t j = i + 1; j < ends.size(); ++j)
          if (ends[i].piece != ends[j].piece)
            check(ends[i].other, v, ends[j].other,
                  "edges of pieces " + std::to_string(ends[i].piece) + " and " +
                      std::to_string(ends[j].piece) + " in face " + std::to_string(f));
    }
  }
  return out;
}

std::vector<CollarViolation> check_collar_disks(const MeshStore& store, bool protecting,
                                                const CollarCheckOptions& options) {
  std::vector<CollarViolation> out;
  Sink sink{out, options.max_violations};
  const CollarRecords& collar = store.collar();
  const FaceMeshes& fm = store.face_meshes();
  for (const auto& [f, pieces] : pieces_by_face(collar)) {
    const Vec3 n = store.plc().face(f).normal.normalized();
    const FaceTriangulation& mesh = fm.mesh(f);
    std::vector<Index> verts;
    std::vector<Aabb> boxes;
    for (FaceTriangulation::VertexId v = 0; v < mesh.num_vertices(); ++v) {
      const Index g = mesh.global_id(v);
      if (g == FaceTriangulation::kNoGlobalId) continue;
      verts.push_back(g);
      boxes.push_back(Aabb::of_point(store.point(g)));
    }
    const AabbTree tree(boxes);
    for (Index p : pieces) {
      const CollarPiece& piece = collar.piece(p);
      for (std::size_t e = 0; e + 1 < piece.chain.size(); ++e) {
        const Index x = piece.chain[e], y = piece.chain[e + 1];
        const CollarDisk d =
            protecting ? piece.disks[e] : diametral_disk(store.point(x), store.point(y));
        tree.query(ball_box(d.center, d.radius), [&](std::size_t i) {
          const Index v = verts[i];
          if (v == x || v == y) return;
          const Vec3 q = store.point(v) - d.center;
          const double dist = (q - q.dot(n) * n).norm();
          if (dist < d.radius * (1 - options.slack))
            sink.add(2, v,
                     std::string("(ii) the ") + (protecting ? "protecting" : "diametral") +
                         " disk of collar segment " + std::to_string(e) + " of piece " +
                         std::to_string(p) + " (face " + std::to_string(f) + ", " + name(store, x) +
                         " - " + name(store, y) + ") contains " + name(store, v) + " at " +
                         num(dist / d.radius) + " of its radius");
        });
      }
    }
  }
  return out;
}

std::vector<CollarViolation> check_collar_circumballs(const MeshStore& store,
                                                      const CollarCheckOptions& options) {
  std::vector<CollarViolation> out;
  Sink sink{out, options.max_violations};
  std::vector<Aabb> boxes(store.num_vertices());
  for (Index v = 0; v < store.num_vertices(); ++v) boxes[v] = Aabb::of_point(store.point(v));
  const AabbTree tree(boxes);
  for (const CollarSimplex& x : collar_simplices(store)) {
    const Vec3 a = store.point(x.vertices[0]), b = store.point(x.vertices[1]);
    tree.query(ball_box(x.center, x.radius), [&](std::size_t i) {
      const Index v = static_cast<Index>(i);
      for (int k = 0; k <= x.dim; ++k)
        if (x.vertices[k] == v) return;
      const Vec3 p = store.point(v);
      bool inside;
      if (x.dim == 1)
        inside = in_diametral_sphere(a.data(), b.data(), p.data()) == Sign::positive;
      else
        inside = (p - x.center).norm() < x.radius * (1 - options.slack);
      if (inside)
        sink.add(3, v,
                 "(iii) the circumball of the " + simplex_name(store, x) + " contains " +
                     name(store, v) + " at " + num((p - x.center).norm() / x.radius) +
                     " of its radius");
    });
  }
  return out;
}

std::vector<CollarViolation> check_collar_disjoint_features(const MeshStore& store,
                                                            const CollarCheckOptions& options) {
  std::vector<CollarViolation> out;
  Sink sink{out, options.max_violations};
  const Plc& plc = store.plc();
  std::vector<FeatureRef> features;
  std::vector<Aabb> boxes;
  for (Index v = 0; v < plc.num_input_points(); ++v) {
    features.push_back({FeatureDim::vertex, v});
    boxes.push_back(Aabb::of_point(plc.point(v)));
  }
  for (Index s = 0; s < plc.num_segments(); ++s) {
    if (plc.segment(s).box) continue;
    features.push_back({FeatureDim::segment, s});
    Aabb b = Aabb::of_point(plc.point(plc.segment(s).a));
    b.extend(plc.point(plc.segment(s).b));
    boxes.push_back(b);
  }
  for (Index f = 0; f < plc.num_faces(); ++f) {
    if (plc.face(f).box) continue;
    features.push_back({FeatureDim::face, f});
    Aabb b;
    for (Index v : plc.face(f).vertices) b.extend(plc.point(v));
    boxes.push_back(b);
  }
  const AabbTree tree(boxes);
  for (const CollarSimplex& x : collar_simplices(store)) {
    FeatureRef owners[3];
    for (int k = 0; k <= x.dim; ++k) owners[k] = store.vertex(x.vertices[k]).owner;
    tree.query(ball_box(x.center, x.radius), [&](std::size_t i) {
      const FeatureRef& g = features[i];
      for (int k = 0; k <= x.dim; ++k)
        if (!plc.disjoint(g, owners[k])) return;
      const double d = feature_distance(plc, g, x.center);
      if (d < x.radius * (1 - options.slack))
        sink.add(4, kNoIndex,
                 "(iv) the circumball of the " + simplex_name(store, x) + " meets " +
                     feature_name(g) + ", disjoint from it, at " + num(d / x.radius) +
                     " of its radius from the centre");
    });
  }
  return out;
}

std::vector<CollarViolation> check_collar_pieces(const MeshStore& store,
                                                 const CollarCheckOptions& options) {
  std::vector<CollarViolation> out;
  Sink sink{out, options.max_violations};
  const CollarRecords& collar = store.collar();
  std::vector<double> covered(collar.num_pieces(), 0.0);
  std::vector<std::size_t> triangles(collar.num_pieces(), 0);
  for (const CollarSimplex& x : collar_simplices(store)) {
    if (x.dim != 2) continue;
    const Vec3 a = store.point(x.vertices[0]), b = store.point(x.vertices[1]),
               c = store.point(x.vertices[2]);
    covered[x.piece] += 0.5 * (b - a).cross(c - a).norm();
    ++triangles[x.piece];
  }
  for (Index p = 0; p < collar.num_pieces(); ++p) {
    const CollarPiece& piece = collar.piece(p);
    std::vector<Index> poly;
    piece_polygon(piece, poly);
    const double area = polygon_area(store, poly, store.plc().face(piece.face).normal);
    if (triangles[p] == 0 || std::abs(covered[p] - area) > 1e3 * options.slack * area)
      sink.add(0, kNoIndex,
               "the collar triangles of piece " + std::to_string(p) + " (face " +
                   std::to_string(piece.face) + ", " + std::to_string(triangles[p]) +
                   " triangles) cover " + num(covered[p]) + " of its area " + num(area) +
                   ": the piece is not a union of face triangles without a vertex inside");
  }
  return out;
}

std::vector<CollarViolation> check_lemma7(const MeshStore& store,
                                          const CollarCheckOptions& options) {
  std::vector<CollarViolation> out = check_collar_angles(store, options);
  for (auto part :
       {check_collar_disks(store, false, options), check_collar_circumballs(store, options),
        check_collar_disjoint_features(store, options)})
    out.insert(out.end(), part.begin(), part.end());
  return out;
}

std::vector<CollarViolation> check_lemma8(const MeshStore& store,
                                          const CollarCheckOptions& options) {
  std::vector<CollarViolation> out = check_collar_circumballs(store, options);
  for (auto part : {check_collar_angles(store, options), check_collar_disks(store, true, options)})
    out.insert(out.end(), part.begin(), part.end());
  return out;
}

std::string to_string(const std::vector<CollarViolation>& violations) {
  std::string s;
  for (const CollarViolation& v : violations) s += v.what + "\n";
  return s;
}

}  // namespace sharpmesh
