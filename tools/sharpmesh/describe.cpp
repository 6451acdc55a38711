// Result lines the subcommands print.
#include "tools/sharpmesh/commands.hpp"

#include <cstdio>
#include <iostream>

namespace sharpmesh::cli {
namespace {

std::string degrees(double a) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", a);
  return buf;
}

}  // namespace

std::string describe(const Plc& plc) {
  std::size_t segments = 0, faces = 0;
  for (const PlcSegment& s : plc.segments()) segments += s.box ? 0 : 1;
  for (const PlcFace& f : plc.faces()) faces += f.box ? 0 : 1;
  const PlcAngles& a = plc.angles();
  return std::to_string(plc.num_input_points()) + " vertices, " + std::to_string(segments) +
         " segments, " + std::to_string(faces) +
         " faces; smallest angles (degrees): " + "face-face " + degrees(a.min_face_face) +
         ", segment-face " + degrees(a.min_segment_face) + ", segment-segment " +
         degrees(a.min_segment_segment);
}

void print_result(const Context& context, const std::string& line) {
  if (!context.quiet) std::cout << line << std::endl;
}

}  // namespace sharpmesh::cli
