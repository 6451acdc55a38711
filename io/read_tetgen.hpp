// Readers of TetGen's PLC files: .poly, .smesh and .node (see docs/formats.md).
//
// Both 0- and 1-based files are read (the first node index decides, as in TetGen); node
// attributes and boundary markers are parsed and dropped, facet markers kept. A node list
// of "0 ..." takes the points from the .node file with the same basename. Every
// malformed file is an InputError naming the file and the line.
#pragma once

#include "sharpmesh/modules/plc_input.hpp"

#include <functional>
#include <string>
#include <string_view>

namespace sharpmesh {

enum class TetgenFormat {
  poly,   // nodes, facets of polygons with facet holes, volume holes, regions
  smesh,  // nodes, facets of one polygon each, volume holes, regions
  node,   // nodes only (a PLC of isolated points)
};

// Returns the contents of a companion file (the .node beside a .poly whose node list is
// empty), throwing InputError when it cannot be read.
using CompanionReader = std::function<std::string(const std::string& path)>;

// Parses TetGen text. `name` is the file name used in messages, stored as
// PlcInput::source, and the base for the companion .node path. An empty
// `read_companion` reads the companion from disk.
PlcInput parse_tetgen(std::string_view text, const std::string& name, TetgenFormat format,
                      const CompanionReader& read_companion = {});

// Reads a TetGen file from disk.
PlcInput read_tetgen(const std::string& path, TetgenFormat format);
inline PlcInput read_poly(const std::string& path) {
  return read_tetgen(path, TetgenFormat::poly);
}
inline PlcInput read_smesh(const std::string& path) {
  return read_tetgen(path, TetgenFormat::smesh);
}
inline PlcInput read_node(const std::string& path) {
  return read_tetgen(path, TetgenFormat::node);
}

}  // namespace sharpmesh
