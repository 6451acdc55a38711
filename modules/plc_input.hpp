// Raw PLC input as the readers produce it, in TetGen's terms: points, facets made of
// polygons (plus hole points in the facet), standalone segments, volume holes and regions.
// Plc::build turns it into a validated Plc.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace sharpmesh {

struct PlcInput {
  using Point = Eigen::Vector3d;

  struct Facet {
    // Each polygon is a list of vertex ids (0-based): one vertex is an isolated point in
    // the facet, two a segment in the facet, three or more a closed polygon.
    std::vector<std::vector<std::uint32_t>> polygons;
    std::vector<Point> holes;  // hole points lying in the facet's plane
    int marker = 0;
    int line = 0;  // line of the facet header in the source file (0 if none)
  };
  struct Segment {
    std::uint32_t a = 0, b = 0;
    int marker = 0;
    int line = 0;
  };
  struct Region {
    Point point = Point::Zero();
    double attribute = 0;
    double max_volume = -1;  // negative: no constraint
  };

  std::string source;            // file name, for messages
  std::vector<Point> points;
  std::vector<int> point_lines;  // source line of each point (empty or 0: unknown)
  std::vector<Facet> facets;
  std::vector<Segment> segments;  // standalone edges (not part of a facet)
  std::vector<Point> volume_holes;
  std::vector<Region> regions;
};

}  // namespace sharpmesh
