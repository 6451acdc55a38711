// Readers of surface meshes: OFF, STL (ASCII and binary), Wavefront OBJ and the
// Triangles/Quadrilaterals of Medit .mesh files (see docs/formats.md).
//
// A surface file is first read as a polygon soup (SurfaceMesh), then turned into a
// PlcInput by surface_to_plc: identical vertices are welded, zero-area faces dropped
// (with a warning), and — by default — edge-adjacent exactly coplanar faces merged into
// one facet per planar region. The winding of the input faces does not matter.
#pragma once

#include "sharpmesh/io/read_options.hpp"
#include "sharpmesh/modules/plc_input.hpp"

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace sharpmesh {

enum class SurfaceFormat { off, stl, obj, medit };

// A polygon soup as read from the file, before welding.
struct SurfaceMesh {
  struct Face {
    std::vector<std::uint32_t> vertices;  // 0-based ids into `vertices`, at least 3
    int marker = 0;                       // Medit reference; 0 for the other formats
    int line = 0;                         // source line (0 for binary STL)
  };
  std::string source;
  std::vector<PlcInput::Point> vertices;
  std::vector<int> vertex_lines;  // source line of each vertex (0 for binary STL)
  // The file's id of vertices[0] (OFF 0, OBJ and Medit 1); -1 for STL, whose vertices
  // have no ids. Messages name vertices by these ids (PlcInput::point_ids).
  int index_base = 0;
  std::vector<Face> faces;
};

// What surface_to_plc did, for logs and tests.
struct SurfaceStats {
  std::size_t input_vertices = 0;    // vertex records of the file (STL: 3 per facet)
  std::size_t welded_vertices = 0;   // distinct coordinates among them
  std::size_t input_faces = 0;
  std::size_t degenerate_faces = 0;  // dropped: fewer than 3 distinct vertices, or collinear
  std::size_t facets = 0;            // facets of the PlcInput
  std::size_t merged_faces = 0;      // input faces that went into a facet with others
  std::size_t holes = 0;             // hole loops of merged facets (one hole point each)
  std::size_t unmerged_regions = 0;  // coplanar regions kept face by face (see formats.md)
  std::size_t dropped_vertices = 0;  // welded vertices on no facet (interior or unused)
};

// Parsers: `data` is the file's bytes, `name` the file name for messages. Every
// malformed file is an InputError naming the file and the line (binary STL: the facet).
SurfaceMesh parse_off(std::string_view data, const std::string& name);
SurfaceMesh parse_stl(std::string_view data, const std::string& name);
SurfaceMesh parse_obj(std::string_view data, const std::string& name);
SurfaceMesh parse_medit(std::string_view data, const std::string& name);
SurfaceMesh parse_surface(std::string_view data, const std::string& name, SurfaceFormat format);

// Welds, drops degenerate faces and (options.merge_coplanar) merges coplanar regions.
// Vertices on no output facet are dropped; the rest keep their file order.
PlcInput surface_to_plc(const SurfaceMesh& mesh, const ReadOptions& options,
                        SurfaceStats* stats = nullptr);

// parse_surface + surface_to_plc.
PlcInput parse_surface_input(std::string_view data, const std::string& name,
                             SurfaceFormat format, const ReadOptions& options,
                             SurfaceStats* stats = nullptr);

// Reads a surface file from disk.
PlcInput read_surface(const std::string& path, SurfaceFormat format, const ReadOptions& options,
                      SurfaceStats* stats = nullptr);

}  // namespace sharpmesh
