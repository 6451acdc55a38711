// Spatial sorting of points for incremental construction: Hilbert curve order and the
// biased randomized insertion order BRIO (Amenta, Choi & Rote, "Incremental constructions
// con BRIO", SoCG 2003), whose rounds are each sorted along the Hilbert curve. The Hilbert
// index follows Skilling, "Programming the Hilbert curve" (AIP Conf. Proc. 707, 2004).
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace sharpmesh {

struct BrioOptions {
  // Rounds: each point lands in the last round with probability 1 - ratio, in the one
  // before it with probability ratio (1 - ratio), and so on; the first round (expected
  // size at most `min_round`) takes the rest.
  double ratio = 0.125;
  std::size_t min_round = 64;
  std::uint64_t seed = 0x5eed5eedULL;  // deterministic pseudo-random round assignment
};

// Hilbert index of a point on the 2^21 x 2^21 x 2^21 grid laid over the box [lo, hi]
// (coordinates are clamped into the box): consecutive indices are adjacent grid cells.
std::uint64_t hilbert_index(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                            const Eigen::Vector3d& hi);

// Sorts `indices` (into `points`) along the Hilbert curve over the bounding box of all of
// `points`, on a grid of 2^b cells per axis with b adapted to points.size() (a few
// hundred cells per point, b <= 19); ties (points in one cell) are ordered by coordinates,
// then by index, so the order is deterministic and equal points are consecutive.
void hilbert_sort(std::span<const Eigen::Vector3d> points, std::span<std::uint32_t> indices);

// A permutation of 0..points.size()-1 in BRIO order, each round Hilbert-sorted as by
// hilbert_sort (same box and grid for every round, so the rounds follow the same curve).
// A point's round is drawn from a hash of its coordinates and the seed, so equal points
// share a round and end up consecutive. If round_starts is given it receives the position
// in the order where each round begins. Temporary memory: 16 bytes per point, freed on
// return; the points are read sequentially.
std::vector<std::uint32_t> brio_order(std::span<const Eigen::Vector3d> points,
                                      const BrioOptions& options = BrioOptions(),
                                      std::vector<std::size_t>* round_starts = nullptr);

}  // namespace sharpmesh
