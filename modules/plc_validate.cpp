// Exact check that input features meet only in shared vertices and shared segments.
//
// Primitives: every input vertex, every input segment and every triangle of every input
// face's triangulation (Plc::face_triangles). Candidate pairs come from a bounding-volume
// hierarchy over their closed bounding boxes; each candidate is decided exactly
// (modules/detail/plc_exact.hpp). Allowed intersections of a pair of primitives are the simplex
// spanned by their common vertices, where a common edge of two face triangles must be a
// segment of both faces and a common edge of a segment and a face triangle is forbidden
// (the segment would lie inside the face: a segment of the face is not tested against it).
// The face triangulations are valid within each face by construction (exact 2D), so
// triangles of one face are not tested against each other. The box is disjoint from the
// input by construction and is not tested.
#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/detail/plc_builder.hpp"
#include "sharpmesh/modules/detail/plc_exact.hpp"
#include "sharpmesh/modules/detail/plc_messages.hpp"
#include "sharpmesh/modules/detail/spatial_index.hpp"

#include <Eigen/Geometry>
#include <mutex>
#include <optional>
#include <tuple>

namespace sharpmesh {
namespace {

using detail::P3;

enum class Kind : std::uint8_t { point = 0, segment = 1, triangle = 2 };

struct Prim {
  Kind kind;
  Index id;    // vertex, segment or global triangle index
  Index face;  // for triangles
};

struct Violation {
  std::tuple<int, Index, int, Index> key;  // for a deterministic choice among several
  int line = 0;
  std::string message;
};

P3 approx_segment_plane(const P3& p, const P3& q, const P3& a, const P3& b, const P3& c) {
  const P3 n = (b - a).cross(c - a);
  const double dp = n.dot(p - a), dq = n.dot(q - a);
  if (dp == dq) return 0.5 * (p + q);
  const double t = std::clamp(dp / (dp - dq), 0.0, 1.0);
  return p + t * (q - p);
}

P3 approx_segment_segment(const P3& a, const P3& b, const P3& c, const P3& d) {
  const P3 u = b - a, v = d - c, w = a - c;
  const double A = u.dot(u), B = u.dot(v), C = v.dot(v), D = u.dot(w), E = v.dot(w);
  const double den = A * C - B * B;
  double s = den > 0 ? std::clamp((B * E - C * D) / den, 0.0, 1.0) : 0.0;
  double t = C > 0 ? std::clamp((B * s + E) / C, 0.0, 1.0) : 0.0;
  s = A > 0 ? std::clamp((B * t - D) / A, 0.0, 1.0) : 0.0;
  return 0.5 * ((a + s * u) + (c + t * v));
}

class Checker {
 public:
  Checker(const Plc& plc, const PlcInput& in) : plc_(plc), in_(in) {}

  void run() {
    std::vector<Aabb> boxes;
    for (Index v = 0; v < plc_.num_input_points(); ++v) {
      prims_.push_back({Kind::point, v, kNoIndex});
      boxes.push_back(Aabb::of_point(plc_.point(v)));
    }
    for (Index s = 0; s < plc_.num_segments(); ++s) {
      const PlcSegment& seg = plc_.segment(s);
      if (seg.box) continue;
      prims_.push_back({Kind::segment, s, kNoIndex});
      Aabb b = Aabb::of_point(plc_.point(seg.a));
      b.extend(plc_.point(seg.b));
      boxes.push_back(b);
    }
    Index tri_base = 0;
    for (Index f = 0; f < plc_.num_faces(); ++f) {
      const auto tris = plc_.face_triangles(f);
      if (!plc_.face(f).box) {
        for (std::size_t k = 0; k < tris.size(); ++k) {
          prims_.push_back({Kind::triangle, tri_base + Index(k), f});
          Aabb b = Aabb::of_point(plc_.point(tris[k][0]));
          b.extend(plc_.point(tris[k][1]));
          b.extend(plc_.point(tris[k][2]));
          boxes.push_back(b);
        }
      }
      tris_.insert(tris_.end(), tris.begin(), tris.end());
      tri_base += Index(tris.size());
    }
    const AabbTree tree(boxes);
    tree.for_each_overlapping_pair([&](std::uint32_t i, std::uint32_t j) {
      const Prim* a = &prims_[i];
      const Prim* b = &prims_[j];
      if (a->kind > b->kind) std::swap(a, b);
      if (auto v = test(*a, *b)) {
        std::lock_guard lock(mutex_);
        if (!best_ || v->key < best_->key) best_ = std::move(v);
      }
    });
    if (best_) throw InputError(in_.source, best_->line, best_->message);
  }

 private:
  const P3& pt(Index v) const { return plc_.point(v); }

  std::string segment_name(Index s) const {
    const PlcSegment& seg = plc_.segment(s);
    return detail::with_line("segment " + std::to_string(s) + " " + detail::fmt_vertex_pair(in_, seg.a, seg.b),
                             seg.line);
  }
  std::string face_name(Index f) const {
    const PlcFace& face = plc_.face(f);
    return detail::with_line("face " + std::to_string(f) + " (facet " + std::to_string(face.facet) +
                                 ")",
                             face.line);
  }
  int vertex_line(Index v) const { return detail::point_line(in_, v); }

  Violation make(int ka, Index a, int kb, Index b, int line, std::string message) const {
    return {{ka, a, kb, b}, line, std::move(message)};
  }

  std::optional<Violation> test(const Prim& a, const Prim& b) const {
    switch (a.kind) {
      case Kind::point:
        if (b.kind == Kind::segment) return point_segment(a.id, b.id);
        if (b.kind == Kind::triangle) return point_triangle(a.id, b);
        return std::nullopt;  // distinct points are checked before
      case Kind::segment:
        if (b.kind == Kind::segment) return segment_segment(a.id, b.id);
        return segment_triangle(a.id, b);
      default:
        return triangle_triangle(a, b);
    }
  }

  std::optional<Violation> point_segment(Index v, Index s) const {
    const PlcSegment& seg = plc_.segment(s);
    if (seg.a == v || seg.b == v) return std::nullopt;
    if (!detail::point_on_segment(pt(v), pt(seg.a), pt(seg.b))) return std::nullopt;
    return make(0, v, 1, s, vertex_line(v),
                detail::vertex_name(in_, v) + " " + detail::fmt_point(plc_.to_input(pt(v))) + " lies on " +
                    segment_name(s) + " without being one of its endpoints");
  }

  std::optional<Violation> point_triangle(Index v, const Prim& t) const {
    const auto& tri = tris_[t.id];
    if (tri[0] == v || tri[1] == v || tri[2] == v || plc_.face_has_vertex(t.face, v))
      return std::nullopt;
    if (!detail::point_in_triangle(pt(v), pt(tri[0]), pt(tri[1]), pt(tri[2]))) return std::nullopt;
    return make(0, v, 2, t.face, vertex_line(v),
                detail::vertex_name(in_, v) + " " + detail::fmt_point(plc_.to_input(pt(v))) + " lies in " +
                    face_name(t.face) + " without being one of its vertices");
  }

  std::optional<Violation> segment_segment(Index s, Index t) const {
    const PlcSegment& p = plc_.segment(s);
    const PlcSegment& q = plc_.segment(t);
    if (s > t) return segment_segment(t, s);
    const bool shares = p.a == q.a || p.a == q.b || p.b == q.a || p.b == q.b;
    if (shares) {
      const Index v = (p.a == q.a || p.a == q.b) ? p.a : p.b;
      const Index x = p.a == v ? p.b : p.a, y = q.a == v ? q.b : q.a;
      if (!detail::segments_overlap_at(pt(v), pt(x), pt(y))) return std::nullopt;
      return make(1, s, 1, t, p.line,
                  segment_name(s) + " and " + segment_name(t) + " overlap from their shared " +
                      detail::vertex_name(in_, v) + " " + detail::fmt_point(plc_.to_input(pt(v))));
    }
    if (!detail::segments_intersect(pt(p.a), pt(p.b), pt(q.a), pt(q.b))) return std::nullopt;
    return make(1, s, 1, t, p.line,
                segment_name(s) + " and " + segment_name(t) + " intersect near " +
                    detail::fmt_point(plc_.to_input(approx_segment_segment(pt(p.a), pt(p.b), pt(q.a), pt(q.b)))));
  }

  std::optional<Violation> segment_triangle(Index s, const Prim& t) const {
    if (plc_.face_has_segment(t.face, s)) return std::nullopt;
    const PlcSegment& seg = plc_.segment(s);
    const auto& tri = tris_[t.id];
    const int ia = index_in(tri, seg.a), ib = index_in(tri, seg.b);
    const auto bad = [&](const std::string& how, const std::string& tail) {
      return make(1, s, 2, t.face, seg.line,
                  segment_name(s) + " " + how + " " + face_name(t.face) + tail);
    };
    if (ia >= 0 && ib >= 0) return bad("lies inside", " without being one of its segments");
    if (ia >= 0 || ib >= 0) {
      const int i = ia >= 0 ? ia : ib;
      const Index v = tri[i], x = ia >= 0 ? seg.b : seg.a;
      if (!detail::segment_enters_triangle_at(pt(v), pt(x), pt(tri[(i + 1) % 3]),
                                              pt(tri[(i + 2) % 3])))
        return std::nullopt;
      return bad("runs inside", " from its endpoint " + detail::vertex_name(in_, v) + " " +
                                    detail::fmt_point(plc_.to_input(pt(v))));
    }
    const P3 &p = pt(seg.a), &q = pt(seg.b), &A = pt(tri[0]), &B = pt(tri[1]), &C = pt(tri[2]);
    if (!detail::segment_triangle_intersect(p, q, A, B, C)) return std::nullopt;
    return bad("intersects", " near " + detail::fmt_point(plc_.to_input(approx_segment_plane(p, q, A, B, C))));
  }

  std::optional<Violation> triangle_triangle(const Prim& a, const Prim& b) const {
    if (a.face == b.face) return std::nullopt;
    if (a.face > b.face) return triangle_triangle(b, a);
    const auto& ta = tris_[a.id];
    const auto& tb = tris_[b.id];
    int common = 0, ca[3], cb[3];
    for (int i = 0; i < 3; ++i) {
      const int j = index_in(tb, ta[i]);
      if (j >= 0) {
        ca[common] = i;
        cb[common] = j;
        ++common;
      }
    }
    const auto bad = [&](const std::string& how) {
      return make(2, a.face, 2, b.face, plc_.face(a.face).line,
                  face_name(a.face) + " and " + face_name(b.face) + " " + how);
    };
    const P3 &a0 = pt(ta[0]), &a1 = pt(ta[1]), &a2 = pt(ta[2]);
    const P3 &b0 = pt(tb[0]), &b1 = pt(tb[1]), &b2 = pt(tb[2]);
    switch (common) {
      case 0:
        if (!detail::triangles_intersect(a0, a1, a2, b0, b1, b2)) return std::nullopt;
        return bad("intersect near " + detail::fmt_point(plc_.to_input(tri_tri_point(ta, tb))));
      case 1: {
        const int i = ca[0], j = cb[0];
        if (!detail::triangles_intersect_at(pt(ta[i]), pt(ta[(i + 1) % 3]), pt(ta[(i + 2) % 3]),
                                            pt(tb[(j + 1) % 3]), pt(tb[(j + 2) % 3])))
          return std::nullopt;
        return bad("intersect beyond their shared " + detail::vertex_name(in_, ta[i]) + " " +
                   detail::fmt_point(plc_.to_input(pt(ta[i]))));
      }
      case 2: {
        const Index u = ta[ca[0]], w = ta[ca[1]];
        const Index s = plc_.find_segment(u, w);
        const std::string edge = detail::fmt_vertex_pair(in_, u, w);
        if (s == kNoIndex || !plc_.face_has_segment(a.face, s) ||
            !plc_.face_has_segment(b.face, s))
          return bad("meet along " + edge + ", which is not a segment of both");
        const Index x = ta[3 - ca[0] - ca[1]], y = tb[3 - cb[0] - cb[1]];
        if (!detail::triangles_overlap_at_edge(pt(u), pt(w), pt(x), pt(y))) return std::nullopt;
        return bad("overlap (coplanar, on the same side of their shared segment " + edge + ")");
      }
      default:
        return bad("overlap (a triangle of one is a triangle of the other)");
    }
  }

  P3 tri_tri_point(const std::array<Index, 3>& ta, const std::array<Index, 3>& tb) const {
    for (int pass = 0; pass < 2; ++pass) {
      const auto& e = pass ? tb : ta;
      const auto& o = pass ? ta : tb;
      for (int i = 0; i < 3; ++i) {
        const P3 &p = pt(e[i]), &q = pt(e[(i + 1) % 3]);
        if (detail::segment_triangle_intersect(p, q, pt(o[0]), pt(o[1]), pt(o[2])))
          return approx_segment_plane(p, q, pt(o[0]), pt(o[1]), pt(o[2]));
      }
    }
    return pt(ta[0]);
  }

  static int index_in(const std::array<Index, 3>& t, Index v) {
    return t[0] == v ? 0 : t[1] == v ? 1 : t[2] == v ? 2 : -1;
  }

  const Plc& plc_;
  const PlcInput& in_;
  std::vector<Prim> prims_;
  std::vector<std::array<Index, 3>> tris_;
  std::mutex mutex_;
  std::optional<Violation> best_;
};

}  // namespace

void PlcBuilder::validate_intersections(const Plc& plc, const PlcInput& input) {
  Checker(plc, input).run();
}

}  // namespace sharpmesh
