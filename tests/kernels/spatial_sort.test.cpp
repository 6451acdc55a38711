// Tests of the Hilbert order and BRIO (kernels/spatial_sort.hpp).
#include "sharpmesh/kernels/spatial_sort.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <vector>

using Eigen::Vector3d;

TEST_CASE("Hilbert order of a full 8^3 block of cells steps between face-adjacent cells") {
  // Cell centres of the corner 8x8x8 block of the 2^21 grid over [0, 2^21]^3.
  const Vector3d lo(0, 0, 0), hi(1 << 21, 1 << 21, 1 << 21);
  std::vector<Vector3d> pts;
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j)
      for (int k = 0; k < 8; ++k) pts.emplace_back(i + 0.5, j + 0.5, k + 0.5);
  std::vector<std::pair<std::uint64_t, int>> keyed;
  for (int i = 0; i < 512; ++i) keyed.emplace_back(sharpmesh::hilbert_index(pts[i], lo, hi), i);
  std::sort(keyed.begin(), keyed.end());
  for (int i = 0; i < 512; ++i) CHECK(keyed[i].first == static_cast<std::uint64_t>(i));
  for (int i = 1; i < 512; ++i) {
    const Vector3d d = pts[keyed[i].second] - pts[keyed[i - 1].second];
    CHECK(d.lpNorm<1>() == 1.0);
  }
}

TEST_CASE("hilbert_sort and brio_order are deterministic permutations") {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(-3, 7);
  std::vector<Vector3d> pts(5000);
  for (auto& p : pts) p = Vector3d(u(rng), u(rng), u(rng));
  for (int i = 0; i < 100; ++i) pts.push_back(pts[i]);  // duplicates
  std::vector<std::uint32_t> idx(pts.size());
  std::iota(idx.begin(), idx.end(), 0u);
  sharpmesh::hilbert_sort(pts, idx);
  auto sorted = idx;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < sorted.size(); ++i) CHECK(sorted[i] == i);
  // Equal points are consecutive; consecutive points are close on average.
  double total = 0;
  for (std::size_t i = 1; i < idx.size(); ++i) total += (pts[idx[i]] - pts[idx[i - 1]]).norm();
  CHECK(total / static_cast<double>(idx.size()) < 1.5);  // random order: about 5.4
  for (int i = 0; i < 100; ++i) {
    const auto a = std::find(idx.begin(), idx.end(), static_cast<std::uint32_t>(i));
    const auto b = std::find(idx.begin(), idx.end(), static_cast<std::uint32_t>(5000 + i));
    CHECK(std::abs(static_cast<long>(a - b)) == 1);
  }
  sharpmesh::BrioOptions opt;
  const auto o1 = sharpmesh::brio_order(pts, opt);
  const auto o2 = sharpmesh::brio_order(pts, opt);
  CHECK(o1 == o2);
  auto s1 = o1;
  std::sort(s1.begin(), s1.end());
  CHECK(s1 == sorted);
  opt.seed = 99;
  CHECK(sharpmesh::brio_order(pts, opt) != o1);
  // The last round holds about 1 - ratio of the points (binomial: 4462 +- 24 of 5100) and
  // is Hilbert-sorted.
  const std::size_t tail = 4200;
  std::vector<std::uint32_t> last(o1.end() - tail, o1.end());
  auto resorted = last;
  sharpmesh::hilbert_sort(pts, resorted);
  CHECK(resorted == last);
  std::vector<std::uint32_t> longer(o1.end() - 4800, o1.end());
  auto resorted2 = longer;
  sharpmesh::hilbert_sort(pts, resorted2);
  CHECK(resorted2 != longer);  // reaches into an earlier round
  CHECK(sharpmesh::brio_order(std::vector<Vector3d>{}).empty());
}
