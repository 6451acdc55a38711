// FaceTriangulation: walking along a segment, constraint insertion (removal of the crossed
// edges and constrained Delaunay retriangulation of the two pseudo-polygons), splitting
// and removing constraints, Lawson flips. docs/face_triangulation.md.
#include <algorithm>
#include <deque>
#include <stdexcept>
#include <utility>

#include "sharpmesh/kernels/face_triangulation.hpp"
#include "sharpmesh/kernels/detail/face_triangulation.hpp"

namespace sharpmesh {

using detail::ft::kInf;
using detail::ft::kNone;
using detail::ft::orient;
using TriangleId = FaceTriangulation::TriangleId;
using VertexId = FaceTriangulation::VertexId;

// How a walk from vertex s towards point q ended, and the edges it crossed on the way.
struct FaceTriangulation::Trace {
  enum class End : std::uint8_t {
    vertex_q,        // q equals vertex `vertex`
    vertex_between,  // vertex `vertex` lies strictly between s and q (the walk stops there)
    on_edge,         // q is in the open edge `i` of `triangle`
    in_triangle,     // q is strictly inside `triangle`
    outside_hull,    // the segment leaves the convex hull (q is outside it)
  };
  End end = End::outside_hull;
  VertexId vertex = kNoVertex;
  TriangleId triangle = kNoTriangle;
  int i = 0;
  // Crossed edges in order: (triangle before the crossing, edge index in it); the edge's
  // vertex v[i+1] is right of s -> q, v[i+2] left.
  std::vector<std::pair<TriangleId, int>> crossed;
};

void FaceTriangulation::trace(VertexId s, const double* q, Trace& out) const {
  using End = Trace::End;
  out.crossed.clear();
  out.vertex = kNoVertex;
  out.triangle = kNoTriangle;
  const double* ps = pt(s);
  if (detail::ft::same_point(ps, q)) {
    out.end = End::vertex_q;
    out.vertex = s;
    return;
  }
  // The triangle around s whose angle at s contains the direction of q.
  const TriangleId t0 = vtri_[s];
  TriangleId t = t0, found = kNoTriangle;
  int fs = 0;
  std::size_t guard = 0;
  do {
    const Tri& T = tris_[t];
    const int is = index_of(t, s);
    if (T.v[2] != kInf) {
      const VertexId x = T.v[(is + 1) % 3], y = T.v[(is + 2) % 3];
      for (const VertexId w : {x, y}) {
        if (orient(ps, pt(w), q) == 0 && detail::ft::same_direction(ps, pt(w), q)) {
          if (detail::ft::same_point(pt(w), q)) {
            out.end = End::vertex_q;
            out.vertex = w;
          } else if (detail::ft::strictly_between(ps, pt(w), q)) {
            out.end = End::on_edge;  // q on the open edge (s, w)
            out.triangle = t;
            out.i = w == x ? (is + 2) % 3 : (is + 1) % 3;
          } else {
            out.end = End::vertex_between;
            out.vertex = w;
          }
          return;
        }
      }
      if (orient(ps, pt(x), q) > 0 && orient(ps, pt(y), q) < 0) {
        found = t;
        fs = is;
        break;
      }
    }
    t = neighbor(t, (is + 1) % 3);
    if (++guard > num_alive_) throw std::logic_error("FaceTriangulation: vertex link not a cycle");
  } while (t != t0);
  if (found == kNoTriangle) {
    out.end = End::outside_hull;  // q lies in the exterior angle of the hull at s
    return;
  }
  TriangleId cur = found;
  int ci = fs;  // the edge of cur opposite s
  {
    const Tri& T = tris_[cur];
    const int o = orient(pt(T.v[(ci + 1) % 3]), pt(T.v[(ci + 2) % 3]), q);
    if (o > 0) {
      out.end = End::in_triangle;
      out.triangle = cur;
      return;
    }
    if (o == 0) {
      out.end = End::on_edge;
      out.triangle = cur;
      out.i = ci;
      return;
    }
  }
  for (guard = 0;; ++guard) {
    if (guard > num_alive_) throw std::logic_error("FaceTriangulation: segment walk loops");
    out.crossed.emplace_back(cur, ci);
    const Tri& T = tris_[cur];
    const VertexId x = T.v[(ci + 1) % 3], y = T.v[(ci + 2) % 3];
    const TriangleId u = T.n[ci] >> 2;
    const int uj = static_cast<int>(T.n[ci] & 3u);
    const Tri& U = tris_[u];
    if (U.v[2] == kInf) {
      out.end = End::outside_hull;
      return;
    }
    const VertexId w = U.v[uj];  // U = (w, y, x)
    if (detail::ft::same_point(pt(w), q)) {
      out.end = End::vertex_q;
      out.vertex = w;
      return;
    }
    // U = (w, y, x) from index uj: edge uj + 1 (opposite y) runs x -> w, edge uj + 2
    // (opposite x) runs w -> y.
    const int o1 = orient(pt(x), pt(w), q);
    const int o2 = orient(pt(w), pt(y), q);
    if (o1 >= 0 && o2 >= 0) {
      out.triangle = u;
      if (o1 == 0) {
        out.end = End::on_edge;
        out.i = (uj + 1) % 3;
      } else if (o2 == 0) {
        out.end = End::on_edge;
        out.i = (uj + 2) % 3;
      } else {
        out.end = End::in_triangle;
      }
      return;
    }
    const int ow = orient(ps, q, pt(w));
    if (ow == 0) {
      out.end = End::vertex_between;
      out.vertex = w;
      return;
    }
    cur = u;
    ci = ow < 0 ? (uj + 2) % 3 : (uj + 1) % 3;  // w right: exit via (w, y); left: (x, w)
  }
}

void FaceTriangulation::set_edge_bits(TriangleId t, int i, std::uint8_t bits) {
  Tri& T = tris_[t];
  T.cons = detail::ft::with_edge_bits(T.cons, i, bits);
  Tri& U = tris_[T.n[i] >> 2];
  const int j = static_cast<int>(T.n[i] & 3u);
  U.cons = detail::ft::with_edge_bits(U.cons, j, bits);
}

// Makes (a, b) an edge, given that no vertex lies on the open segment and the segment
// crosses no constraint, and sets its bits. Sloan's flip algorithm ("A fast algorithm for
// generating constrained Delaunay triangulations", 1993): flip edges crossing the segment
// whose quadrilateral is strictly convex until none crosses (the new diagonal is queued
// again while it still crosses), then Lawson flips on every edge of the changed
// triangles restore the constrained Delaunay property. Unlike retriangulating the two
// "pseudo-polygons" left and right of the segment, this needs no care for their
// degenerate shapes: the union of the crossed triangles can contain vertices and edges
// that the segment does not cross (a vertex whose whole star is crossed but one edge).
void FaceTriangulation::insert_piece(VertexId a, VertexId b, std::uint8_t bits) {
  TriangleId te;
  int ie;
  if (find_edge(a, b, te, ie)) {
    set_edge_bits(te, ie, bits);
    return;
  }
  Trace tr;
  trace(a, pt(b), tr);
  if (tr.end != Trace::End::vertex_q || tr.vertex != b || tr.crossed.empty())
    throw std::logic_error("FaceTriangulation: constraint piece not clear");
  std::deque<std::pair<VertexId, VertexId>> queue;
  for (const auto& [t, i] : tr.crossed)
    queue.emplace_back(tris_[t].v[(i + 1) % 3], tris_[t].v[(i + 2) % 3]);
  std::vector<std::pair<VertexId, VertexId>> check;
  const double* pa = pt(a);
  const double* pb = pt(b);
  const std::size_t k = queue.size();
  const std::size_t limit = 64 + 16 * k * k;
  for (std::size_t guard = 0; !queue.empty(); ++guard) {
    if (guard > limit) throw std::logic_error("FaceTriangulation: constraint flips do not terminate");
    const auto [x, y] = queue.front();
    queue.pop_front();
    TriangleId t;
    int i;
    if (!find_edge(x, y, t, i)) throw std::logic_error("FaceTriangulation: lost a crossing edge");
    const TriangleId u = neighbor(t, i);
    const VertexId c = tris_[t].v[i], d = tris_[u].v[neighbor_edge(t, i)];
    if (c == kInf || d == kInf) throw std::logic_error("FaceTriangulation: constraint leaves the hull");
    // t = (c, x, y), u = (d, y, x): the quadrilateral c, x, d, y is strictly convex iff x
    // and y lie strictly on opposite sides of c -> d.
    if (orient(pt(c), pt(d), pt(x)) * orient(pt(c), pt(d), pt(y)) >= 0) {
      queue.emplace_back(x, y);
      continue;
    }
    flip(t, i);
    check.emplace_back(c, x);
    check.emplace_back(x, d);
    check.emplace_back(d, y);
    check.emplace_back(y, c);
    const bool crosses = c != a && c != b && d != a && d != b &&
                         orient(pa, pb, pt(c)) * orient(pa, pb, pt(d)) < 0 &&
                         orient(pt(c), pt(d), pa) * orient(pt(c), pt(d), pb) < 0;
    if (crosses) {
      queue.emplace_back(c, d);
    } else {
      check.emplace_back(c, d);
    }
  }
  if (!find_edge(a, b, te, ie)) throw std::logic_error("FaceTriangulation: constraint not recovered");
  set_edge_bits(te, ie, bits);
  restore_delaunay(check);
}

FaceTriangulation::ConstraintResult FaceTriangulation::insert_constraint(VertexId a, VertexId b,
                                                                         ConstraintKind kind,
                                                                         std::uint32_t tag,
                                                                         Changes* changes) {
  if (a >= gid_.size() || b >= gid_.size())
    throw std::out_of_range("FaceTriangulation::insert_constraint: vertex id out of range");
  if (a == b) throw std::invalid_argument("FaceTriangulation::insert_constraint: a == b");
  ConstraintResult res;
  if (!triangulated_) {
    res.status = Status::degenerate;
    if (changes != nullptr) changes->clear();
    return res;
  }
  // Read-only pass: the chain of vertices on the segment, and no constraint crossed.
  Trace tr;
  res.chain.push_back(a);
  for (VertexId s = a; s != b;) {
    if (res.chain.size() > gid_.size())
      throw std::logic_error("FaceTriangulation: segment walk does not advance");
    trace(s, pt(b), tr);
    for (const auto& [t, i] : tr.crossed) {
      if (is_constraint_edge(t, i)) {
        res.status = Status::crossing;
        res.a = tris_[t].v[(i + 1) % 3];
        res.b = tris_[t].v[(i + 2) % 3];
        res.chain.clear();
        if (changes != nullptr) changes->clear();
        return res;
      }
    }
    if (tr.end != Trace::End::vertex_q && tr.end != Trace::End::vertex_between)
      throw std::logic_error("FaceTriangulation: walk to a vertex did not reach it");
    s = tr.vertex;
    res.chain.push_back(s);
  }
  begin_changes();
  bool boundary_changed = false;
  for (std::size_t j = 0; j + 1 < res.chain.size(); ++j) {
    const VertexId x = res.chain[j], y = res.chain[j + 1];
    ConstraintInfo& info = constraints_[key(x, y)];  // inserts {kNoTag, interior} if new
    if (info.tag == kNoTag) info.tag = tag;
    if (kind == ConstraintKind::boundary) {
      info.kind = info.kind == ConstraintKind::boundary ? ConstraintKind::interior
                                                        : ConstraintKind::boundary;
      boundary_changed = true;
    }
    insert_piece(x, y, info.kind == ConstraintKind::boundary ? 3 : 1);
  }
  if (boundary_changed) classification_stale_ = true;
  end_changes(changes);
  return res;
}

// Lawson flips from the given edges outwards until every non-constraint edge around is
// locally Delaunay again (the given edges must include every edge that may not be).
void FaceTriangulation::restore_delaunay(std::vector<std::pair<VertexId, VertexId>>& stack) {
  std::size_t flips = 0;
  const std::size_t limit = 64 + 4 * tris_.size() * (stack.size() + 16);
  while (!stack.empty()) {
    const auto [x, y] = stack.back();
    stack.pop_back();
    TriangleId t;
    int i;
    if (!find_edge(x, y, t, i) || is_constraint_edge(t, i) || is_delaunay_edge(t, i)) continue;
    if (++flips > limit) throw std::logic_error("FaceTriangulation: Lawson flips do not terminate");
    const VertexId c = tris_[t].v[i];
    const VertexId d = tris_[neighbor(t, i)].v[neighbor_edge(t, i)];
    flip(t, i);
    stack.emplace_back(x, d);
    stack.emplace_back(d, y);
    stack.emplace_back(y, c);
    stack.emplace_back(c, x);
  }
}

// Flips edge i of finite t with its finite neighbour u: (c, x, y) + (d, y, x) become
// (c, x, d) + (d, y, c). Both slots get new generations.
void FaceTriangulation::flip(TriangleId t, int i) {
  const Tri T = tris_[t];
  const TriangleId u = T.n[i] >> 2;
  const int j = static_cast<int>(T.n[i] & 3u);
  const Tri U = tris_[u];
  const VertexId c = T.v[i], x = T.v[(i + 1) % 3], y = T.v[(i + 2) % 3], d = U.v[j];
  const std::uint32_t n_yc = T.n[(i + 1) % 3], n_cx = T.n[(i + 2) % 3];
  const std::uint32_t n_xd = U.n[(j + 1) % 3], n_dy = U.n[(j + 2) % 3];
  const std::uint8_t b_yc = detail::ft::edge_bits(T.cons, (i + 1) % 3);
  const std::uint8_t b_cx = detail::ft::edge_bits(T.cons, (i + 2) % 3);
  const std::uint8_t b_xd = detail::ft::edge_bits(U.cons, (j + 1) % 3);
  const std::uint8_t b_dy = detail::ft::edge_bits(U.cons, (j + 2) % 3);
  if (recording_) {
    raw_removed_.push_back({t, T.generation});
    raw_removed_.push_back({u, U.generation});
  }
  Tri& A = tris_[t];
  Tri& B = tris_[u];
  ++A.generation;
  ++B.generation;
  A.v[0] = c, A.v[1] = x, A.v[2] = d;  // edges: 0 (x, d), 1 (d, c), 2 (c, x)
  B.v[0] = d, B.v[1] = y, B.v[2] = c;  // edges: 0 (y, c), 1 (c, d), 2 (d, y)
  A.cons = static_cast<std::uint8_t>(detail::ft::edge_bits_at(b_xd, 0) | detail::ft::edge_bits_at(b_cx, 2));
  B.cons = static_cast<std::uint8_t>(detail::ft::edge_bits_at(b_yc, 0) | detail::ft::edge_bits_at(b_dy, 2));
  B.flags = A.flags;
  auto attach = [&](TriangleId s, int e, std::uint32_t ref) {
    tris_[s].n[e] = ref;
    tris_[ref >> 2].n[ref & 3u] = s * 4 + static_cast<std::uint32_t>(e);
  };
  attach(t, 0, n_xd);
  attach(t, 2, n_cx);
  attach(u, 0, n_yc);
  attach(u, 2, n_dy);
  link(t, 1, u, 1);
  vtri_[c] = vtri_[x] = vtri_[d] = t;
  vtri_[y] = u;
  if (recording_) {
    raw_created_.push_back({t, A.generation});
    raw_created_.push_back({u, B.generation});
  }
}

bool FaceTriangulation::remove_constraint(VertexId a, VertexId b, Changes* changes) {
  const auto it = constraints_.find(key(a, b));
  if (it == constraints_.end()) {
    if (changes != nullptr) changes->clear();
    return false;
  }
  const bool was_boundary = it->second.kind == ConstraintKind::boundary;
  constraints_.erase(it);
  begin_changes();
  TriangleId t;
  int i;
  if (!find_edge(a, b, t, i)) throw std::logic_error("FaceTriangulation: constraint not an edge");
  set_edge_bits(t, i, 0);
  std::vector<std::pair<VertexId, VertexId>> stack{{a, b}};
  restore_delaunay(stack);
  if (was_boundary) {
    classification_stale_ = true;
  } else if (!classification_stale_) {
    reclassify_created();
  }
  end_changes(changes);
  return true;
}

FaceTriangulation::SplitResult FaceTriangulation::split_constraint(VertexId a, VertexId b,
                                                                   const Vec3& p, GlobalId id,
                                                                   Changes* changes) {
  if (!p.allFinite())
    throw std::invalid_argument("FaceTriangulation::split_constraint: non-finite point");
  return split_constraint_2d(a, b, to_local(p), id, changes);
}

FaceTriangulation::SplitResult FaceTriangulation::split_constraint_2d(VertexId a, VertexId b,
                                                                      const Vec2& q0, GlobalId id,
                                                                      Changes* changes) {
  if (!std::isfinite(q0[0]) || !std::isfinite(q0[1]))
    throw std::invalid_argument("FaceTriangulation::split_constraint: non-finite point");
  if (a >= gid_.size() || b >= gid_.size())
    throw std::out_of_range("FaceTriangulation::split_constraint: vertex id out of range");
  if (id != kNoGlobalId && by_gid_.count(id) != 0)
    throw std::invalid_argument("FaceTriangulation: global id already in use");
  if (changes != nullptr) changes->clear();
  SplitResult res;
  const auto it = constraints_.find(key(a, b));
  if (it == constraints_.end()) {
    res.status = Status::not_a_constraint;
    return res;
  }
  const double q[2] = {q0[0] + 0.0, q0[1] + 0.0};
  for (const VertexId w : {a, b}) {
    if (detail::ft::same_point(pt(w), q)) {
      res.status = Status::duplicate;
      res.vertex = w;
      return res;
    }
  }
  const ConstraintInfo info = it->second;
  const std::uint8_t bits = info.kind == ConstraintKind::boundary ? 3 : 1;

  // Fast path (the usual case: q close to the segment). With (a, b) unmarked, grow the
  // cavity of q from the finite triangles beside (a, b) (and the ghost beside it if q
  // conflicts with it). If that cavity is a disk star-shaped from q, joining q to its
  // boundary makes a valid triangulation with edges (a, q) and (q, b) (a and b are on the
  // boundary); Lawson flips on the new triangles' edges then give the constrained
  // Delaunay triangulation, which is unique, so the result is the same as the general
  // path's. Otherwise restore the mark and take the general path.
  {
    TriangleId t;
    int i;
    if (!find_edge(a, b, t, i)) throw std::logic_error("FaceTriangulation: constraint not an edge");
    if (tris_[t].v[2] == kInf) {
      const TriangleId u = neighbor(t, i);
      i = neighbor_edge(t, i);
      t = u;
    }
    const TriangleId other = neighbor(t, i);
    set_edge_bits(t, i, 0);
    Location seed{t, LocateType::on_edge, static_cast<std::uint8_t>(i)};
    if (tris_[other].v[2] == kInf && !conflict(other, q)) seed.type = LocateType::in_triangle;
    std::vector<TriangleId>& cavity = cavity_;
    const std::uint32_t e = collect_cavity(q, seed, cavity);
    if (cavity_boundary(q, e, cavity)) {
      begin_changes();
      constraints_.erase(it);
      res.vertex = add_vertex(Vec2(q[0], q[1]), id);
      fill_cavity(res.vertex, cavity);
      last_vertex_ = res.vertex;
      std::vector<std::pair<VertexId, VertexId>> stack;
      for (const TriangleId c : created_) {
        const Tri& C = tris_[c];
        for (int j = 0; j < 3; ++j)
          if (C.v[(j + 1) % 3] != kInf && C.v[(j + 2) % 3] != kInf)
            stack.emplace_back(C.v[(j + 1) % 3], C.v[(j + 2) % 3]);
      }
      constraints_[key(a, res.vertex)] = info;
      constraints_[key(res.vertex, b)] = info;
      for (const VertexId w : {a, b}) {
        TriangleId te;
        int ie;
        if (!find_edge(w, res.vertex, te, ie))
          throw std::logic_error("FaceTriangulation: split halves are not edges");
        set_edge_bits(te, ie, bits);
      }
      restore_delaunay(stack);
      if (!classification_stale_) reclassify_created();
      end_changes(changes);
      return res;
    }
    set_edge_bits(t, i, bits);
  }

  // General path. Read-only checks: walking from a and from b to q, nothing but (a, b)
  // may be in the way.
  Trace tr;
  for (const VertexId s : {a, b}) {
    trace(s, q, tr);
    for (const auto& [t, i] : tr.crossed) {
      if (!is_constraint_edge(t, i)) continue;
      const VertexId x = tris_[t].v[(i + 1) % 3], y = tris_[t].v[(i + 2) % 3];
      if (key(x, y) == key(a, b)) continue;
      res.status = Status::crossing;
      res.a = x;
      res.b = y;
      return res;
    }
    switch (tr.end) {
      case Trace::End::vertex_q:
        res.status = Status::duplicate;
        res.vertex = tr.vertex;
        return res;
      case Trace::End::vertex_between:
        res.status = Status::vertex_on_segment;
        res.vertex = tr.vertex;
        return res;
      case Trace::End::on_edge: {
        const VertexId x = tris_[tr.triangle].v[(tr.i + 1) % 3];
        const VertexId y = tris_[tr.triangle].v[(tr.i + 2) % 3];
        if (is_constraint_edge(tr.triangle, tr.i) && key(x, y) != key(a, b)) {
          res.status = Status::on_constraint;
          res.a = x;
          res.b = y;
          return res;
        }
        break;
      }
      case Trace::End::in_triangle:
      case Trace::End::outside_hull:
        break;
    }
  }
  // Modify: drop the constraint, restore the Delaunay property around it, insert q, and
  // insert the two halves (which by the checks above pass through no vertex and cross no
  // constraint).
  begin_changes();
  constraints_.erase(it);
  TriangleId t;
  int i;
  if (!find_edge(a, b, t, i)) throw std::logic_error("FaceTriangulation: constraint not an edge");
  set_edge_bits(t, i, 0);
  std::vector<std::pair<VertexId, VertexId>> stack{{a, b}};
  restore_delaunay(stack);
  const Location loc = walk(q, start_triangle(a));
  if (loc.type == LocateType::on_vertex ||
      (loc.type == LocateType::on_edge && is_constraint_edge(loc.triangle, loc.i)))
    throw std::logic_error("FaceTriangulation: split point location changed");
  res.vertex = add_vertex(Vec2(q[0], q[1]), id);
  insert_vertex(res.vertex, loc);
  constraints_[key(a, res.vertex)] = info;
  constraints_[key(res.vertex, b)] = info;
  insert_piece(a, res.vertex, bits);
  insert_piece(res.vertex, b, bits);
  if (!classification_stale_) reclassify_created();
  end_changes(changes);
  return res;
}

}  // namespace sharpmesh
