// Result lines the subcommands print, and the validators of their numeric options.
#include "tools/sharpmesh/commands.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <system_error>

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

CLI::Validator finite_number(double lo, double hi, bool lo_open, const std::string& what) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double x = 0;
        const char* end = text.data() + text.size();
        const auto [ptr, ec] = std::from_chars(text.data(), end, x);
        const bool ok = !text.empty() && ec == std::errc() && ptr == end && std::isfinite(x) &&
                        (lo_open ? x > lo : x >= lo) && x <= hi;
        return ok ? std::string() : "expected " + what + ", found '" + text + "'";
      },
      what);
}

CLI::Validator whole_number(std::uint64_t hi, const std::string& what) {
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        std::uint64_t x = 0;
        const char* end = text.data() + text.size();
        const bool digits = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
          return std::isdigit(static_cast<unsigned char>(c)) != 0;
        });
        const auto [ptr, ec] = std::from_chars(text.data(), end, x);
        const bool ok = digits && ec == std::errc() && ptr == end && x <= hi;
        return ok ? std::string() : "expected " + what + ", found '" + text + "'";
      },
      what);
}

void print_result(const Context& context, const std::string& line) {
  if (!context.quiet) std::cout << line << std::endl;
}

}  // namespace sharpmesh::cli
