#include "sharpmesh/modules/collar.hpp"

#include "sharpmesh/kernels/constructions.hpp"
#include "sharpmesh/kernels/predicates.hpp"
#include "sharpmesh/modules/mesh_store.hpp"

#include <algorithm>
#include <cmath>

namespace sharpmesh {

std::size_t CollarRecords::num_collar_segments() const {
  std::size_t n = 0;
  for (const CollarPiece& p : pieces_) n += p.chain.size() - 1;
  return n;
}

std::span<const Index> CollarRecords::pieces_of_vertex(Index v) const {
  if (v >= vertex_pieces_.size()) return {};
  return vertex_pieces_[v];
}

void CollarRecords::index_vertex(Index v, Index piece) {
  if (vertex_pieces_.size() <= v) vertex_pieces_.resize(static_cast<std::size_t>(v) + 1);
  std::vector<Index>& list = vertex_pieces_[v];
  const auto it = std::lower_bound(list.begin(), list.end(), piece);
  if (it == list.end() || *it != piece) list.insert(it, piece);
}

Index CollarRecords::common_piece(Index a, Index b, Index c) const {
  const auto pb = pieces_of_vertex(b);
  const auto pc = pieces_of_vertex(c);
  if (pb.empty() || pc.empty()) return kNoIndex;
  for (Index p : pieces_of_vertex(a))
    if (std::binary_search(pb.begin(), pb.end(), p) && std::binary_search(pc.begin(), pc.end(), p))
      return p;
  return kNoIndex;
}

Index CollarRecords::adjacent_strip(Index p, bool after) const {
  const CollarPiece& s = pieces_[p];
  if (s.kind != CollarPieceKind::strip) return kNoIndex;
  // The strip after p starts where p ends (base and collar point), the one before ends
  // where p starts.
  const Index base = after ? s.base_b : s.base_a;
  const Index point = after ? s.chain.back() : s.chain.front();
  for (Index q : pieces_of_vertex(base)) {
    const CollarPiece& t = pieces_[q];
    if (q == p || t.kind != CollarPieceKind::strip || t.face != s.face || t.segment != s.segment)
      continue;
    if ((after ? t.base_a : t.base_b) == base && (after ? t.chain.front() : t.chain.back()) == point)
      return q;
  }
  return kNoIndex;
}

bool CollarRecords::inside_adjacent_strips(const MeshStore& store, Index p, Index q,
                                           const std::array<Index, 3>& t, Index* owner) const {
  // The triangle's interior lies entirely inside the union U of the two strips or entirely
  // outside it: its edges cross no constraint (subsegments, collar segments), no vertex
  // lies inside a piece, and the only part of U's pieces' boundaries that is no constraint
  // is their common side, inside U. Outside U, two of its corners are vertices of one
  // (convex) strip, so their edge is on that strip's boundary: a collar segment with the
  // triangle on its outer side, or the base, or the common side (then all three corners
  // would be one strip's). So testing the triangle's side of its collar-segment edges is
  // exact and complete (docs/collar.md, "Triangles across two pieces").
  const FaceTriangulation& ft = store.face_meshes().mesh(pieces_[p].face);
  std::array<Vec2, 3> x;
  for (int i = 0; i < 3; ++i) x[i] = ft.to_local(store.point(t[i]));
  if (orient2d(x[0].data(), x[1].data(), x[2].data()) == Sign::zero) return false;
  *owner = p;
  bool owned = false;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    for (Index piece : {p, q}) {
      const Index a = chain_position(piece, t[i]), b = chain_position(piece, t[j]);
      if (a == kNoIndex || b == kNoIndex || (a + 1 != b && b + 1 != a)) continue;
      const Vec2 base = ft.to_local(store.point(pieces_[piece].base_a));
      const Sign inner = orient2d(x[i].data(), x[j].data(), base.data());
      if (inner == Sign::zero || orient2d(x[i].data(), x[j].data(), x[k].data()) != inner)
        return false;
      if (!owned) *owner = piece;
      owned = true;
    }
  }
  return true;
}

Index CollarRecords::collar_triangle_piece(const MeshStore& store, Index a, Index b,
                                           Index c) const {
  const Index one = common_piece(a, b, c);
  if (one != kNoIndex) return one;
  const auto pa = pieces_of_vertex(a), pb = pieces_of_vertex(b), pc = pieces_of_vertex(c);
  if (pa.empty() || pb.empty() || pc.empty()) return kNoIndex;
  for (Index p : pa) {
    if (pieces_[p].kind != CollarPieceKind::strip) continue;
    for (Index q : {next_strip(p), previous_strip(p)}) {
      if (q == kNoIndex) continue;
      auto in_pair = [&](std::span<const Index> s) {
        return std::binary_search(s.begin(), s.end(), p) ||
               std::binary_search(s.begin(), s.end(), q);
      };
      if (!in_pair(pb) || !in_pair(pc)) continue;
      Index owner = kNoIndex;
      if (inside_adjacent_strips(store, std::min(p, q), std::max(p, q), {a, b, c}, &owner))
        return owner;
      return kNoIndex;
    }
  }
  return kNoIndex;
}

bool CollarRecords::is_collar_subsegment(const MeshStore& store, Index a, Index b) const {
  Index s = kNoIndex;
  for (Index v : {a, b}) {
    const FeatureRef o = store.vertex(v).owner;
    if (o.dim == FeatureDim::segment) s = o.id;
  }
  if (s == kNoIndex) {
    if (!store.is_plc_vertex(a) || !store.is_plc_vertex(b)) return false;
    s = store.plc().find_segment(store.vertex(a).owner.id, store.vertex(b).owner.id);
    if (s == kNoIndex) return false;
  }
  if (store.is_subsegment({s, a, b})) return is_collar_subsegment(store, Subsegment{s, a, b});
  if (store.is_subsegment({s, b, a})) return is_collar_subsegment(store, Subsegment{s, b, a});
  return false;
}

bool CollarRecords::is_collar_subsegment(const MeshStore& store, const Subsegment& s) const {
  if (segment_collared(s.segment) && !store.plc().faces_of_segment(s.segment).empty())
    return true;
  for (Index v : {s.a, s.b})
    if (store.is_plc_vertex(v) && vertex_collared(store.vertex(v).owner.id)) return true;
  return false;
}

void CollarRecords::index_chain(Index p, std::size_t from) {
  if (positions_.size() <= p) positions_.resize(static_cast<std::size_t>(p) + 1);
  auto& m = positions_[p];
  const std::vector<Index>& chain = pieces_[p].chain;
  for (std::size_t i = from; i < chain.size(); ++i) {
    const auto [it, fresh] = m.try_emplace(chain[i], static_cast<Index>(i));
    // Keep a genuine earlier occurrence (a closed chain repeats its first vertex at the
    // end); an entry left from before the insertion shifted the chain is stale (the vertex
    // now at its old index is another one: a chain never repeats a vertex consecutively).
    if (!fresh && !(it->second < i && chain[it->second] == chain[i]))
      it->second = static_cast<Index>(i);
  }
}

Index CollarRecords::chain_position(Index piece, Index v) const {
  if (piece >= positions_.size()) return kNoIndex;
  const auto& m = positions_[piece];
  const auto it = m.find(v);
  return it == m.end() ? kNoIndex : it->second;
}

void CollarRecords::segments_at(Index piece, Index v, std::vector<CollarSegmentRef>& out) const {
  const Index i = chain_position(piece, v);
  if (i == kNoIndex) return;
  const std::vector<Index>& chain = pieces_[piece].chain;
  const Index n = static_cast<Index>(chain.size());
  if (i > 0) out.push_back({piece, i - 1});
  if (i + 1 < n) out.push_back({piece, i});
  if (i == 0 && n > 2 && chain.back() == v) out.push_back({piece, n - 2});
}

bool in_disk(const CollarDisk& d, const Vec3& normal, const Vec3& p) {
  const Vec3 n = normal.normalized();
  const Vec3 q = p - d.center;
  const Vec3 in_plane = q - q.dot(n) * n;
  return in_plane.squaredNorm() < d.radius * d.radius;
}

CollarDisk diametral_disk(const Vec3& a, const Vec3& b) {
  return {0.5 * (a + b), 0.5 * (b - a).norm()};
}

CollarDisk child_disk(const CollarDisk& parent, const Vec3& x, const Vec3& y) {
  const CollarDisk d = diametral_disk(x, y);
  if ((d.center - parent.center).norm() + d.radius <= parent.radius) return d;
  // Tangent internally to the parent at x: centre on the ray from x towards the parent's
  // centre, at the distance rho from x that puts y on the circle.
  const Vec3 to_center = parent.center - x;
  const double len = to_center.norm();
  if (!(len > 0)) return d;
  const Vec3 u = to_center / len;
  const double along = u.dot(y - x);
  if (!(along > 0)) return d;
  const double rho = (y - x).squaredNorm() / (2 * along);
  if (!(rho > 0) || !(rho <= parent.radius) || !std::isfinite(rho)) return d;
  return {x + rho * u, rho};
}

void piece_polygon(const CollarPiece& piece, std::vector<Index>& out) {
  out.clear();
  out.push_back(piece.base_a);
  if (piece.kind == CollarPieceKind::strip) {
    out.push_back(piece.base_b);
    out.insert(out.end(), piece.chain.rbegin(), piece.chain.rend());
  } else {
    out.insert(out.end(), piece.chain.begin(), piece.chain.end());
  }
}

bool in_piece_region(const MeshStore& store, const CollarPiece& piece, const Vec3& p) {
  const FaceTriangulation& ft = store.face_meshes().mesh(piece.face);
  thread_local std::vector<Index> ids;
  thread_local std::vector<Vec2> poly;
  piece_polygon(piece, ids);
  poly.clear();
  for (Index x : ids) poly.push_back(ft.to_local(store.point(x)));
  // A closed circle (chain [c0, ..., c0]): every fan edge from the centre is a diagonal.
  const bool closed = piece.chain.size() > 2 && piece.chain.front() == piece.chain.back();
  const Vec2 c = ft.to_local(p);
  const std::size_t n = poly.size();
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Sign s = orient2d(poly[0].data(), poly[i].data(), poly[i + 1].data());
    if (s == Sign::zero) continue;
    // Edge (poly[i], poly[i+1]) is on the boundary; (poly[0], poly[i]) is a diagonal unless
    // i == 1, (poly[i+1], poly[0]) unless i + 1 == n - 1 (and both are, around a circle;
    // on both, c is the circle's centre).
    if (orient2d(poly[i].data(), poly[i + 1].data(), c.data()) != s) continue;
    const Sign s1 = orient2d(poly[0].data(), poly[i].data(), c.data());
    const Sign s2 = orient2d(poly[i + 1].data(), poly[0].data(), c.data());
    const bool diag1 = i > 1 || closed, diag2 = i + 2 < n || closed;
    if ((s1 == s || (s1 == Sign::zero && diag1)) && (s2 == s || (s2 == Sign::zero && diag2)) &&
        !(s1 == Sign::zero && s2 == Sign::zero && !closed))
      return true;
  }
  return false;
}

bool in_triangle_circumball(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p) {
  const Vec3 o = circumcenter(a, b, c);
  if (!o.allFinite()) return false;
  const double r2 = std::min({(a - o).squaredNorm(), (b - o).squaredNorm(), (c - o).squaredNorm()});
  return (p - o).squaredNorm() < r2;
}

}  // namespace sharpmesh
