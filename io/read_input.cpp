#include "sharpmesh/io/read_input.hpp"

#include "sharpmesh/io/read_surface.hpp"
#include "sharpmesh/io/read_tetgen.hpp"
#include "sharpmesh/io/detail/text_scanner.hpp"
#include "sharpmesh/modules/errors.hpp"

#include <cctype>
#include <filesystem>

namespace sharpmesh {

InputFormat input_format(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".poly") return InputFormat::poly;
  if (ext == ".smesh") return InputFormat::smesh;
  if (ext == ".node") return InputFormat::node;
  if (ext == ".off") return InputFormat::off;
  if (ext == ".stl") return InputFormat::stl;
  if (ext == ".obj") return InputFormat::obj;
  if (ext == ".mesh") return InputFormat::medit;
  throw InputError(path, 0,
                   "unknown input format '" + ext +
                       "' (expected .poly, .smesh, .node, .off, .stl, .obj or .mesh)");
}

PlcInput parse_input(std::string_view data, const std::string& name, const ReadOptions& options) {
  switch (input_format(name)) {
    case InputFormat::poly: return parse_tetgen(data, name, TetgenFormat::poly);
    case InputFormat::smesh: return parse_tetgen(data, name, TetgenFormat::smesh);
    case InputFormat::node: return parse_tetgen(data, name, TetgenFormat::node);
    case InputFormat::off: return parse_surface_input(data, name, SurfaceFormat::off, options);
    case InputFormat::stl: return parse_surface_input(data, name, SurfaceFormat::stl, options);
    case InputFormat::obj: return parse_surface_input(data, name, SurfaceFormat::obj, options);
    case InputFormat::medit: return parse_surface_input(data, name, SurfaceFormat::medit, options);
  }
  throw InputError(name, 0, "unknown input format");
}

PlcInput read_input(const std::string& path, const ReadOptions& options) {
  // Streamed (io/detail/text_scanner.hpp): the file is never held in memory whole.
  switch (input_format(path)) {  // an unknown extension fails before the file is opened
    case InputFormat::poly: return read_tetgen(path, TetgenFormat::poly);
    case InputFormat::smesh: return read_tetgen(path, TetgenFormat::smesh);
    case InputFormat::node: return read_tetgen(path, TetgenFormat::node);
    case InputFormat::off: return read_surface(path, SurfaceFormat::off, options);
    case InputFormat::stl: return read_surface(path, SurfaceFormat::stl, options);
    case InputFormat::obj: return read_surface(path, SurfaceFormat::obj, options);
    case InputFormat::medit: return read_surface(path, SurfaceFormat::medit, options);
  }
  throw InputError(path, 0, "unknown input format");
}

}  // namespace sharpmesh
