// Small statistics helpers for the benchmark reports.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace sharpmesh::bench {

// An unknown figure; printed as null.
inline constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();

// The median (mean of the two middle values for an even count); NaN if empty.
inline double median(std::vector<double> v) {
  if (v.empty()) return kUnknown;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double hi = v[mid];
  if (v.size() % 2 == 1) return hi;
  const double lo = *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid));
  return 0.5 * (lo + hi);
}

// a / b, NaN (printed as null) when either is missing or b is not positive.
inline double ratio(double a, double b) {
  if (!(b > 0) || !std::isfinite(a)) return kUnknown;
  return a / b;
}

}  // namespace sharpmesh::bench
