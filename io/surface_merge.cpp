// surface_to_plc: from a polygon soup to a PlcInput (declared in io/read_surface.hpp).
//
// 1. Weld vertices with identical coordinates (-0 == +0).
// 2. Classify each face exactly: planar (all vertices on the plane of its first three
//    non-collinear ones, and simple in that plane), lineal (all vertices collinear: zero
//    area), or other (non-planar or self-intersecting polygons, kept as they are).
// 3. Group faces with union-find across edges shared by exactly two faces: two planar
//    faces join when exactly coplanar, with the same marker, and on opposite sides of
//    the shared edge (a fold — both on one side — never merges). A lineal face joins
//    the group of a planar neighbour: it is a zero-width sliver whose vertices then
//    appear on the group's boundary, so the T-junction it covered stays conforming.
// 4. Per group, orient every face counterclockwise in the plane's projection, cancel
//    opposite directed edges, and trace the remaining edges into loops: one outer loop
//    (counterclockwise) and hole loops (clockwise), each hole with an exactly verified
//    hole point. A group whose boundary is not a set of simple disjoint loops (a vertex
//    where the region touches itself) is emitted face by face instead.
#include "sharpmesh/io/detail/hole_point.hpp"
#include "sharpmesh/io/read_surface.hpp"
#include "sharpmesh/kernels/predicates.hpp"
#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/log.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cstring>
#include <numeric>
#include <optional>
#include <unordered_map>

namespace sharpmesh {
namespace {

using P3 = PlcInput::Point;
using detail::orient;
using detail::Vec2;

struct WeldKeyHash {
  std::size_t operator()(const std::array<double, 3>& p) const {
    std::uint64_t h = 0x9e3779b97f4a7c15ull;
    for (double x : p) {
      std::uint64_t bits;
      std::memcpy(&bits, &x, 8);
      h ^= bits + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    }
    return static_cast<std::size_t>(h);
  }
};

enum class Kind : std::uint8_t { planar, lineal, other };

struct Face {
  std::vector<std::uint32_t> v;  // welded ids, no repeated consecutive ids
  Kind kind = Kind::other;
  int axis = 2;  // planar: the canonical projection axis of its plane
  int sign = 0;  // orientation in that projection (lineal: assigned when it joins a group)
  std::array<std::uint32_t, 3> ref{};  // planar: three non-collinear vertices
  int marker = 0;
  int line = 0;
  std::size_t input = 0;  // index of the input face
};

class Merger {
 public:
  Merger(const std::vector<P3>& points, bool merge) : p_(points), merge_(merge) {}

  std::vector<Face> faces;

  // Orientation of a, b, c projected along `axis`.
  int orient_axis(const P3& a, const P3& b, const P3& c, int axis) const {
    return orient(detail::project(a, axis), detail::project(b, axis), detail::project(c, axis));
  }
  // The first axis (z, x, y) along which the plane of a, b, c projects without
  // degenerating: depends only on the plane, so coplanar faces share it. -1: collinear.
  int canonical_axis(const P3& a, const P3& b, const P3& c) const {
    for (int axis : {2, 0, 1}) {
      if (orient_axis(a, b, c, axis) != 0) return axis;
    }
    return -1;
  }

  std::vector<Vec2> projected(const std::vector<std::uint32_t>& ids, int axis) const {
    std::vector<Vec2> out;
    out.reserve(ids.size());
    for (auto id : ids) out.push_back(detail::project(p_[id], axis));
    return out;
  }

  static bool simple(const std::vector<Vec2>& q, const std::vector<std::uint32_t>& ids) {
    const std::size_t n = q.size();
    std::vector<std::uint32_t> sorted = ids;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) return false;
    constexpr std::size_t kMaxChecked = 128;  // O(n^2); larger polygons are trusted
    if (n > kMaxChecked) return true;
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2 &a = q[i], &b = q[(i + 1) % n], &c = q[(i + 2) % n];
      // Consecutive edges meet only at their shared vertex.
      if (detail::on_segment(a, b, c) || detail::on_segment(b, c, a)) return false;
      for (std::size_t j = i + 2; j < n; ++j) {
        if ((j + 1) % n == i) continue;
        if (detail::segments_meet(a, b, q[j], q[(j + 1) % n])) return false;
      }
    }
    return true;
  }

  void classify(Face& f) const {
    const std::size_t n = f.v.size();
    const P3& a = p_[f.v[0]];
    const P3& b = p_[f.v[1]];
    std::size_t c = 0;
    for (std::size_t j = 2; j < n && c == 0; ++j) {
      if (canonical_axis(a, b, p_[f.v[j]]) >= 0) c = j;
    }
    if (c == 0) {
      f.kind = Kind::lineal;
      return;
    }
    for (std::size_t j = 2; j < n; ++j) {
      if (orient3d(a.data(), b.data(), p_[f.v[c]].data(), p_[f.v[j]].data()) != Sign::zero) {
        f.kind = Kind::other;  // not planar
        return;
      }
    }
    f.ref = {f.v[0], f.v[1], f.v[c]};
    f.axis = canonical_axis(a, b, p_[f.v[c]]);
    const std::vector<Vec2> q = projected(f.v, f.axis);
    if (n > 3 && !simple(q, f.v)) {
      f.kind = Kind::other;
      return;
    }
    f.sign = detail::polygon_orientation(q);
    f.kind = f.sign != 0 ? Kind::planar : Kind::other;
  }

  // Union-find over faces; the root keeps a planar face defining the group's plane.
  std::vector<std::uint32_t> parent;
  std::vector<std::int64_t> plane_face;

  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(std::uint32_t x, std::uint32_t y) {
    x = find(x);
    y = find(y);
    if (x == y) return;
    if (x > y) std::swap(x, y);
    parent[y] = x;
    if (plane_face[x] < 0) plane_face[x] = plane_face[y];
  }
  bool coplanar(std::uint32_t gx, std::uint32_t gy) const {
    const Face& fx = faces[static_cast<std::size_t>(plane_face[gx])];
    const Face& fy = faces[static_cast<std::size_t>(plane_face[gy])];
    const double* a = p_[fx.ref[0]].data();
    const double* b = p_[fx.ref[1]].data();
    const double* c = p_[fx.ref[2]].data();
    for (auto id : fy.ref) {
      if (orient3d(a, b, c, p_[id].data()) != Sign::zero) return false;
    }
    return true;
  }

  struct EdgeUse {
    std::uint32_t face[2] = {0, 0};
    int dir[2] = {0, 0};  // +1: the face runs min -> max
    int count = 0;
  };

  void group() {
    parent.resize(faces.size());
    std::iota(parent.begin(), parent.end(), 0u);
    plane_face.assign(faces.size(), -1);
    for (std::size_t i = 0; i < faces.size(); ++i) {
      if (faces[i].kind == Kind::planar) plane_face[i] = static_cast<std::int64_t>(i);
    }
    std::unordered_map<std::uint64_t, EdgeUse> edges;
    edges.reserve(2 * faces.size());
    for (std::size_t i = 0; i < faces.size(); ++i) {
      const auto& v = faces[i].v;
      for (std::size_t k = 0; k < v.size(); ++k) {
        const std::uint32_t a = v[k], b = v[(k + 1) % v.size()];
        const std::uint64_t key = std::uint64_t(std::min(a, b)) << 32 | std::max(a, b);
        EdgeUse& e = edges[key];
        if (e.count < 2) {
          e.face[e.count] = static_cast<std::uint32_t>(i);
          e.dir[e.count] = a < b ? 1 : -1;
        }
        ++e.count;
      }
    }
    // Deterministic order: by edge key.
    std::vector<std::uint64_t> keys;
    keys.reserve(edges.size());
    for (const auto& [key, e] : edges) {
      if (e.count == 2 && e.face[0] != e.face[1]) keys.push_back(key);
    }
    std::sort(keys.begin(), keys.end());
    for (const std::uint64_t key : keys) {
      const EdgeUse& e = edges[key];
      std::uint32_t x = e.face[0], y = e.face[1];
      int dx = e.dir[0], dy = e.dir[1];
      Face* fx = &faces[x];
      Face* fy = &faces[y];
      if (fx->kind == Kind::other || fy->kind == Kind::other) continue;
      if (fx->kind == Kind::lineal && fy->kind == Kind::lineal) continue;
      if (fx->marker != fy->marker) continue;
      if (fx->kind == Kind::lineal) {
        std::swap(x, y);
        std::swap(dx, dy);
        std::swap(fx, fy);
      }
      // Now fx is planar; fy is planar or lineal.
      if (fy->kind == Kind::lineal && fy->sign == 0) {
        fy->sign = -(dx * fx->sign) * dy;  // run the edge opposite to fx
        unite(x, y);
        continue;
      }
      if (!merge_) continue;  // without merging, only slivers join a face
      const std::uint32_t gx = find(x), gy = find(y);
      if (gx == gy) continue;
      if (dx * fx->sign != -(dy * fy->sign)) continue;  // a fold: both on one side
      if (!coplanar(gx, gy)) continue;
      unite(gx, gy);
    }
  }

  struct Traced {
    std::vector<std::vector<std::uint32_t>> loops;  // outer first
    std::vector<P3> holes;
  };

  // The boundary loops of a group, or nullopt when they are not simple disjoint loops.
  std::optional<Traced> trace(const std::vector<std::uint32_t>& members, std::uint32_t root) const {
    std::unordered_map<std::uint64_t, int> directed;
    for (auto m : members) {
      const Face& f = faces[m];
      const std::size_t n = f.v.size();
      for (std::size_t k = 0; k < n; ++k) {
        std::uint32_t a = f.v[k], b = f.v[(k + 1) % n];
        if (f.sign < 0) std::swap(a, b);
        ++directed[std::uint64_t(a) << 32 | b];
      }
    }
    std::vector<std::pair<std::uint32_t, std::uint32_t>> boundary;
    for (const auto& [key, count] : directed) {
      const auto a = static_cast<std::uint32_t>(key >> 32);
      const auto b = static_cast<std::uint32_t>(key & 0xffffffffu);
      const auto it = directed.find(std::uint64_t(b) << 32 | a);
      const int net = count - (it == directed.end() ? 0 : it->second);
      if (net > 1) return std::nullopt;
      if (net == 1) boundary.emplace_back(a, b);
    }
    std::sort(boundary.begin(), boundary.end());
    std::unordered_map<std::uint32_t, std::uint32_t> next;
    next.reserve(boundary.size());
    for (const auto& [a, b] : boundary) {
      if (!next.emplace(a, b).second) return std::nullopt;  // the region touches itself at a
    }
    const Face& pf = faces[static_cast<std::size_t>(plane_face[root])];
    Traced out;
    std::unordered_map<std::uint32_t, bool> used;
    std::vector<std::vector<std::uint32_t>> holes;
    for (const auto& [start, ignored] : boundary) {
      if (used[start]) continue;
      std::vector<std::uint32_t> loop;
      std::uint32_t v = start;
      do {
        if (used[v] || loop.size() > boundary.size()) return std::nullopt;
        used[v] = true;
        loop.push_back(v);
        const auto it = next.find(v);
        if (it == next.end()) return std::nullopt;
        v = it->second;
      } while (v != start);
      if (loop.size() < 3) return std::nullopt;
      const std::vector<Vec2> q = projected(loop, pf.axis);
      if (!simple(q, loop)) return std::nullopt;  // e.g. a sliver sticking out of the region
      const int o = detail::polygon_orientation(q);
      if (o > 0) {
        if (!out.loops.empty()) return std::nullopt;  // more than one outer loop
        out.loops.push_back(std::move(loop));
      } else if (o < 0) {
        holes.push_back(std::move(loop));
      } else {
        return std::nullopt;
      }
    }
    if (out.loops.size() != 1) return std::nullopt;
    if (!holes.empty()) {
      // Hole points in the best-conditioned projection of the plane.
      const P3& a = p_[pf.ref[0]];
      const P3& b = p_[pf.ref[1]];
      const P3& c = p_[pf.ref[2]];
      const P3 normal = (b - a).cross(c - a);
      int axis = detail::projection_axis(normal);
      if (orient_axis(a, b, c, axis) == 0 || normal[axis] == 0) axis = pf.axis;
      if (normal[axis] == 0) return std::nullopt;
      std::vector<std::vector<std::uint32_t>> all = out.loops;
      all.insert(all.end(), holes.begin(), holes.end());
      for (std::size_t h = 0; h < holes.size(); ++h) {
        std::vector<std::array<Vec2, 2>> others;
        for (std::size_t l = 0; l < all.size(); ++l) {
          if (l == h + 1) continue;
          const auto& loop = all[l];
          for (std::size_t k = 0; k < loop.size(); ++k) {
            others.push_back({detail::project(p_[loop[k]], axis),
                              detail::project(p_[loop[(k + 1) % loop.size()]], axis)});
          }
        }
        const auto q = detail::point_inside_loop(projected(holes[h], axis), others, {});
        if (!q) return std::nullopt;
        out.holes.push_back(detail::lift(*q, axis, a, normal));
      }
      out.loops.insert(out.loops.end(), holes.begin(), holes.end());
    }
    return out;
  }

 private:
  const std::vector<P3>& p_;
  bool merge_;
};

}  // namespace

PlcInput surface_to_plc(const SurfaceMesh& mesh, const ReadOptions& options, SurfaceStats* stats) {
  SurfaceStats st;
  st.input_vertices = mesh.vertices.size();
  st.input_faces = mesh.faces.size();

  // 1. Weld.
  std::vector<P3> points;
  std::vector<int> lines;
  std::vector<std::int64_t> first_record;  // of each welded vertex, in mesh.vertices
  std::vector<std::uint32_t> weld(mesh.vertices.size());
  {
    std::unordered_map<std::array<double, 3>, std::uint32_t, WeldKeyHash> index;
    index.reserve(mesh.vertices.size());
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
      const P3& p = mesh.vertices[i];
      // +0.0 for -0.0, so that they weld (they compare equal).
      const std::array<double, 3> key = {p.x() + 0.0, p.y() + 0.0, p.z() + 0.0};
      const auto [it, inserted] = index.emplace(key, static_cast<std::uint32_t>(points.size()));
      if (inserted) {
        points.push_back(P3(key[0], key[1], key[2]));
        lines.push_back(i < mesh.vertex_lines.size() ? mesh.vertex_lines[i] : 0);
        first_record.push_back(static_cast<std::int64_t>(i));
      }
      weld[i] = it->second;
    }
  }
  st.welded_vertices = points.size();

  // 2. Faces on welded ids; classify.
  Merger merger(points, options.merge_coplanar);
  for (std::size_t i = 0; i < mesh.faces.size(); ++i) {
    const auto& in = mesh.faces[i];
    Face f;
    f.marker = in.marker;
    f.line = in.line;
    f.input = i;
    for (auto id : in.vertices) {
      if (id >= weld.size()) {
        throw InputError(mesh.source, in.line,
                         "face " + std::to_string(i) + ": vertex id " + std::to_string(id) +
                             " out of range (" + std::to_string(weld.size()) + " vertices)");
      }
      const std::uint32_t w = weld[id];
      if (f.v.empty() || f.v.back() != w) f.v.push_back(w);
    }
    while (f.v.size() > 1 && f.v.front() == f.v.back()) f.v.pop_back();
    if (f.v.size() < 3) {
      ++st.degenerate_faces;  // collapsed by welding
      continue;
    }
    merger.classify(f);
    if (f.kind == Kind::lineal) ++st.degenerate_faces;
    merger.faces.push_back(std::move(f));
  }

  // 3. Group.
  merger.group();
  const auto& faces = merger.faces;
  std::vector<std::vector<std::uint32_t>> groups;
  {
    std::unordered_map<std::uint32_t, std::size_t> slot;
    for (std::uint32_t i = 0; i < faces.size(); ++i) {
      const std::uint32_t r = merger.find(i);
      const auto [it, inserted] = slot.emplace(r, groups.size());
      if (inserted) groups.emplace_back();
      groups[it->second].push_back(i);
    }
  }

  // 4. Emit facets.
  PlcInput out;
  out.source = mesh.source;
  out.files.push_back(mesh.source);
  auto emit_face = [&](const Face& f) {
    PlcInput::Facet facet;
    facet.polygons.push_back(f.v);
    facet.marker = f.marker;
    facet.line = f.line;
    out.facets.push_back(std::move(facet));
  };
  for (const auto& members : groups) {
    std::size_t planar = 0;
    for (auto m : members) planar += faces[m].kind == Kind::planar;
    if (planar == 0) {
      for (auto m : members) {
        if (faces[m].kind == Kind::other) emit_face(faces[m]);
      }
      continue;  // lineal faces with no planar neighbour are dropped
    }
    if (members.size() == 1) {
      emit_face(faces[members[0]]);
      continue;
    }
    const std::uint32_t root = merger.find(members[0]);
    const auto traced = merger.trace(members, root);
    if (!traced) {
      ++st.unmerged_regions;
      for (auto m : members) {
        if (faces[m].kind == Kind::planar) emit_face(faces[m]);
      }
      continue;
    }
    PlcInput::Facet facet;
    facet.polygons = traced->loops;
    facet.holes = traced->holes;
    facet.marker = faces[members[0]].marker;
    facet.line = faces[members[0]].line;
    for (auto m : members) {
      if (faces[m].line > 0 && (facet.line == 0 || faces[m].line < facet.line)) {
        facet.line = faces[m].line;
      }
    }
    if (planar > 1) st.merged_faces += planar;
    st.holes += traced->holes.size();
    out.facets.push_back(std::move(facet));
  }
  st.facets = out.facets.size();

  // 5. Keep the vertices some facet uses, in file order.
  std::vector<std::uint32_t> remap(points.size(), ~std::uint32_t(0));
  for (const auto& facet : out.facets) {
    for (const auto& poly : facet.polygons) {
      for (auto v : poly) remap[v] = 0;
    }
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (remap[i] == 0) {
      remap[i] = static_cast<std::uint32_t>(out.points.size());
      out.points.push_back(points[i]);
      out.point_lines.push_back(lines[i]);
      if (mesh.index_base >= 0) out.point_ids.push_back(first_record[i] + mesh.index_base);
    }
  }
  for (auto& facet : out.facets) {
    for (auto& poly : facet.polygons) {
      for (auto& v : poly) v = remap[v];
    }
  }
  st.dropped_vertices = points.size() - out.points.size();

  auto log = logger();
  if (st.degenerate_faces > 0) {
    log->warn("{}: dropped {} degenerate (zero-area) faces of {}", mesh.source,
              st.degenerate_faces, st.input_faces);
  }
  if (st.unmerged_regions > 0) {
    log->warn("{}: {} coplanar regions touch themselves at a vertex and were kept face by face",
              mesh.source, st.unmerged_regions);
  }
  log->debug("{}: {} faces, {} vertices ({} distinct) -> {} facets ({} faces merged, {} holes), "
             "{} vertices",
             mesh.source, st.input_faces, st.input_vertices, st.welded_vertices, st.facets,
             st.merged_faces, st.holes, out.points.size());
  if (stats) *stats = st;
  return out;
}

}  // namespace sharpmesh
