// Helpers shared by the Plc tests: hand-made PlcInputs and measurements of a built Plc.
#pragma once

#include "sharpmesh/modules/plc.hpp"

#include <Eigen/Geometry>
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <numbers>
#include <string>
#include <vector>

namespace sharpmesh::test {

// A triangular bipyramid: base triangle (circumradius 1) at z = 0 as facet 0, apexes at
// z = +h (vertex 3) and -h (vertex 4). With h = 2 the two tets (base + apex) are
// Delaunay, so after Step 0 (box far away: margin 2) the mesh conforms; with h = 0.3 the
// Delaunay tetrahedralization of the five points is three tets around the apex-apex edge,
// the base is no union of mesh triangles and the two halves are one region.
inline PlcInput bipyramid(double h) {
  PlcInput in;
  in.source = "bipyramid";
  in.points = {{1, 0, 0},
               {-0.5, 0.8660254037844386, 0},
               {-0.5, -0.8660254037844386, 0},
               {0, 0, h},
               {0, 0, -h}};
  const std::vector<std::vector<std::uint32_t>> tris = {{0, 1, 2}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3},
                                                        {0, 1, 4}, {1, 2, 4}, {2, 0, 4}};
  for (const auto& t : tris) {
    PlcInput::Facet f;
    f.polygons = {t};
    in.facets.push_back(f);
  }
  return in;
}

// The unit cube [0, 1]^3, one quadrilateral facet per side (outward counterclockwise).
inline PlcInput unit_cube() {
  PlcInput in;
  in.source = "cube";
  in.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0},
               {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
  for (const auto& q : std::vector<std::vector<std::uint32_t>>{
           {0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}) {
    PlcInput::Facet f;
    f.polygons = {q};
    in.facets.push_back(f);
  }
  return in;
}

struct InputBuilder {
  PlcInput in;
  InputBuilder() { in.source = "test.poly"; }

  Index point(double x, double y, double z, int line = 0) {
    in.points.emplace_back(x, y, z);
    in.point_lines.push_back(line);
    return static_cast<Index>(in.points.size() - 1);
  }
  PlcInput::Facet& facet(std::vector<std::vector<std::uint32_t>> polygons,
                         std::vector<Vec3> holes = {}, int marker = 0, int line = 0) {
    PlcInput::Facet f;
    f.polygons = std::move(polygons);
    f.holes = std::move(holes);
    f.marker = marker;
    f.line = line;
    in.facets.push_back(std::move(f));
    return in.facets.back();
  }
  void segment(Index a, Index b, int marker = 0, int line = 0) {
    in.segments.push_back({a, b, marker, line});
  }
  // An axis-aligned square [x0,x0+s] x [y0,y0+s] at height z, as a new polygon's ids.
  std::vector<std::uint32_t> square(double x0, double y0, double z, double s) {
    return {point(x0, y0, z), point(x0 + s, y0, z), point(x0 + s, y0 + s, z),
            point(x0, y0 + s, z)};
  }
};

// The unit cube [0,1]^3 (8 points, 6 facets).
inline PlcInput cube_input() {
  InputBuilder b;
  for (int c = 0; c < 8; ++c) b.point(c & 1, (c >> 1) & 1, (c >> 2) & 1, c + 2);
  b.facet({{0, 1, 3, 2}}, {}, 1, 11);
  b.facet({{4, 5, 7, 6}}, {}, 2, 12);
  b.facet({{0, 1, 5, 4}}, {}, 3, 13);
  b.facet({{2, 3, 7, 6}}, {}, 4, 14);
  b.facet({{0, 2, 6, 4}}, {}, 5, 15);
  b.facet({{1, 3, 7, 5}}, {}, 6, 16);
  return b.in;
}

inline Plc::Options no_box() {
  Plc::Options o;
  o.add_box = false;
  return o;
}

// Sum of the areas of a face's triangles, each signed by its orientation about the normal.
inline double face_area(const Plc& plc, Index f) {
  double area = 0;
  for (const auto& t : plc.face_triangles(f)) {
    const Vec3 n = (plc.point(t[1]) - plc.point(t[0])).cross(plc.point(t[2]) - plc.point(t[0]));
    area += 0.5 * n.dot(plc.face(f).normal);
  }
  return area;
}

// Area of a loop about the face normal (positive for counterclockwise).
inline double loop_area(const Plc& plc, Index f, const std::vector<Index>& loop) {
  Vec3 n = Vec3::Zero();
  for (std::size_t i = 0; i < loop.size(); ++i)
    n += plc.point(loop[i]).cross(plc.point(loop[(i + 1) % loop.size()]));
  return 0.5 * n.dot(plc.face(f).normal);
}

inline double deg(double rad) { return rad * 180.0 / std::numbers::pi; }

}  // namespace sharpmesh::test
