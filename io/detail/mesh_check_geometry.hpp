// Exact intersection tests and a uniform grid for the mesh checker (io/mesh_check.cpp,
// docs/check.md). Internal: not installed, used by the checker and its tests only.
//
// Every test here is exact: it calls only orient2d / orient3d on the given doubles
// (kernels/predicates.hpp), never a rounded construction. Tets are given as four corner
// pointers in TetMesh's right-handed order (det[b-a, c-a, d-a] > 0, orient3d(a,b,c,d) < 0).
#pragma once

#include "sharpmesh/kernels/predicates.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <vector>

namespace sharpmesh::detail::check {

using Vec3 = Eigen::Vector3d;
using TetCorners = std::array<const double*, 4>;

// Faces of a right-handed tet {0, 1, 2, 3}: face k is opposite vertex k, its local
// vertices counterclockwise seen from outside (orient3d(face, x) > 0 for x on the tet's
// side of the face's plane).
inline constexpr int kFaceOut[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};
inline constexpr int kTetEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

// Does segment pq cross the closed triangle abc, p and q strictly on opposite sides of
// its plane?
inline bool segment_crosses_triangle(const double* p, const double* q, const double* a,
                                     const double* b, const double* c) {
  const Sign sp = orient3d(a, b, c, p), sq = orient3d(a, b, c, q);
  if (sp == Sign::zero || sq == Sign::zero || sp == sq) return false;
  const int s1 = to_int(orient3d(p, q, a, b));
  const int s2 = to_int(orient3d(p, q, b, c));
  const int s3 = to_int(orient3d(p, q, c, a));
  return (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0);
}

// Are a, b, c collinear (or not all distinct)? Three points are collinear exactly when
// their three axis projections are.
inline bool collinear(const double* a, const double* b, const double* c) {
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const double pa[2] = {a[i], a[j]}, pb[2] = {b[i], b[j]}, pc[2] = {c[i], c[j]};
    if (orient2d(pa, pb, pc) != Sign::zero) return false;
  }
  return true;
}

// Does the closed segment uw meet the open tet (its interior)? They are disjoint exactly
// when a plane separates them with the segment on one closed side and the tet on the
// other, and such a plane can be chosen among (1) the tet's face planes (the segment on
// the closed outer side) and (2) the planes through u, w and a tet vertex q not on the
// line uw (the tet on one closed side): if the line uw misses the open tet, a plane
// through the line touching the tet contains a vertex; if the line meets it but the
// segment does not, the face through which the line leaves the tet before the segment
// separates.
inline bool segment_meets_open_tet(const double* u, const double* w, const TetCorners& t) {
  for (const auto& f : kFaceOut)
    if (orient3d(t[f[0]], t[f[1]], t[f[2]], u) != Sign::positive &&
        orient3d(t[f[0]], t[f[1]], t[f[2]], w) != Sign::positive)
      return false;
  for (int i = 0; i < 4; ++i) {
    if (collinear(u, w, t[i])) continue;
    int lo = 0, hi = 0;
    for (int j = 0; j < 4; ++j) {
      if (j == i) continue;
      const int s = to_int(orient3d(u, w, t[i], t[j]));
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
    if (lo == 0 || hi == 0) return false;  // all on one closed side
  }
  return true;
}

// Does the closed triangle abc meet the open tet? Exactly when an edge of the triangle
// meets the open tet, or (every edge missing it) the tet's cross-section by the
// triangle's plane lies in the triangle, so that an edge of the tet crosses the closed
// triangle with its endpoints strictly on opposite sides. The second test also fires for
// a tet edge through the triangle's boundary whose tet only touches the triangle: a
// vertex or edge of one simplex inside an edge of another, which a triangulation never
// has.
inline bool triangle_meets_open_tet(const double* a, const double* b, const double* c,
                                    const TetCorners& t) {
  for (const auto& e : kTetEdges)
    if (segment_crosses_triangle(t[e[0]], t[e[1]], a, b, c)) return true;
  return segment_meets_open_tet(a, b, t) || segment_meets_open_tet(b, c, t) ||
         segment_meets_open_tet(c, a, t);
}

// Do the relative interiors of the triangles abc and def, all six points on one plane,
// overlap? In the axis projection where abc is not degenerate (an affine bijection of the
// plane): two convex polygons have disjoint interiors exactly when the line of an edge of
// one has the other on its closed outer side (an edge of their Minkowski difference).
// False for a degenerate triangle.
inline bool coplanar_triangles_overlap(const double* a, const double* b, const double* c,
                                       const double* d, const double* e, const double* f) {
  for (int k = 2; k >= 0; --k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;
    const auto p = [&](const double* x) { return std::array<double, 2>{x[i], x[j]}; };
    const std::array<std::array<double, 2>, 3> X = {p(a), p(b), p(c)}, Y = {p(d), p(e), p(f)};
    const int sx = to_int(orient2d(X[0].data(), X[1].data(), X[2].data()));
    if (sx == 0) continue;
    const int sy = to_int(orient2d(Y[0].data(), Y[1].data(), Y[2].data()));
    if (sy == 0) return false;
    const auto separates = [](const std::array<std::array<double, 2>, 3>& P, int s,
                              const std::array<std::array<double, 2>, 3>& Q) {
      for (int m = 0; m < 3; ++m) {
        const double* e0 = P[m].data();
        const double* e1 = P[(m + 1) % 3].data();
        bool outside = true;
        for (const auto& q : Q)
          if (s * to_int(orient2d(e0, e1, q.data())) > 0) outside = false;
        if (outside) return true;
      }
      return false;
    };
    return !separates(X, sx, Y) && !separates(Y, sy, X);
  }
  return false;
}

// Where is x relative to the closed tet: 1 strictly inside, 0 on its boundary, -1 outside.
inline int tet_side(const TetCorners& t, const double* x) {
  int result = 1;
  for (const auto& f : kFaceOut) {
    const Sign s = orient3d(t[f[0]], t[f[1]], t[f[2]], x);
    if (s == Sign::negative) return -1;
    if (s == Sign::zero) result = 0;
  }
  return result;
}

// A uniform grid of cells over a box, each cell listing the items whose (closed) boxes
// reach it. Rounded coordinates only choose cells, monotonically, so a query box visits
// every item whose box meets it (items whose boxes reach outside the grid's box are
// clamped to its border cells, as are queries); a point item is listed in one cell.
class BoxGrid {
 public:
  // About `target_cells` cells over [lo, hi] (at least one; at most 2^24).
  void init(const Vec3& lo, const Vec3& hi, double target_cells) {
    lo_ = lo;
    const Vec3 ext = (hi - lo).cwiseMax(Vec3::Constant(0));
    const double big = std::max(ext.maxCoeff(), std::numeric_limits<double>::min());
    const Vec3 e = ext.cwiseMax(Vec3::Constant(big * 1e-3));
    const double cells = std::clamp(target_cells, 1.0, double(1 << 24));
    const double h = std::cbrt(e.x() * e.y() * e.z() / cells);
    for (int k = 0; k < 3; ++k) {
      n_[k] = std::clamp(static_cast<int>(std::ceil(e[k] / h)), 1, 1 << 12);
      w_[k] = e[k] / n_[k];
    }
    offset_.assign(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2] + 1, 0);
  }

  // Items 0..n-1 with boxes box(i) -> {lo, hi}.
  template <class Box>
  void fill(std::size_t n, Box&& box) {
    std::vector<std::uint32_t> count(offset_.size(), 0);
    for (int pass = 0; pass < 2; ++pass) {
      for (std::size_t i = 0; i < n; ++i) {
        const auto [blo, bhi] = box(i);
        const auto r = range(blo, bhi);
        for (int z = r[4]; z <= r[5]; ++z)
          for (int y = r[2]; y <= r[3]; ++y)
            for (int x = r[0]; x <= r[1]; ++x) {
              const std::size_t cell = index(x, y, z);
              if (pass == 0) ++count[cell + 1];
              else items_[offset_[cell] + count[cell]++] = static_cast<std::uint32_t>(i);
            }
      }
      if (pass == 0) {
        std::partial_sum(count.begin(), count.end(), offset_.begin());
        items_.resize(offset_.back());
        std::fill(count.begin(), count.end(), 0);
      }
    }
  }

  // Calls visit(item) for the items of every cell meeting [lo, hi] (an item may come
  // more than once, from several cells); stops when visit returns true.
  template <class Visit>
  bool visit(const Vec3& lo, const Vec3& hi, Visit&& visit) const {
    const auto r = range(lo, hi);
    for (int z = r[4]; z <= r[5]; ++z)
      for (int y = r[2]; y <= r[3]; ++y)
        for (int x = r[0]; x <= r[1]; ++x) {
          const std::size_t cell = index(x, y, z);
          for (std::uint32_t k = offset_[cell]; k < offset_[cell + 1]; ++k)
            if (visit(items_[k])) return true;
        }
    return false;
  }

  std::size_t num_entries() const { return items_.size(); }

 private:
  std::size_t index(int x, int y, int z) const {
    return (static_cast<std::size_t>(z) * n_[1] + y) * n_[0] + x;
  }
  // Cell ranges [x0, x1, y0, y1, z0, z1] of a box, clamped to the grid. The rounded cell
  // coordinate floor((x - lo) / w) is monotone in x, so a point of two boxes lies in a
  // cell of both ranges: two boxes that meet share a cell, and a point is listed once.
  std::array<int, 6> range(const Vec3& lo, const Vec3& hi) const {
    std::array<int, 6> r{};
    for (int k = 0; k < 3; ++k) {
      const auto cell = [&](double x) {
        const double c = std::floor((x - lo_[k]) / w_[k]);
        if (!(c > 0)) return 0;  // also NaN
        return c >= n_[k] - 1 ? n_[k] - 1 : static_cast<int>(c);
      };
      r[2 * k] = cell(lo[k]);
      r[2 * k + 1] = cell(hi[k]);
    }
    return r;
  }

  Vec3 lo_ = Vec3::Zero(), w_ = Vec3::Ones();
  std::array<int, 3> n_{1, 1, 1};
  std::vector<std::uint32_t> offset_, items_;
};

}  // namespace sharpmesh::detail::check
