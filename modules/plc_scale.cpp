#include "sharpmesh/modules/detail/plc_scale.hpp"

#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/detail/plc_messages.hpp"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <string>

namespace sharpmesh {

Vec3 Plc::to_input(const Vec3& p) const {
  if (scale_exponent_ == 0) return p;
  return {std::ldexp(p.x(), -scale_exponent_), std::ldexp(p.y(), -scale_exponent_),
          std::ldexp(p.z(), -scale_exponent_)};
}

double Plc::to_input(double length) const { return std::ldexp(length, -scale_exponent_); }

namespace detail {
namespace {

Vec3 scaled(const Vec3& p, int k) {
  return {std::ldexp(p.x(), k), std::ldexp(p.y(), k), std::ldexp(p.z(), k)};
}

// ilogb(hi - lo) without overflowing when hi - lo is beyond the double range.
int extent_exponent(double lo, double hi) {
  const double d = hi - lo;
  if (std::isfinite(d)) return d > 0 ? std::ilogb(d) : std::numeric_limits<int>::min();
  return std::ilogb(std::ldexp(hi, -2) - std::ldexp(lo, -2)) + 2;
}

}  // namespace

int normalising_exponent(const PlcInput& in) {
  if (in.points.empty()) return 0;
  Vec3 lo = in.points[0], hi = in.points[0];
  double largest = 0;
  for (const Vec3& p : in.points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
    largest = std::max(largest, p.cwiseAbs().maxCoeff());
  }
  int e = std::numeric_limits<int>::min();
  for (int i = 0; i < 3; ++i) e = std::max(e, extent_exponent(lo[i], hi[i]));
  if (e == std::numeric_limits<int>::min()) {  // all points coincide
    if (!(largest > 0)) return 0;
    e = std::ilogb(largest);
  }
  if (e >= -Plc::kScaleWindow && e < Plc::kScaleWindow) return 0;
  return -e;
}

PlcInput scaled_input(const PlcInput& in, int k) {
  PlcInput out = in;
  if (k == 0) return out;
  for (Vec3& p : out.points) p = scaled(p, k);
  for (PlcInput::Facet& f : out.facets)
    for (Vec3& h : f.holes) h = scaled(h, k);
  for (Vec3& h : out.volume_holes) h = scaled(h, k);
  for (PlcInput::Region& r : out.regions) {
    r.point = scaled(r.point, k);
    if (r.max_volume > 0) r.max_volume = std::ldexp(r.max_volume, 3 * k);
  }
  return out;
}

void check_scaling(const PlcInput& in, int k) {
  if (k >= 0) return;
  // |x| 2^k < DBL_MIN  <=>  |x| < 2^(-1022 - k), decided on the unscaled value (exact).
  const double smallest = std::ldexp(DBL_MIN, -k);
  for (std::size_t v = 0; v < in.points.size(); ++v)
    for (int i = 0; i < 3; ++i) {
      const double x = in.points[v][i];
      if (x != 0 && std::abs(x) < smallest)
        throw InputError(in.source, point_line(in, v),
                         vertex_name(in, v) + " " + fmt_point(in.points[v]) + ": its " +
                             std::string(1, "xyz"[i]) + " coordinate " + fmt_double(x) +
                             " is not 0 but smaller than " + fmt_double(smallest) +
                             ", which would underflow once the input is scaled by 2^" +
                             std::to_string(k) + " to a size in [1, 2)");
    }
}

double ulp(double x) {
  x = std::abs(x);
  if (!(x >= DBL_MIN)) return std::numeric_limits<double>::denorm_min();
  return std::ldexp(1.0, std::ilogb(x) - (DBL_MANT_DIG - 1));
}

}  // namespace detail

std::int64_t Plc::file_id(Index v) const {
  if (v < point_ids_.size()) return point_ids_[v];
  return static_cast<std::int64_t>(v) + index_base_;
}

int Plc::point_line(Index v) const { return v < point_lines_.size() ? point_lines_[v] : 0; }

namespace {

std::string vertex_name(const Plc& plc, Index v) {
  if (plc.is_box_vertex(v)) return "box vertex " + std::to_string(v);
  return detail::with_line("vertex " + std::to_string(plc.file_id(v)), plc.point_line(v));
}

}  // namespace

void check_meshable(const Plc& plc) {
  using detail::fmt_double;
  using detail::fmt_point;
  const int k = plc.scale_exponent();
  const auto fail = [&](int line, const std::string& what) {
    throw InputError(plc.source(), line, what);
  };
  // Coordinates: the exact arithmetic's products must not underflow.
  const double smallest = std::ldexp(1.0, detail::kMinCoordinateExponent);
  for (Index v = 0; v < plc.num_input_points(); ++v)
    for (int i = 0; i < 3; ++i) {
      const double x = plc.point(v)[i];
      if (x == 0 || std::abs(x) >= smallest) continue;
      fail(plc.point_line(v),
           vertex_name(plc, v) + " " + fmt_point(plc.to_input(plc.point(v))) + ": its " +
               std::string(1, "xyz"[i]) + " coordinate " + fmt_double(plc.to_input(x)) +
               " is not 0 but smaller than " + fmt_double(plc.to_input(smallest)) +
               (k == 0 ? std::string(" (2^-150)")
                       : " (2^-150 once the input is scaled by 2^" + std::to_string(k) +
                             " to a size in [1, 2))") +
               ": too small beside the input's size for the exact arithmetic, whose "
               "products of such numbers would underflow");
    }
  // Segments: their splits must round to distinct points.
  for (Index s = 0; s < plc.num_segments(); ++s) {
    const PlcSegment& seg = plc.segment(s);
    if (seg.box) continue;
    const Vec3& a = plc.point(seg.a);
    const Vec3& b = plc.point(seg.b);
    const double unit = detail::ulp(std::max(a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()));
    const double length = (b - a).norm();
    if (!(length < detail::kMinSeparationUlps * unit)) continue;
    fail(seg.line,
         "segment " + std::to_string(s) + " from " + vertex_name(plc, seg.a) + " to " +
             vertex_name(plc, seg.b) + " is " + fmt_double(plc.to_input(length)) + " long, " +
             fmt_double(length / unit) + " units in the last place of its coordinates: " +
             "closer than double precision can separate (the mesher splits a segment into " +
             "parts that must round to distinct points; at least " +
             fmt_double(detail::kMinSeparationUlps) + " units, " +
             fmt_double(plc.to_input(detail::kMinSeparationUlps * unit)) + ", are needed)");
  }
  // The box is a feature too: its gap to the input must be resolvable like a segment.
  if (plc.num_points() == plc.num_input_points()) return;  // no box
  for (int i = 0; i < 3; ++i) {
    for (const auto& [box, inner] : {std::pair{plc.box_lo()[i], plc.input_lo()[i]},
                                     std::pair{plc.box_hi()[i], plc.input_hi()[i]}}) {
      const double unit = detail::ulp(std::max(std::abs(box), std::abs(inner)));
      const double gap = std::abs(inner - box);
      if (gap >= detail::kMinSeparationUlps * unit) continue;
      fail(0, "the enclosing box would be " + fmt_double(plc.to_input(gap)) +
                  " from the input along " + std::string(1, "xyz"[i]) + ", " +
                  fmt_double(gap / unit) +
                  " units in the last place of its coordinates: closer than double precision "
                  "can separate (at least " + fmt_double(detail::kMinSeparationUlps) +
                  " are needed; use a larger box margin, --box-margin)");
    }
  }
}

}  // namespace sharpmesh
