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
  // The file's own id of each point, for messages: point_ids[v] when point_ids is not
  // empty (the surface readers, which weld and drop vertices, fill it), else
  // v + index_base (TetGen: the first node's index, 0 or 1).
  int index_base = 0;
  std::vector<std::int64_t> point_ids;
  std::vector<Facet> facets;
  std::vector<Segment> segments;  // standalone edges (not part of a facet)
  std::vector<Point> volume_holes;
  std::vector<Region> regions;
  // Source lines of the hole and region points, for messages (empty or 0: unknown):
  // facet_hole_lines[f][h] of facet f's hole h (kept apart from Facet, which readers and
  // tests build by aggregate initialisation), then the volume holes and the regions.
  std::vector<std::vector<int>> facet_hole_lines;
  std::vector<int> volume_hole_lines;
  std::vector<int> region_lines;
  // Every file the reader read (the source, and the .node file a .poly with an empty node
  // list takes its points from): the tool never writes over one of them.
  std::vector<std::string> files;
};

}  // namespace sharpmesh
