#include "modules/collar.hpp"

#include "kernels/constructions.hpp"
#include "modules/mesh_store.hpp"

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

Index CollarRecords::collar_triangle_piece(Index a, Index b, Index c) const {
  const auto pb = pieces_of_vertex(b);
  const auto pc = pieces_of_vertex(c);
  if (pb.empty() || pc.empty()) return kNoIndex;
  for (Index p : pieces_of_vertex(a))
    if (std::binary_search(pb.begin(), pb.end(), p) && std::binary_search(pc.begin(), pc.end(), p))
      return p;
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
  if (!store.is_subsegment({s, a, b}) && !store.is_subsegment({s, b, a})) return false;
  if (segment_collared(s)) return true;
  for (Index v : {a, b})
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

bool in_triangle_circumball(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p) {
  const Vec3 o = circumcenter(a, b, c);
  if (!o.allFinite()) return false;
  const double r2 = std::min({(a - o).squaredNorm(), (b - o).squaredNorm(), (c - o).squaredNorm()});
  return (p - o).squaredNorm() < r2;
}

}  // namespace sharpmesh
