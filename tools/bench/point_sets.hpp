// Point sets for the Delaunay benchmark. All are generated from a seeded std::mt19937_64
// (whose output sequence the C++ standard fixes) mapped to doubles and indices by our own
// code, so the same seed gives bit-identical points on every platform and library.
#pragma once

#include <cstdint>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "sharpmesh/kernels/delaunay3.hpp"

namespace sharpmesh::bench {

struct PointSet {
  std::vector<Vec3> points;
  std::string distribution;  // "uniform", "grid", "sphere" or "file"
  std::size_t size() const { return points.size(); }
};

// A double uniform in [0, 1): the top 53 bits of one 64-bit draw, times 2^-53.
double unit_double(std::mt19937_64& rng);
// An integer uniform in [0, bound), bound > 0, without modulo bias (rejection).
std::uint64_t bounded_index(std::mt19937_64& rng, std::uint64_t bound);

// n points uniform in the unit cube [0,1)^3.
PointSet uniform_cube_points(std::size_t n, std::uint64_t seed);
// The k*k*k integer grid {0..k-1}^3, in an order shuffled (Fisher-Yates) by the seed.
PointSet grid_points(std::size_t k, std::uint64_t seed);
// n points on the unit sphere around the origin: points uniform in the ball of radius 1
// (rejection from [-1,1)^3, excluding radii below 1e-3) divided by their norm. Rounded,
// they are only approximately cospherical (|p| = 1 within a few ulps).
PointSet sphere_points(std::size_t n, std::uint64_t seed);
// The points of a TetGen .node file (3D; attributes and boundary markers are ignored).
// Throws sharpmesh::InputError naming the file and line on malformed input.
PointSet read_node_file(const std::string& path);
// Writes a TetGen .node file, coordinates with 17 significant digits, indices from 0.
void write_node_file(const std::string& path, std::span<const Vec3> points);
// The coordinates as x0 y0 z0 x1 ... (for the binary points file).
std::vector<double> flat_coordinates(std::span<const Vec3> points);

}  // namespace sharpmesh::bench
