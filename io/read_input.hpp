// Reading any supported input file into a PlcInput, by file extension:
// .poly .smesh .node (TetGen), .off .stl .obj .mesh (surfaces; see io/read_surface.hpp).
#pragma once

#include "sharpmesh/io/read_options.hpp"
#include "sharpmesh/modules/plc_input.hpp"

#include <string>
#include <string_view>

namespace sharpmesh {

enum class InputFormat { poly, smesh, node, off, stl, obj, medit };

// The format named by the extension of `path` (case-insensitive); InputError(path, 0,
// ...) for an unknown extension.
InputFormat input_format(const std::string& path);

// Reads `path` in the format of its extension. InputError for a missing, unreadable or
// malformed file.
PlcInput read_input(const std::string& path, const ReadOptions& options);
inline PlcInput read_input(const std::string& path) { return read_input(path, ReadOptions{}); }

// Parses `data` as the contents of a file named `name` (the extension decides the format;
// a .poly/.smesh with an empty node list reads the .node beside `name` from disk).
PlcInput parse_input(std::string_view data, const std::string& name, const ReadOptions& options);

}  // namespace sharpmesh
