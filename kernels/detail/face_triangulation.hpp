// Internal helpers of kernels/face_triangulation*.cpp (not part of the API).
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "sharpmesh/kernels/face_triangulation.hpp"
#include "sharpmesh/kernels/predicates.hpp"

namespace sharpmesh::detail::ft {

inline constexpr FaceTriangulation::VertexId kInf = FaceTriangulation::kInfinite;
inline constexpr std::uint32_t kNone = 0xFFFFFFFFu;

inline int orient(const double* a, const double* b, const double* c) {
  return to_int(orient2d(a, b, c));
}

// For collinear a, b, q (a != b): the axis along which a and b differ (x if they do).
inline int line_axis(const double* a, const double* b) { return a[0] != b[0] ? 0 : 1; }

// Collinear a, b, q, a != b: q strictly between a and b. Exact (comparisons only).
inline bool strictly_between(const double* a, const double* b, const double* q) {
  const int k = line_axis(a, b);
  return a[k] < b[k] ? (a[k] < q[k] && q[k] < b[k]) : (b[k] < q[k] && q[k] < a[k]);
}

// Collinear s, x, q, s != x, s != q: q lies on the ray from s through x.
inline bool same_direction(const double* s, const double* x, const double* q) {
  const int k = line_axis(s, x);
  return (x[k] > s[k]) == (q[k] > s[k]) && q[k] != s[k];
}

inline bool same_point(const double* a, const double* b) { return a[0] == b[0] && a[1] == b[1]; }

// Bits of one edge: bit 0 constraint, bit 1 boundary. Tri::cons holds them at bits i, 3+i.
inline std::uint8_t edge_bits(std::uint8_t cons, int i) {
  return static_cast<std::uint8_t>(((cons >> i) & 1u) | (((cons >> (3 + i)) & 1u) << 1));
}
inline std::uint8_t edge_bits_at(std::uint8_t bits, int i) {
  return static_cast<std::uint8_t>(((bits & 1u) << i) | (((bits >> 1) & 1u) << (3 + i)));
}
inline std::uint8_t with_edge_bits(std::uint8_t cons, int i, std::uint8_t bits) {
  const auto mask = static_cast<std::uint8_t>((1u << i) | (1u << (3 + i)));
  return static_cast<std::uint8_t>((cons & ~mask) | edge_bits_at(bits, i));
}

// Per-thread marks for the searches of const methods: stamp[t] == epoch marks t in the
// current search; begin() advances the epoch by 2 so each search has two fresh values.
struct SearchScratch {
  std::vector<std::uint32_t> stamp;
  std::uint32_t epoch = 0;
  std::vector<FaceTriangulation::TriangleId> queue;
  std::uint32_t begin(std::size_t slots) {
    if (stamp.size() < slots) stamp.resize(slots, 0);
    if (epoch >= 0xFFFFFFF0u) {
      std::fill(stamp.begin(), stamp.end(), 0u);
      epoch = 0;
    }
    epoch += 2;
    return epoch;
  }
};

inline SearchScratch& scratch() {
  thread_local SearchScratch s;
  return s;
}

}  // namespace sharpmesh::detail::ft
