// Shared by the writer tests (tests/io/write_*.test.cpp, external_tools.test.cpp): a small
// hand-built output mesh with every field filled, awkward coordinates, and helpers.
#pragma once

#include "sharpmesh/io/tet_mesh.hpp"

#include <doctest/doctest.h>
#include <gmpxx.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace writer_test {

using sharpmesh::TetMesh;

// An axis-parallel box with awkward corner coordinates, split into the 6 Kuhn tetrahedra
// around its main diagonal (corner v has bit 0 = x, bit 1 = y, bit 2 = z), plus:
//  - point 8, in no tet (a dropped box point), with extreme coordinates;
//  - the 12 boundary triangles, face marker 2*axis + side (0..5);
//  - the 12 box edges, marker = their index 0..11;
//  - regions 7 (tets 0..2) and -4 (tets 3..5), qualities, owners, kinds, markers.
inline TetMesh cube_mesh() {
  TetMesh m;
  const double xs[2] = {0.1, 1.0 / 3.0 + 1.0};
  const double ys[2] = {-2.5e-7, 123456.789};
  const double zs[2] = {-1.0 / 7.0, std::nextafter(1.0, 2.0)};
  for (int v = 0; v < 8; ++v) m.points.emplace_back(xs[v & 1], ys[(v >> 1) & 1], zs[(v >> 2) & 1]);
  m.points.emplace_back(std::numeric_limits<double>::denorm_min(),
                        -std::numeric_limits<double>::max(), 2.0 / 3.0);

  // Kuhn tets: 0 -> 0+e_a -> 0+e_a+e_b -> 7 for every permutation (a, b, c). The
  // signed volume has the sign of the permutation; odd ones get two vertices swapped.
  const int perms[6][3] = {{0, 1, 2}, {1, 2, 0}, {2, 0, 1}, {0, 2, 1}, {2, 1, 0}, {1, 0, 2}};
  for (int i = 0; i < 6; ++i) {
    const auto& p = perms[i];
    const std::uint32_t b = 1u << p[0], c = b | (1u << p[1]);
    if (i < 3) m.tets.push_back({0, b, c, 7});
    else m.tets.push_back({0, c, b, 7});
  }
  m.tet_region = {7, 7, 7, -4, -4, -4};
  for (int i = 0; i < 6; ++i) m.tet_quality.push_back(1.0 / 3.0 + 0.1 * i);
  m.tet_quality[5] = std::numeric_limits<double>::denorm_min();

  // Boundary triangles: each box face split by its diagonal from its lowest to its
  // highest corner (the diagonal the Kuhn tets use).
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      std::vector<std::uint32_t> q;
      for (std::uint32_t v = 0; v < 8; ++v)
        if (((v >> axis) & 1u) == std::uint32_t(side)) q.push_back(v);
      // q is sorted: q[0] lowest, q[3] highest, q[1], q[2] the other two.
      m.faces.push_back({{q[0], q[1], q[3]}, 2 * axis + side});
      m.faces.push_back({{q[0], q[3], q[2]}, 2 * axis + side});
    }
  for (std::uint32_t v = 0; v < 8; ++v)
    for (std::uint32_t bit = 1; bit < 8; bit <<= 1)
      if (!(v & bit)) m.edges.push_back({{v, v | bit}, int(m.edges.size())});

  for (int v = 0; v < 8; ++v) {
    m.point_owner_dim.push_back(0);
    m.point_owner_id.push_back(v);
    m.point_kind.push_back(TetMesh::PointKind::input);
    m.point_marker.push_back(100 + v);
  }
  m.point_owner_dim.push_back(3);
  m.point_owner_id.push_back(-1);
  m.point_kind.push_back(TetMesh::PointKind::box);
  m.point_marker.push_back(0);
  return m;
}

// The same mesh without any optional array.
inline TetMesh bare_cube_mesh() {
  TetMesh m = cube_mesh();
  m.tet_region.clear();
  m.tet_quality.clear();
  m.point_owner_dim.clear();
  m.point_owner_id.clear();
  m.point_kind.clear();
  m.point_marker.clear();
  return m;
}

// Exact sign of det[b-a, c-a, d-a].
inline int volume_sign(const TetMesh& m, const std::array<std::uint32_t, 4>& t) {
  mpq_class e[3][3];
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k)
      e[r][k] = mpq_class(m.points[t[r + 1]][k]) - mpq_class(m.points[t[0]][k]);
  const mpq_class det = e[0][0] * (e[1][1] * e[2][2] - e[1][2] * e[2][1]) -
                        e[0][1] * (e[1][0] * e[2][2] - e[1][2] * e[2][0]) +
                        e[0][2] * (e[1][0] * e[2][1] - e[1][1] * e[2][0]);
  return sgn(det);
}

// Parses a double the way a correctly rounding reader does.
inline double parse_double(const std::string& s) {
  char* end = nullptr;
  const double x = std::strtod(s.c_str(), &end);
  REQUIRE_MESSAGE(end == s.c_str() + s.size(), "not a number: '" << s << "'");
  return x;
}

inline long long parse_int(const std::string& s) {
  char* end = nullptr;
  const long long x = std::strtoll(s.c_str(), &end, 10);
  REQUIRE_MESSAGE((!s.empty() && end == s.c_str() + s.size()), "not an integer: '" << s << "'");
  return x;
}

inline bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

inline std::vector<std::string> split(const std::string& line) {
  std::istringstream is(line);
  std::vector<std::string> out;
  for (std::string t; is >> t;) out.push_back(t);
  return out;
}

inline std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream is(text);
  for (std::string l; std::getline(is, l);) out.push_back(l);
  return out;
}

inline std::string read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  REQUIRE_MESSAGE(in.good(), "cannot open " << p);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void write_text(const std::filesystem::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
  REQUIRE(out.good());
}

// Names of the entries of a directory, sorted.
inline std::vector<std::string> entries(const std::filesystem::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

// A fresh empty directory, removed with everything in it at the end of the scope.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("sharpmesh-" + tag + "-" + std::to_string(::getpid()) + "-" +
             std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

}  // namespace writer_test
