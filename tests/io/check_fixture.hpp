// Shared by the checker tests (tests/io/mesh_check.test.cpp, tests/tools/check.test.cpp):
// Delaunay meshes built by hand (of a cube, an L-shaped prism, a cube with a cubic hole),
// so that valid and corrupted meshes need no mesher, and the inputs they conform to.
#pragma once

#include "sharpmesh/io/tet_mesh.hpp"

#include <Eigen/LU>

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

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

// The tets of m for which keep(m, tet) holds (called once per tet, in order), the vertices no kept tet uses left out (the
// others renumbered in order). Only points and tets are kept.
template <class Keep>
TetMesh keep_tets(const TetMesh& m, Keep&& keep) {
  TetMesh out;
  std::vector<std::uint32_t> id(m.points.size(), ~std::uint32_t(0));
  std::vector<char> kept;  // keep is called once per tet, in order
  for (const auto& t : m.tets) {
    kept.push_back(keep(m, t) ? 1 : 0);
    if (kept.back())
      for (auto v : t) id[v] = 0;
  }
  for (std::size_t v = 0; v < m.points.size(); ++v)
    if (id[v] == 0) {
      id[v] = static_cast<std::uint32_t>(out.points.size());
      out.points.push_back(m.points[v]);
    }
  for (std::size_t i = 0; i < m.tets.size(); ++i)
    if (kept[i]) out.tets.push_back({id[m.tets[i][0]], id[m.tets[i][1]], id[m.tets[i][2]], id[m.tets[i][3]]});
  return out;
}

// The centroid of a tet of m.
inline Eigen::Vector3d centroid(const TetMesh& m, const std::array<std::uint32_t, 4>& t) {
  return (m.points[t[0]] + m.points[t[1]] + m.points[t[2]] + m.points[t[3]]) / 4;
}

// Inserts x, strictly inside a tet of m, by splitting that tet into four (the same
// orientation); returns x's vertex id, or ~0u when no tet holds x well inside.
inline std::uint32_t insert_vertex(TetMesh& m, const Eigen::Vector3d& x) {
  for (std::size_t i = 0; i < m.tets.size(); ++i) {
    const auto t = m.tets[i];
    const auto& p = m.points;
    Eigen::Matrix3d A;
    A << p[t[1]] - p[t[0]], p[t[2]] - p[t[0]], p[t[3]] - p[t[0]];
    const Eigen::Vector3d l = A.inverse() * (x - p[t[0]]);  // barycentric, rounded
    if (!(l.minCoeff() > 1e-3 && l.sum() < 1 - 1e-3)) continue;
    const auto xi = static_cast<std::uint32_t>(m.points.size());
    m.points.push_back(x);
    m.tets.erase(m.tets.begin() + static_cast<std::ptrdiff_t>(i));
    for (int k = 0; k < 4; ++k) {
      auto u = t;
      u[static_cast<std::size_t>(k)] = xi;
      m.tets.push_back(u);
    }
    return xi;
  }
  return ~std::uint32_t(0);
}

// kuhn_grid(n) (n even) without the cells of the notch [n/2, n]^2 x [0, n]: the L-shaped
// prism of lshape_poly(n), Delaunay (a subset of a Delaunay mesh's tets).
inline TetMesh kuhn_lshape(int n) {
  const double h = n / 2.0;
  return keep_tets(kuhn_grid(n), [h](const TetMesh& m, const auto& t) {
    const auto c = centroid(m, t);
    return c.x() < h || c.y() < h;
  });
}

// kuhn_grid(n) (n a multiple of 4) without the cells of the middle [n/4, 3n/4]^3: the
// cube with a cubic hole of nested_cubes_poly(n).
inline TetMesh kuhn_nested_hole(int n) {
  const double lo = n / 4.0, hi = 3 * n / 4.0;
  return keep_tets(kuhn_grid(n), [lo, hi](const TetMesh& m, const auto& t) {
    const auto c = centroid(m, t);
    return !(c.x() > lo && c.x() < hi && c.y() > lo && c.y() < hi && c.z() > lo && c.z() < hi);
  });
}

// The L-shaped prism [0,n]^2 minus the notch [n/2,n]^2, times [0,n], as a .poly: 12
// vertices, 8 facets (0: bottom, 1: top, 2-7: the sides from the x axis round).
inline std::string lshape_poly(int n) {
  const auto num = [](double x) {
    std::string s = std::to_string(x);
    s.erase(s.find_last_not_of('0') + 1);
    if (s.back() == '.') s.pop_back();
    return s;
  };
  const double a = n, b = n / 2.0;
  const double xy[6][2] = {{0, 0}, {a, 0}, {a, b}, {b, b}, {b, a}, {0, a}};
  std::string s = "# an L-shaped prism\n12 3 0 0\n";
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < 6; ++i)
      s += std::to_string(6 * k + i + 1) + " " + num(xy[i][0]) + " " + num(xy[i][1]) + " " +
           num(k * a) + "\n";
  s += "8 0\n1\n6 1 6 5 4 3 2\n1\n6 7 8 9 10 11 12\n";
  for (int i = 0; i < 6; ++i) {
    const int j = (i + 1) % 6;
    s += "1\n4 " + std::to_string(i + 1) + " " + std::to_string(j + 1) + " " +
         std::to_string(j + 7) + " " + std::to_string(i + 7) + "\n";
  }
  return s + "0\n0\n";
}

// The cube [0,n]^3 with the cube [n/4, 3n/4]^3 inside (facets 0-5 outer, 6-11 inner), as
// a .poly; with `hole`, the inner cube is a volume hole (a hole point near its centre).
inline std::string nested_cubes_poly(int n, bool hole) {
  std::string s = "# nested cubes\n16 3 0 0\n";
  const double lo[2] = {0, n / 4.0}, hi[2] = {static_cast<double>(n), 3 * n / 4.0};
  for (int c = 0; c < 2; ++c)
    for (int v = 0; v < 8; ++v)
      s += std::to_string(8 * c + v + 1) + " " + std::to_string(v & 1 ? hi[c] : lo[c]) + " " +
           std::to_string(v & 2 ? hi[c] : lo[c]) + " " + std::to_string(v & 4 ? hi[c] : lo[c]) + "\n";
  s += "12 0\n";
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (int c = 0; c < 2; ++c)
    for (const auto& q : quads)
      s += "1\n4 " + std::to_string(8 * c + q[0] + 1) + " " + std::to_string(8 * c + q[1] + 1) + " " +
           std::to_string(8 * c + q[2] + 1) + " " + std::to_string(8 * c + q[3] + 1) + "\n";
  // The hole point off the grid's vertices, edges and diagonal planes.
  const double q = n / 4.0;
  s += hole ? "1\n1 " + std::to_string(n / 2.0 + 0.13 * q) + " " + std::to_string(n / 2.0 + 0.21 * q) + " " +
                  std::to_string(n / 2.0 + 0.07 * q) + "\n"
            : "0\n";
  return s + "0\n";
}

}  // namespace check_test
