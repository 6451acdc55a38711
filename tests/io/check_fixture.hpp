// Shared by the checker tests (tests/io/mesh_check.test.cpp, tests/tools/check.test.cpp):
// a Delaunay mesh built by hand, so that valid and corrupted meshes need no mesher.
#pragma once

#include "sharpmesh/io/tet_mesh.hpp"

#include <array>
#include <cstdint>
#include <utility>

namespace check_test {

using sharpmesh::TetMesh;

// The Freudenthal-Kuhn triangulation of an n x n x n grid of unit cells: each cell split
// into 6 tets around its diagonal from (0,0,0) to (1,1,1); the cells' triangulations match
// across shared faces. Vertex (i,j,k) has id i + (n+1)(j + (n+1)k). Delaunay, with every
// cell's 8 corners cospherical.
inline TetMesh kuhn_grid(int n) {
  TetMesh m;
  const int s = n + 1;
  const auto vid = [s](int i, int j, int k) { return static_cast<std::uint32_t>(i + s * (j + s * k)); };
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) m.points.emplace_back(i, j, k);
  const int perms[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        for (int p = 0; p < 6; ++p) {
          int c[3] = {i, j, k};
          std::array<std::uint32_t, 4> t{};
          t[0] = vid(c[0], c[1], c[2]);
          for (int step = 0; step < 3; ++step) {
            ++c[perms[p][step]];
            t[step + 1] = vid(c[0], c[1], c[2]);
          }
          if (p >= 3) std::swap(t[1], t[2]);  // odd permutations are left-handed
          m.tets.push_back(t);
        }
  return m;
}

inline std::uint32_t grid_id(int n, int i, int j, int k) {
  return static_cast<std::uint32_t>(i + (n + 1) * (j + (n + 1) * k));
}

// The PLC that kuhn_grid(4) conforms to, as a .poly file: the cube [0,4]^3 (facets 1-6)
// with the square [1,3]^2 x {2} inside (facet 7; its centre (2,2,2) is a grid vertex).
inline const char* kCubeWithSquarePoly =
    "12 3 0 0\n"
    "1 0 0 0\n2 4 0 0\n3 0 4 0\n4 4 4 0\n5 0 0 4\n6 4 0 4\n7 0 4 4\n8 4 4 4\n"
    "9 1 1 2\n10 3 1 2\n11 3 3 2\n12 1 3 2\n"
    "7 0\n"
    "1\n4 1 3 4 2\n1\n4 5 6 8 7\n1\n4 1 2 6 5\n1\n4 3 7 8 4\n1\n4 1 5 7 3\n1\n4 2 4 8 6\n"
    "1\n4 9 10 11 12\n"
    "0\n0\n";

}  // namespace check_test
