#include "sharpmesh/modules/bucket_queue.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

using sharpmesh::BucketQueue;

TEST_CASE("bucket_queue: buckets are 1/kPerOctave of an octave above the floor") {
  BucketQueue<int> q(2.0);
  CHECK(q.bucket(1.0) == 0);
  CHECK(q.bucket(2.0) == 0);
  CHECK(q.bucket(std::nan("")) == 0);
  CHECK(q.bucket(4.0) == BucketQueue<int>::kPerOctave);
  CHECK(q.bucket(8.0) == 2 * BucketQueue<int>::kPerOctave);
  CHECK(q.bucket(std::numeric_limits<double>::infinity()) == BucketQueue<int>::kBuckets - 1);
  CHECK(q.bucket(1e300) == BucketQueue<int>::kBuckets - 1);
  // Monotone in the key.
  int last = 0;
  for (double k = 2.0; k < 1e6; k *= 1.01) {
    CHECK(q.bucket(k) >= last);
    last = q.bucket(k);
  }
}

TEST_CASE("bucket_queue: highest bucket first, first in first out within a bucket") {
  BucketQueue<int> q(1.0);
  q.push(3.0, 1);
  q.push(100.0, 2);
  q.push(3.01, 3);  // same bucket as 3.0
  q.push(1.5, 4);
  q.push(100.5, 5);  // same bucket as 100
  CHECK(q.size() == 5);
  std::vector<int> order;
  while (!q.empty()) {
    order.push_back(q.top());
    q.pop();
  }
  CHECK(order == std::vector<int>{2, 5, 1, 3, 4});
}

TEST_CASE("bucket_queue: agrees with a reference model under interleaved pushes and pops") {
  // Reference: per bucket a FIFO; pop takes the front of the highest non-empty bucket.
  std::mt19937_64 rng(7);
  std::lognormal_distribution<double> key(1.0, 1.5);
  BucketQueue<int> q(2.0);
  std::vector<std::vector<int>> ref(BucketQueue<int>::kBuckets);
  std::vector<std::size_t> head(BucketQueue<int>::kBuckets, 0);
  std::size_t ref_size = 0;
  int next = 0;
  for (int step = 0; step < 200000; ++step) {
    if (ref_size == 0 || rng() % 3 != 0) {
      const double k = 2.0 + key(rng);
      q.push(k, next);
      ref[static_cast<std::size_t>(q.bucket(k))].push_back(next);
      ++ref_size;
      ++next;
    } else {
      int b = BucketQueue<int>::kBuckets - 1;
      while (head[static_cast<std::size_t>(b)] == ref[static_cast<std::size_t>(b)].size()) --b;
      const int expect = ref[static_cast<std::size_t>(b)][head[static_cast<std::size_t>(b)]++];
      REQUIRE(q.top() == expect);
      q.pop();
      --ref_size;
    }
    REQUIRE(q.size() == ref_size);
  }
  q.clear();
  CHECK(q.empty());
  q.push(5.0, 42);
  CHECK(q.top() == 42);
}
