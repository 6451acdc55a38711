#include "sharpmesh/modules/plc.hpp"

#include "sharpmesh/modules/detail/plc_builder.hpp"

#include <algorithm>
#include <cassert>

namespace sharpmesh {
namespace {

std::uint64_t pack(Index a, Index b) { return (std::uint64_t(a) << 32) | b; }

std::uint64_t mix(std::uint64_t x) {  // splitmix64 finaliser
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  x ^= x >> 31;
  return x;
}

}  // namespace

double PlcAngles::min_overall() const {
  return std::min({min_segment_segment, min_segment_face, min_face_face});
}

Plc Plc::build(const PlcInput& input, const Options& options) {
  return PlcBuilder::build(input, options);
}

void Plc::PairTable::build(std::span<const std::uint64_t> in_keys,
                           std::span<const Index> in_values) {
  std::size_t cap = 16;
  while (cap < 2 * in_keys.size()) cap *= 2;
  keys.assign(cap, kEmpty);
  values.assign(cap, kNoIndex);
  const std::size_t mask = cap - 1;
  for (std::size_t i = 0; i < in_keys.size(); ++i) {
    const std::uint64_t key = in_keys[i];
    for (std::size_t h = mix(key) & mask;; h = (h + 1) & mask) {
      if (keys[h] == key) break;  // keep the first value of a repeated key
      if (keys[h] == kEmpty) {
        keys[h] = key;
        values[h] = in_values.empty() ? 0 : in_values[i];
        break;
      }
    }
  }
}

Index Plc::PairTable::find(std::uint64_t key) const {
  if (keys.empty()) return kNoIndex;
  const std::size_t mask = keys.size() - 1;
  for (std::size_t h = mix(key) & mask;; h = (h + 1) & mask) {
    if (keys[h] == key) return values[h];
    if (keys[h] == kEmpty) return kNoIndex;
  }
}

std::span<const Index> Plc::segments_at(Index v) const {
  return {seg_at_.data() + seg_at_offset_[v], seg_at_.data() + seg_at_offset_[v + 1]};
}

std::span<const Index> Plc::faces_at(Index v) const {
  return {face_at_.data() + face_at_offset_[v], face_at_.data() + face_at_offset_[v + 1]};
}

std::span<const Index> Plc::faces_of_segment(Index s) const {
  return {face_of_seg_.data() + face_of_seg_offset_[s],
          face_of_seg_.data() + face_of_seg_offset_[s + 1]};
}

std::span<const std::array<Index, 3>> Plc::face_triangles(Index f) const {
  return {face_tris_.data() + face_tri_offset_[f], face_tris_.data() + face_tri_offset_[f + 1]};
}

Index Plc::find_segment(Index a, Index b) const {
  if (a == b) return kNoIndex;
  if (a > b) std::swap(a, b);
  return segment_table_.find(pack(a, b));
}

bool Plc::face_has_vertex(Index f, Index v) const {
  return vertex_face_table_.contains(pack(v, f));
}

bool Plc::face_has_segment(Index f, Index s) const {
  const auto fs = faces_of_segment(s);
  return std::find(fs.begin(), fs.end(), f) != fs.end();
}

bool Plc::disjoint(FeatureRef a, FeatureRef b) const {
  if (a.dim == FeatureDim::volume || b.dim == FeatureDim::volume) return false;
  if (a.dim > b.dim) std::swap(a, b);
  if (a == b) return false;
  switch (a.dim) {
    case FeatureDim::vertex:
      switch (b.dim) {
        case FeatureDim::vertex:
          return true;  // distinct vertices are distinct points
        case FeatureDim::segment:
          return segments_[b.id].a != a.id && segments_[b.id].b != a.id;
        default:
          return !face_has_vertex(b.id, a.id);
      }
    case FeatureDim::segment: {
      const PlcSegment& s = segments_[a.id];
      if (b.dim == FeatureDim::segment) {
        const PlcSegment& t = segments_[b.id];
        return s.a != t.a && s.a != t.b && s.b != t.a && s.b != t.b;
      }
      return !face_has_vertex(b.id, s.a) && !face_has_vertex(b.id, s.b);
    }
    default: {  // face-face
      Index f = a.id, g = b.id;
      if (f > g) std::swap(f, g);
      if (face_pair_table_.contains(pack(f, g))) return false;
      // Pairs meeting only at a hub vertex (more than kHubDegree faces) are not tabled.
      const auto hubs = [&](Index h) {
        return std::span<const Index>(face_hub_.data() + face_hub_offset_[h],
                                      face_hub_.data() + face_hub_offset_[h + 1]);
      };
      auto hf = hubs(f), hg = hubs(g);
      if (hf.size() > hg.size()) {
        std::swap(hf, hg);
        std::swap(f, g);
      }
      for (Index v : hf)
        if (face_has_vertex(g, v)) return false;
      return true;
    }
  }
}

}  // namespace sharpmesh
