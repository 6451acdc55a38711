#include "sharpmesh/modules/quality_report.hpp"

#include "sharpmesh/kernels/constructions.hpp"
#include "sharpmesh/kernels/face_triangulation.hpp"
#include "sharpmesh/kernels/predicates.hpp"
#include "sharpmesh/modules/collar.hpp"
#include "sharpmesh/modules/detail/spatial_index.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace sharpmesh {

namespace {

// A collar simplex as the report tests it: a triangle (three store ids) or a subsegment
// (c == kNoIndex).
struct Simplex {
  Index a, b, c;
};

// The box around a ball of rounded centre o and radius r, widened by a relative margin
// so that the exact / rounded membership tests are never cut off by the box's rounding.
Aabb ball_box(const Vec3& o, double r) {
  const double m = r * (1 + 1e-9) + 1e-300;
  return {o - Vec3::Constant(m), o + Vec3::Constant(m)};
}

void number(std::string& out, const char* key, double v) {
  char buf[64];
  if (std::isfinite(v)) std::snprintf(buf, sizeof buf, "\"%s\": %.10g", key, v);
  else std::snprintf(buf, sizeof buf, "\"%s\": null", key);
  out += buf;
}

void count(std::string& out, const char* key, std::size_t v) {
  out += '"';
  out += key;
  out += "\": ";
  out += std::to_string(v);
}

std::array<Index, 4> sorted_vertices(const Delaunay3& d, Delaunay3::TetId t) {
  std::array<Index, 4> v{d.tet_vertex(t, 0), d.tet_vertex(t, 1), d.tet_vertex(t, 2),
                         d.tet_vertex(t, 3)};
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

double tet_radius_edge_ratio(const MeshStore& store, Delaunay3::TetId t) {
  const auto v = sorted_vertices(store.delaunay(), t);
  return radius_edge_ratio(store.point(v[0]), store.point(v[1]), store.point(v[2]),
                           store.point(v[3]));
}

Vec3 tet_circumcenter(const MeshStore& store, Delaunay3::TetId t) {
  const Delaunay3& d = store.delaunay();
  const double* q[4];
  for (int i = 0; i < 4; ++i) q[i] = d.point_data(d.tet_vertex(t, i));  // orient3d > 0
  auto inside = [&](const Vec3& c) {
    return c.allFinite() && insphere(q[0], q[1], q[2], q[3], c.data()) == Sign::positive;
  };
  const auto v = sorted_vertices(d, t);
  std::array<Vec3, 4> p;
  for (int i = 0; i < 4; ++i) p[i] = store.point(v[i]);
  const Vec3 c = circumcenter(p[0], p[1], p[2], p[3]);
  if (inside(c)) return c;
  std::array<int, 4> order{0, 1, 2, 3};
  std::array<double, 4> radius;
  std::array<Vec3, 4> centre;
  for (int i = 0; i < 4; ++i) {
    const Vec3& a = p[(i + 1) % 4];
    const Vec3& b = p[(i + 2) % 4];
    const Vec3& e = p[(i + 3) % 4];
    centre[i] = circumcenter(a, b, e);
    radius[i] = circumradius(a, b, e);
  }
  std::stable_sort(order.begin(), order.end(), [&](int x, int y) { return radius[x] > radius[y]; });
  for (int i : order)
    if (inside(centre[i])) return centre[i];
  return Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
}

std::string QualityReport::to_json() const {
  std::string j = "{";
  number(j, "kappa", kappa);
  j += ", ";
  count(j, "tets", tets);
  j += ", ";
  count(j, "collar_triangles", collar_triangles);
  j += ", ";
  count(j, "collar_subsegments", collar_subsegments);
  j += ", ";
  number(j, "worst_ratio", worst_ratio);
  j += ", ";
  count(j, "bad", bad);
  j += ", ";
  count(j, "near_collar", near_collar);
  j += ", ";
  number(j, "worst_ratio_not_near_collar", worst_ratio_not_near_collar);
  j += ", ";
  number(j, "min_dihedral", min_dihedral);
  j += ", ";
  number(j, "max_dihedral", max_dihedral);
  j += ", ";
  number(j, "min_dihedral_not_near_collar", min_dihedral_not_near_collar);
  auto counts = [&](const char* key, const std::array<std::size_t, 3>& c) {
    j += ", \"";
    j += key;
    j += "\": {";
    for (std::size_t i = 0; i < c.size(); ++i) {
      char buf[32];
      std::snprintf(buf, sizeof buf, "%s\"below_%g\": ", i ? ", " : "", kSmallDihedral[i]);
      j += buf;
      j += std::to_string(c[i]);
    }
    j += "}";
  };
  counts("small_dihedral_near_collar", small_dihedral_near_collar);
  counts("small_dihedral_not_near_collar", small_dihedral_not_near_collar);
  j += ", \"theorem4\": ";
  j += theorem4_holds() ? "true" : "false";
  j += "}";
  return j;
}

QualityReport quality_report(const MeshStore& store, double kappa, std::span<const char> excluded) {
  if (!std::isfinite(kappa) || !(kappa > 0))
    throw std::invalid_argument("quality_report: kappa must be positive and finite");
  QualityReport r;
  r.kappa = kappa;
  const Delaunay3& d = store.delaunay();
  const CollarRecords& collar = store.collar();

  // Every collar simplex and the box of its circumball.
  std::vector<Simplex> simplices;
  std::vector<Aabb> boxes;
  {
    const FaceMeshes& fm = store.face_meshes();
    for (Index f = 0; !collar.empty() && f < fm.size(); ++f) {
      const FaceTriangulation& ft = fm.mesh(f);
      ft.for_each_inside_triangle([&](FaceTriangulation::TriangleId id) {
        const std::array<Index, 3> t = fm.corners({f, ft.handle(id)});
        if (collar.collar_triangle_piece(store, t[0], t[1], t[2]) == kNoIndex) return;
        const Vec3 a = store.point(t[0]), b = store.point(t[1]), c = store.point(t[2]);
        const Vec3 o = circumcenter(a, b, c);
        if (!o.allFinite()) return;
        const double r2 =
            std::min({(a - o).squaredNorm(), (b - o).squaredNorm(), (c - o).squaredNorm()});
        simplices.push_back({t[0], t[1], t[2]});
        boxes.push_back(ball_box(o, std::sqrt(r2)));
        ++r.collar_triangles;
      });
    }
    std::vector<Subsegment> subs;
    // Collar subsegments (CollarRecords::is_collar_subsegment).
    for (Index s = 0; s < store.plc().num_segments(); ++s) {
      if (store.segment_start(s) == kNoIndex) continue;
      store.subsegments(s, subs);
      for (const Subsegment& sub : subs) {
        if (!collar.is_collar_subsegment(store, sub)) continue;
        const Vec3 a = store.point(sub.a), b = store.point(sub.b);
        simplices.push_back({sub.a, sub.b, kNoIndex});
        boxes.push_back(ball_box(0.5 * (a + b), 0.5 * (b - a).norm()));
        ++r.collar_subsegments;
      }
    }
  }
  const AabbTree tree(boxes);

  auto near_collar = [&](const Vec3& p) {
    bool hit = false;
    tree.query(Aabb::of_point(p), [&](std::uint32_t i) {
      if (hit) return;
      const Simplex& s = simplices[i];
      if (s.c != kNoIndex)
        hit = in_triangle_circumball(store.point(s.a), store.point(s.b), store.point(s.c), p);
      else
        hit = in_diametral_sphere(d.point_data(s.a), d.point_data(s.b), p.data()) == Sign::positive;
    });
    return hit;
  };

  constexpr double kDeg = 180.0 / std::numbers::pi;
  r.min_dihedral = 180;
  r.max_dihedral = 0;
  d.for_each_finite_tet([&](Delaunay3::TetId t) {
    if (!excluded.empty() && t < excluded.size() && excluded[t]) return;
    // Sorted vertex ids, as Step 3 measures (the rounded values then do not depend on the
    // order a tetrahedron stores its vertices in).
    const auto v = sorted_vertices(d, t);
    const Vec3 a = d.point(v[0]), b = d.point(v[1]), c = d.point(v[2]), e = d.point(v[3]);
    ++r.tets;
    const double ratio = radius_edge_ratio(a, b, c, e);
    r.worst_ratio = std::max(r.worst_ratio, ratio);
    double smallest = 180;
    for (double x : dihedral_angles(a, b, c, e)) {
      smallest = std::min(smallest, x * kDeg);
      r.max_dihedral = std::max(r.max_dihedral, x * kDeg);
    }
    r.min_dihedral = std::min(r.min_dihedral, smallest);
    const bool bad = ratio > kappa;
    if (bad) ++r.bad;
    const bool small = smallest < QualityReport::kSmallDihedral.back();
    // Only tetrahedra that could change a count or an extreme away from the collar need
    // the search.
    if (!bad && !small && ratio <= r.worst_ratio_not_near_collar &&
        smallest >= r.min_dihedral_not_near_collar)
      return;
    const Vec3 o = tet_circumcenter(store, t);
    const bool near = o.allFinite() && near_collar(o);
    if (near && bad) ++r.near_collar;
    if (!near) {
      r.worst_ratio_not_near_collar = std::max(r.worst_ratio_not_near_collar, ratio);
      r.min_dihedral_not_near_collar = std::min(r.min_dihedral_not_near_collar, smallest);
    }
    for (std::size_t i = 0; i < QualityReport::kSmallDihedral.size(); ++i) {
      if (smallest >= QualityReport::kSmallDihedral[i]) continue;
      ++(near ? r.small_dihedral_near_collar : r.small_dihedral_not_near_collar)[i];
    }
  });
  if (r.tets == 0) r.min_dihedral = 0;
  return r;
}

}  // namespace sharpmesh
