#include "sharpmesh/kernels/spatial_sort.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <utility>

namespace sharpmesh {
namespace {

constexpr int kBits = 21;  // at most 3 * 21 = 63 bits of Hilbert index

// Spreads the low 21 bits of x so that bit i moves to bit 3i.
std::uint64_t spread3(std::uint64_t x) {
  x &= 0x1FFFFFULL;
  x = (x | (x << 32)) & 0x001F00000000FFFFULL;
  x = (x | (x << 16)) & 0x001F0000FF0000FFULL;
  x = (x | (x << 8)) & 0x100F00F00F00F00FULL;
  x = (x | (x << 4)) & 0x10C30C30C30C30C3ULL;
  x = (x | (x << 2)) & 0x1249249249249249ULL;
  return x;
}

// Skilling's "AxesToTranspose" for 3 axes of `bits` bits, then the transposed index bits
// interleaved (axis 0 most significant at every level).
std::uint64_t hilbert_from_cells(std::uint32_t cx, std::uint32_t cy, std::uint32_t cz,
                                 int bits) {
  std::uint32_t x[3] = {cx, cy, cz};
  const std::uint32_t m = 1u << (bits - 1);
  for (std::uint32_t q = m; q > 1; q >>= 1) {  // inverse undo
    const std::uint32_t p = q - 1;
    for (int i = 0; i < 3; ++i) {
      if (x[i] & q) {
        x[0] ^= p;  // invert
      } else {      // exchange
        const std::uint32_t t = (x[0] ^ x[i]) & p;
        x[0] ^= t;
        x[i] ^= t;
      }
    }
  }
  x[1] ^= x[0];  // Gray encode
  x[2] ^= x[1];
  std::uint32_t t = 0;
  for (std::uint32_t q = m; q > 1; q >>= 1)
    if (x[2] & q) t ^= q - 1;
  x[0] ^= t;
  x[1] ^= t;
  x[2] ^= t;
  return (spread3(x[0]) << 2) | (spread3(x[1]) << 1) | spread3(x[2]);
}

struct Grid {
  double lo[3];
  double scale[3];
  int bits;
};

// A 2^bits grid per axis over [lo, hi].
Grid make_grid(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int bits = kBits) {
  Grid g{};
  g.bits = bits;
  for (int k = 0; k < 3; ++k) {
    g.lo[k] = lo[k];
    const double ext = hi[k] - lo[k];
    g.scale[k] = ext > 0 && std::isfinite(ext) ? static_cast<double>(1u << bits) / ext : 0.0;
  }
  return g;
}

// Enough resolution to separate n points (a few hundred cells per point), no more: the
// key's cost is linear in the bits.
int bits_for(std::size_t n) {
  int log2n = 0;
  while ((std::size_t{1} << log2n) < n && log2n < 62) ++log2n;
  return std::clamp((log2n + 2) / 3 + 3, 4, 19);
}

std::uint32_t cell(double x, double lo, double scale, int bits) {
  const double s = (x - lo) * scale;
  const std::uint32_t top = (1u << bits) - 1;
  if (!(s > 0)) return 0;  // also NaN
  if (s >= static_cast<double>(top)) return top;
  return static_cast<std::uint32_t>(s);
}

std::uint64_t key_of(const Grid& g, const Eigen::Vector3d& p) {
  return hilbert_from_cells(cell(p[0], g.lo[0], g.scale[0], g.bits),
                            cell(p[1], g.lo[1], g.scale[1], g.bits),
                            cell(p[2], g.lo[2], g.scale[2], g.bits), g.bits);
}

void bounding_box(std::span<const Eigen::Vector3d> points, Eigen::Vector3d& lo,
                  Eigen::Vector3d& hi) {
  lo.setConstant(0);
  hi.setConstant(0);
  bool first = true;
  for (const auto& p : points) {
    if (!p.allFinite()) continue;
    if (first) {
      lo = hi = p;
      first = false;
    } else {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
}

struct Keyed {
  std::uint64_t key;
  std::uint32_t index;
};

void sort_keyed(std::span<const Eigen::Vector3d> points, std::vector<Keyed>& buf) {
  std::sort(buf.begin(), buf.end(), [&](const Keyed& a, const Keyed& b) {
    if (a.key != b.key) return a.key < b.key;
    const auto& p = points[a.index];
    const auto& q = points[b.index];
    for (int k = 0; k < 3; ++k)
      if (p[k] != q[k]) return p[k] < q[k];
    return a.index < b.index;
  });
}

void sort_by_key(std::span<const Eigen::Vector3d> points, const Grid& g,
                 std::span<std::uint32_t> indices, std::vector<Keyed>& buf) {
  buf.resize(indices.size());
  for (std::size_t i = 0; i < indices.size(); ++i)
    buf[i] = Keyed{key_of(g, points[indices[i]]), indices[i]};
  sort_keyed(points, buf);
  for (std::size_t i = 0; i < indices.size(); ++i) indices[i] = buf[i].index;
}

// splitmix64: a small, well-mixed deterministic generator.
std::uint64_t next_random(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

}  // namespace

std::uint64_t hilbert_index(const Eigen::Vector3d& p, const Eigen::Vector3d& lo,
                            const Eigen::Vector3d& hi) {
  return key_of(make_grid(lo, hi), p);
}

void hilbert_sort(std::span<const Eigen::Vector3d> points, std::span<std::uint32_t> indices) {
  Eigen::Vector3d lo, hi;
  bounding_box(points, lo, hi);
  std::vector<Keyed> buf;
  sort_by_key(points, make_grid(lo, hi, bits_for(points.size())), indices, buf);
}

std::vector<std::uint32_t> brio_order(std::span<const Eigen::Vector3d> points,
                                      const BrioOptions& options,
                                      std::vector<std::size_t>* round_starts) {
  const std::size_t n = points.size();
  std::vector<std::uint32_t> order(n);
  if (n == 0) return order;
  Eigen::Vector3d lo, hi;
  bounding_box(points, lo, hi);
  const Grid g = make_grid(lo, hi, bits_for(n));  // 3 * bits <= 57: 6 bits left for the round
  // Rounds: a point is in round K - k with probability ratio^k (1 - ratio) (k < K), the
  // first round taking the rest, K the least count with n ratio^K <= min_round. The draw
  // is a hash of (seed, index), so each point's round does not depend on the others.
  const double ratio = std::clamp(options.ratio, 0.0, 0.95);
  const std::size_t min_round = std::max<std::size_t>(options.min_round, 1);
  int rounds = 0;
  std::uint64_t threshold[64];  // threshold[k] = ratio^(k+1) in 0.64 fixed point
  double expect = static_cast<double>(n), power = 1.0;
  while (expect > static_cast<double>(min_round) && rounds < 63 && ratio > 0) {
    expect *= ratio;
    power *= ratio;
    threshold[rounds++] = static_cast<std::uint64_t>(std::ldexp(power, 64) * (1 - 1e-12));
  }
  std::vector<Keyed> buf(n);
  for (std::size_t i = 0; i < n; ++i) {
    // The draw hashes the coordinates: equal points share their round (and, sorted by
    // coordinates within a key, end up consecutive).
    std::uint64_t state = options.seed;
    for (int k = 0; k < 3; ++k) {
      const double x = points[i][k] + 0.0;  // -0.0 -> +0.0
      std::uint64_t bits;
      std::memcpy(&bits, &x, sizeof bits);
      state ^= bits;
      state = next_random(state);
    }
    const std::uint64_t u = next_random(state);
    int k = 0;
    while (k < rounds && u < threshold[k]) ++k;
    const auto round = static_cast<std::uint64_t>(rounds - k);
    buf[i] = Keyed{(round << 57) | key_of(g, points[i]), static_cast<std::uint32_t>(i)};
  }
  sort_keyed(points, buf);
  if (round_starts != nullptr) round_starts->clear();
  for (std::size_t i = 0; i < n; ++i) {
    order[i] = buf[i].index;
    if (round_starts != nullptr && (i == 0 || (buf[i].key >> 57) != (buf[i - 1].key >> 57)))
      round_starts->push_back(i);
  }
  return order;
}

}  // namespace sharpmesh
