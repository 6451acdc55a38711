// A bucketed priority queue for refinement: keys above a floor are sorted into buckets of
// equal width on a log2 scale (kPerOctave buckets per doubling), highest bucket first,
// first in first out within a bucket. Push and pop are O(1) amortised, against O(log n)
// with cache misses for a binary heap of millions of entries (Step 3 pushes every new bad
// tetrahedron, and most are destroyed before they come up). The order is deterministic:
// it depends only on the sequence of pushes and pops. Shewchuk's Triangle orders its bad
// triangles the same way (buckets by angle, FIFO within).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace sharpmesh {

template <class T>
class BucketQueue {
 public:
  static constexpr int kPerOctave = 8;
  static constexpr int kBuckets = 64 * kPerOctave;  // keys up to floor * 2^64
  static constexpr std::size_t kKeep = 4096;        // buffer entries a bucket may keep

  // Keys at or below `floor` (and NaN) go to the lowest bucket.
  explicit BucketQueue(double floor = 1) : floor_(floor), buckets_(kBuckets) {}

  void clear() {
    for (Bucket& b : buckets_) {
      b.items.clear();
      b.head = 0;
    }
    size_ = 0;
    top_ = 0;
  }
  void reset(double floor) {
    clear();
    floor_ = floor;
  }

  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }

  // The bucket of a key: 0 for keys <= floor, kBuckets - 1 for keys beyond the range
  // (infinity included).
  int bucket(double key) const {
    if (!(key > floor_)) return 0;
    const double x = std::log2(key / floor_) * kPerOctave;
    if (!(x < kBuckets - 1)) return kBuckets - 1;
    return static_cast<int>(x);
  }

  void push(double key, const T& item) {
    const int b = bucket(key);
    buckets_[static_cast<std::size_t>(b)].items.push_back(item);
    top_ = std::max(top_, b);
    ++size_;
  }

  // The next item: the oldest of the highest non-empty bucket. Requires !empty().
  const T& top() {
    settle();
    const Bucket& b = buckets_[static_cast<std::size_t>(top_)];
    return b.items[b.head];
  }
  void pop() {
    settle();
    Bucket& b = buckets_[static_cast<std::size_t>(top_)];
    if (++b.head == b.items.size()) {
      // Emptied: give a large buffer back (the sum of every bucket's own peak can be far
      // above the queue's peak).
      if (b.items.capacity() > kKeep) std::vector<T>().swap(b.items);
      b.items.clear();
      b.head = 0;
    } else if (b.head >= kKeep && 2 * b.head >= b.items.size()) {
      // Drop the consumed front so a long-lived bucket does not grow without bound.
      b.items.erase(b.items.begin(), b.items.begin() + static_cast<std::ptrdiff_t>(b.head));
      b.head = 0;
      if (b.items.capacity() > 4 * b.items.size()) b.items.shrink_to_fit();
    }
    --size_;
  }

 private:
  struct Bucket {
    std::vector<T> items;
    std::size_t head = 0;
  };
  void settle() {
    while (top_ > 0 && buckets_[static_cast<std::size_t>(top_)].head ==
                           buckets_[static_cast<std::size_t>(top_)].items.size())
      --top_;
  }

  double floor_;
  std::vector<Bucket> buckets_;
  std::size_t size_ = 0;
  int top_ = 0;
};

}  // namespace sharpmesh
