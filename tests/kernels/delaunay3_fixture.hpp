// Point sets and checks shared by the Delaunay3 tests (delaunay3.test.cpp,
// delaunay3_remove.test.cpp): the same random, grid, cospherical and sphere inputs, so
// insertion and removal are tested on the same configurations.
#pragma once

#include "sharpmesh/kernels/delaunay3.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

namespace sharpmesh::test {

// n points uniform in the unit cube, every coordinate a multiple of 2^-53.
inline std::vector<Vec3> random_points(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Vec3> p(n);
  for (auto& x : p)
    for (int k = 0; k < 3; ++k) x[k] = static_cast<double>(rng() >> 11) * 0x1p-53;
  return p;
}

// The n x n x n grid of spacing step from the origin (cospherical, coplanar points).
inline std::vector<Vec3> grid_points(int n, double step = 1.0) {
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) p.emplace_back(i * step, j * step, k * step);
  return p;
}

// Integer points on the sphere x^2 + y^2 + z^2 = r2 (many cospherical, coplanar ones).
inline std::vector<Vec3> lattice_sphere(int r2) {
  std::vector<Vec3> p;
  const int r = static_cast<int>(std::sqrt(static_cast<double>(r2))) + 1;
  for (int x = -r; x <= r; ++x)
    for (int y = -r; y <= r; ++y)
      for (int z = -r; z <= r; ++z)
        if (x * x + y * y + z * z == r2) p.emplace_back(x, y, z);
  return p;
}

// n points on the unit sphere (normalised Gaussian triples): only nearly cospherical once
// rounded to doubles, so every one is a hull vertex.
inline std::vector<Vec3> sphere_points(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g;
  std::vector<Vec3> p(n);
  for (auto& x : p) {
    x = Vec3(g(rng), g(rng), g(rng));
    x.normalize();
  }
  return p;
}

// "ok", or why dt is not valid (Delaunay3::is_valid).
inline std::string check_valid(const Delaunay3& dt) {
  std::string why;
  return dt.is_valid(&why) ? std::string("ok") : why;
}

}  // namespace sharpmesh::test
