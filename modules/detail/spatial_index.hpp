// A bounding-volume hierarchy over closed axis-aligned boxes, for finding candidate pairs
// of overlapping primitives (Plc validation) and box queries. Boxes are compared exactly
// (closed: touching boxes overlap), so no pair whose primitives meet is ever missed.
#pragma once

#include <Eigen/Core>
#include <tbb/task_group.h>

#include <cstdint>
#include <span>
#include <vector>

namespace sharpmesh {

struct Aabb {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1), hi = Eigen::Vector3d::Constant(-1);
  static Aabb of_point(const Eigen::Vector3d& p) { return {p, p}; }
  void extend(const Eigen::Vector3d& p) {
    if (lo.x() > hi.x()) {
      lo = hi = p;
    } else {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  void extend(const Aabb& b) {
    extend(b.lo);
    extend(b.hi);
  }
  bool overlaps(const Aabb& b) const {
    return lo.x() <= b.hi.x() && b.lo.x() <= hi.x() && lo.y() <= b.hi.y() &&
           b.lo.y() <= hi.y() && lo.z() <= b.hi.z() && b.lo.z() <= hi.z();
  }
};

class AabbTree {
 public:
  AabbTree() = default;
  // Builds over boxes[0..n); primitive i is reported by its index i.
  explicit AabbTree(std::span<const Aabb> boxes);

  std::size_t size() const { return boxes_.size(); }

  // Calls f(i, j) once for every unordered pair i != j of primitives whose boxes overlap.
  // With parallel = true, f is called concurrently from several threads (in unspecified
  // order) and must be thread-safe.
  template <class F>
  void for_each_overlapping_pair(F&& f, bool parallel = true) const;

  // Calls f(i) for every primitive whose box overlaps q.
  template <class F>
  void query(const Aabb& q, F&& f) const;

 private:
  struct Node {
    Aabb box;
    std::uint32_t left = 0, right = 0;  // children (internal) ...
    std::uint32_t begin = 0, end = 0;   // ... or primitive range in order_ (leaf)
    bool leaf() const { return left == right; }
  };
  std::uint32_t build(std::uint32_t begin, std::uint32_t end, std::vector<Eigen::Vector3d>& c);
  template <class F>
  void self_pairs(std::uint32_t n, F& f, int depth, tbb::task_group* tg) const;
  template <class F>
  void cross_pairs(std::uint32_t a, std::uint32_t b, F& f, int depth, tbb::task_group* tg) const;

  static constexpr std::uint32_t kLeafSize = 4;
  static constexpr int kParallelDepth = 10;
  std::vector<Aabb> boxes_;
  std::vector<std::uint32_t> order_;
  std::vector<Node> nodes_;
};

template <class F>
void AabbTree::for_each_overlapping_pair(F&& f, bool parallel) const {
  if (nodes_.empty()) return;
  if (parallel) {
    tbb::task_group tg;
    self_pairs(0, f, 0, &tg);
    tg.wait();
  } else {
    self_pairs(0, f, kParallelDepth, nullptr);
  }
}

template <class F>
void AabbTree::self_pairs(std::uint32_t n, F& f, int depth, tbb::task_group* tg) const {
  const Node& node = nodes_[n];
  if (node.leaf()) {
    for (std::uint32_t i = node.begin; i < node.end; ++i)
      for (std::uint32_t j = i + 1; j < node.end; ++j)
        if (boxes_[order_[i]].overlaps(boxes_[order_[j]])) f(order_[i], order_[j]);
    return;
  }
  if (tg && depth < kParallelDepth) {
    tg->run([this, &f, node, depth, tg] { self_pairs(node.left, f, depth + 1, tg); });
    tg->run([this, &f, node, depth, tg] { self_pairs(node.right, f, depth + 1, tg); });
    tg->run([this, &f, node, depth, tg] { cross_pairs(node.left, node.right, f, depth + 1, tg); });
  } else {
    self_pairs(node.left, f, depth + 1, nullptr);
    self_pairs(node.right, f, depth + 1, nullptr);
    cross_pairs(node.left, node.right, f, depth + 1, nullptr);
  }
}

template <class F>
void AabbTree::cross_pairs(std::uint32_t a, std::uint32_t b, F& f, int depth,
                           tbb::task_group* tg) const {
  const Node& na = nodes_[a];
  const Node& nb = nodes_[b];
  if (!na.box.overlaps(nb.box)) return;
  if (na.leaf() && nb.leaf()) {
    for (std::uint32_t i = na.begin; i < na.end; ++i) {
      const Aabb& bi = boxes_[order_[i]];
      if (!bi.overlaps(nb.box)) continue;
      for (std::uint32_t j = nb.begin; j < nb.end; ++j)
        if (bi.overlaps(boxes_[order_[j]])) f(order_[i], order_[j]);
    }
    return;
  }
  // Descend into the node with the larger range (or the one that is not a leaf).
  const bool split_a =
      nb.leaf() || (!na.leaf() && (na.box.hi - na.box.lo).sum() >= (nb.box.hi - nb.box.lo).sum());
  const std::uint32_t s = split_a ? a : b, o = split_a ? b : a;
  const std::uint32_t l = nodes_[s].left, r = nodes_[s].right;
  if (tg && depth < kParallelDepth) {
    tg->run([this, &f, l, o, depth, tg] { cross_pairs(l, o, f, depth + 1, tg); });
    tg->run([this, &f, r, o, depth, tg] { cross_pairs(r, o, f, depth + 1, tg); });
  } else {
    cross_pairs(l, o, f, depth + 1, nullptr);
    cross_pairs(r, o, f, depth + 1, nullptr);
  }
}

template <class F>
void AabbTree::query(const Aabb& q, F&& f) const {
  if (nodes_.empty()) return;
  std::vector<std::uint32_t> stack{0};
  while (!stack.empty()) {
    const Node& node = nodes_[stack.back()];
    stack.pop_back();
    if (!node.box.overlaps(q)) continue;
    if (node.leaf()) {
      for (std::uint32_t i = node.begin; i < node.end; ++i)
        if (boxes_[order_[i]].overlaps(q)) f(order_[i]);
    } else {
      stack.push_back(node.left);
      stack.push_back(node.right);
    }
  }
}

}  // namespace sharpmesh
