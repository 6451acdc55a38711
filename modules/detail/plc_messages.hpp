// How Plc validation names features in its InputError messages (implementation detail):
// vertices by the file's own ids (PlcInput::point_ids / index_base: "vertex 5" is the
// fifth node of a 1-based .poly), other features by their 0-based ids as in PlcInput,
// plus the source line where the input knows it.
#pragma once

#include "sharpmesh/modules/plc_input.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <cstdio>
#include <string>

namespace sharpmesh::detail {

inline int point_line(const PlcInput& in, std::size_t v) {
  return v < in.point_lines.size() ? in.point_lines[v] : 0;
}

inline std::string with_line(std::string s, int line) {
  if (line > 0) s += " (line " + std::to_string(line) + ")";
  return s;
}

// The id the file gives point v.
inline std::int64_t file_id(const PlcInput& in, std::size_t v) {
  if (v < in.point_ids.size()) return in.point_ids[v];
  return static_cast<std::int64_t>(v) + in.index_base;
}

inline std::string vertex_name(const PlcInput& in, std::size_t v) {
  if (v >= in.points.size()) return "box vertex " + std::to_string(v);
  return with_line("vertex " + std::to_string(file_id(in, v)), point_line(in, v));
}

inline std::string facet_name(const PlcInput& in, std::size_t f) {
  return with_line("facet " + std::to_string(f), f < in.facets.size() ? in.facets[f].line : 0);
}

inline std::string fmt_double(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.6g", x);
  return buf;
}

inline std::string fmt_point(const Eigen::Vector3d& p) {
  std::string s(1, '(');  // (appending avoids GCC 12's false -Wrestrict on "(" + string)
  s += fmt_double(p.x());
  s += ", ";
  s += fmt_double(p.y());
  s += ", ";
  s += fmt_double(p.z());
  s += ')';
  return s;
}

// "(a, b)" for an edge or segment given by its vertex ids.
inline std::string fmt_pair(std::size_t a, std::size_t b) {
  std::string s(1, '(');
  s += std::to_string(a);
  s += ", ";
  s += std::to_string(b);
  s += ')';
  return s;
}

// "(a, b)" for an edge given by its vertex ids, in the file's ids (file_id).
inline std::string fmt_vertex_pair(const PlcInput& in, std::size_t a, std::size_t b) {
  const auto id = [&](std::size_t v) {
    return v < in.points.size() ? file_id(in, v) : static_cast<std::int64_t>(v);
  };
  std::string s(1, '(');
  s += std::to_string(id(a));
  s += ", ";
  s += std::to_string(id(b));
  s += ')';
  return s;
}

}  // namespace sharpmesh::detail
