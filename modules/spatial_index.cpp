#include "sharpmesh/modules/detail/spatial_index.hpp"

#include <algorithm>
#include <numeric>

namespace sharpmesh {

AabbTree::AabbTree(std::span<const Aabb> boxes) : boxes_(boxes.begin(), boxes.end()) {
  const auto n = static_cast<std::uint32_t>(boxes_.size());
  if (n == 0) return;
  order_.resize(n);
  std::iota(order_.begin(), order_.end(), 0u);
  std::vector<Eigen::Vector3d> centers(n);
  for (std::uint32_t i = 0; i < n; ++i) centers[i] = 0.5 * (boxes_[i].lo + boxes_[i].hi);
  nodes_.reserve(2 * (n / kLeafSize + 1));
  build(0, n, centers);
}

// Median split along the longest side of the centres' box; leaves of <= kLeafSize.
std::uint32_t AabbTree::build(std::uint32_t begin, std::uint32_t end,
                              std::vector<Eigen::Vector3d>& c) {
  const auto id = static_cast<std::uint32_t>(nodes_.size());
  nodes_.emplace_back();
  Aabb box, cbox;
  for (std::uint32_t i = begin; i < end; ++i) {
    box.extend(boxes_[order_[i]]);
    cbox.extend(c[order_[i]]);
  }
  nodes_[id].box = box;
  const Eigen::Vector3d ext = cbox.hi - cbox.lo;
  if (end - begin <= kLeafSize || ext.maxCoeff() <= 0) {
    nodes_[id].begin = begin;
    nodes_[id].end = end;
    return id;
  }
  int axis = 0;
  ext.maxCoeff(&axis);
  const std::uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](std::uint32_t a, std::uint32_t b) { return c[a][axis] < c[b][axis]; });
  const std::uint32_t l = build(begin, mid, c);
  const std::uint32_t r = build(mid, end, c);
  nodes_[id].left = l;
  nodes_[id].right = r;
  return id;
}

}  // namespace sharpmesh
