// Header-only. Formatting numbers for the markdown tables the benchmarks print after their
// JSON lines (mesh_command.cpp, size_command.cpp).
#pragma once

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

namespace sharpmesh::bench {

// v as operator<< prints it (6 significant digits): "2", "0.5"; for kappas in file names,
// command lines and tables.
inline std::string short_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// v with `precision` decimals, "-" when unknown (not finite).
inline std::string cell(double v, int precision) {
  if (!std::isfinite(v)) return "-";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", precision, v);
  return buf;
}

}  // namespace sharpmesh::bench
