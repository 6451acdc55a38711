#include "tools/gen/generators.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

namespace sharpmesh::gen {
namespace {

using Point = PlcInput::Point;

// Portable random numbers: std::mt19937_64's output sequence is fixed by the standard,
// the distributions' are not, so the mapping to doubles and integers is ours.
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}

  // Uniform in [0, 1), 53 random bits.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  // Uniform in [lo, hi] (inclusive), unbiased by rejection.
  int uniform_int(int lo, int hi) {
    const std::uint64_t n = static_cast<std::uint64_t>(hi - lo) + 1;
    const std::uint64_t threshold = (0 - n) % n;  // 2^64 mod n
    std::uint64_t x = engine_();
    while (x < threshold) x = engine_();
    return lo + static_cast<int>(x % n);
  }

  // Uniformly distributed unit vector (Archimedes: z uniform in [-1, 1]).
  Point unit_vector() {
    const double z = uniform(-1.0, 1.0);
    const double phi = uniform(0.0, 2 * std::numbers::pi);
    const double r = std::sqrt(std::max(0.0, 1 - z * z));
    return {r * std::cos(phi), r * std::sin(phi), z};
  }

 private:
  std::mt19937_64 engine_;
};

// A wheel's placement: hub from `origin` to origin + height * axis; spoke j points along
// cos(a_j) e1 + sin(a_j) e2 with a_j = angle0 + 2 pi j / spokes; (e1, e2, axis) orthonormal.
struct WheelShape {
  Point origin = Point::Zero();
  Point axis = Point::UnitZ(), e1 = Point::UnitX(), e2 = Point::UnitY();
  int spokes = 20;
  double radius = 1;
  double height = 1;
  double angle0 = 0;
  bool base = true;
  double base_gap = 0.01;  // distance of the base plane below the hub start
  double base_side = 2.5;  // side of the square base, centred on the axis
};

std::uint32_t as_id(std::size_t i) { return static_cast<std::uint32_t>(i); }

void add_facet(PlcInput& input, std::vector<std::uint32_t> polygon) {
  PlcInput::Facet facet;
  facet.polygons.push_back(std::move(polygon));
  facet.marker = static_cast<int>(input.facets.size()) + 1;
  input.facets.push_back(std::move(facet));
}

// The wheel's vertices, in the documented order (hub start, hub end, spokes, base).
std::vector<Point> wheel_points(const WheelShape& w) {
  std::vector<Point> pts;
  pts.reserve(2 + 2 * static_cast<std::size_t>(w.spokes) + 4);
  const Point hub_end = w.origin + w.height * w.axis;
  pts.push_back(w.origin);
  pts.push_back(hub_end);
  for (int j = 0; j < w.spokes; ++j) {
    const double a = w.angle0 + 2 * std::numbers::pi * j / w.spokes;
    const Point d = std::cos(a) * w.e1 + std::sin(a) * w.e2;
    pts.push_back(w.origin + w.radius * d);
    pts.push_back(hub_end + w.radius * d);
  }
  if (w.base) {
    const double h = w.base_side / 2;
    const Point c = w.origin - w.base_gap * w.axis;
    pts.push_back(c - h * w.e1 - h * w.e2);
    pts.push_back(c + h * w.e1 - h * w.e2);
    pts.push_back(c + h * w.e1 + h * w.e2);
    pts.push_back(c - h * w.e1 + h * w.e2);
  }
  return pts;
}

void append_wheel(PlcInput& input, const WheelShape& w) {
  const std::size_t first = input.points.size();
  for (const Point& p : wheel_points(w)) input.points.push_back(p);
  const std::uint32_t hub_start = as_id(first), hub_end = as_id(first + 1);
  for (int j = 0; j < w.spokes; ++j) {
    const std::uint32_t low = as_id(first + 2 + 2 * static_cast<std::size_t>(j));
    add_facet(input, {hub_start, low, low + 1, hub_end});
  }
  if (w.base) {
    const std::uint32_t b = as_id(first + 2 + 2 * static_cast<std::size_t>(w.spokes));
    add_facet(input, {b, b + 1, b + 2, b + 3});
  }
}

// Completes a unit axis to a right-handed orthonormal frame (e1, e2, axis).
std::pair<Point, Point> frame_of(const Point& axis) {
  const Point helper = std::abs(axis.x()) < 0.6 ? Point::UnitX() : Point::UnitY();
  const Point e1 = axis.cross(helper).normalized();
  return {e1, axis.cross(e1)};
}

}  // namespace

PlcInput pyramid() {
  PlcInput input;
  input.source = "gen:pyramid";
  input.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 1}};
  add_facet(input, {0, 1, 2, 3});
  add_facet(input, {0, 1, 4});
  add_facet(input, {1, 2, 4});
  add_facet(input, {2, 3, 4});
  add_facet(input, {3, 0, 4});
  return input;
}

PlcInput wheel(const WheelOptions& options) {
  if (options.spokes < 1) {
    throw std::invalid_argument("wheel: spokes must be at least 1, got " +
                                std::to_string(options.spokes));
  }
  PlcInput input;
  input.source = "gen:wheel" + std::to_string(options.spokes) + (options.base ? "" : "_nobase");
  WheelShape w;
  w.spokes = options.spokes;
  w.base = options.base;
  append_wheel(input, w);
  return input;
}

std::vector<int> multiwheel_spoke_counts(std::uint64_t seed) {
  constexpr int lo = kMultiwheelMinSpokes, hi = kMultiwheelMaxSpokes;
  Random rng(seed);
  // Two pinned wheels make both extremes present; the others start from a distribution
  // skewed towards few spokes (3 + floor(14 u^2)), then are nudged one spoke at a time,
  // at random, until the total is exact.
  std::vector<int> counts(kMultiwheelWheels);
  counts[0] = hi;
  counts[1] = lo;
  int sum = hi + lo;
  for (int i = 2; i < kMultiwheelWheels; ++i) {
    const double u = rng.uniform();
    counts[i] = std::min(hi, lo + static_cast<int>((hi - lo + 1) * u * u));
    sum += counts[i];
  }
  while (sum != kMultiwheelSpokes) {
    int& k = counts[rng.uniform_int(2, kMultiwheelWheels - 1)];
    if (sum > kMultiwheelSpokes && k > lo) {
      --k;
      --sum;
    } else if (sum < kMultiwheelSpokes && k < hi) {
      ++k;
      ++sum;
    }
  }
  for (int i = kMultiwheelWheels - 1; i > 0; --i) {  // Fisher-Yates
    std::swap(counts[i], counts[rng.uniform_int(0, i)]);
  }
  return counts;
}

PlcInput multiwheel(const MultiwheelOptions& options) {
  // Wheel sizes, the cube they are placed in, and the gap kept between the bounding
  // spheres of any two wheels (a fraction of the smallest spoke radius).
  constexpr double kMinRadius = 0.5, kMaxRadius = 0.9;
  constexpr double kMinHeight = 0.5, kMaxHeight = 1.1;  // times the radius
  constexpr double kCube = 12;
  constexpr double kClearance = 0.05;
  constexpr double kMaxDensity = 0.15;  // of the bounding spheres in the cube
  constexpr int kMaxAttempts = 1'000'000;

  const std::vector<int> counts = multiwheel_spoke_counts(options.seed);
  // Independent stream for the shapes, so the counts alone can be reproduced.
  Random rng(options.seed ^ 0x9e3779b97f4a7c15ULL);

  // Draw every wheel's shape about the origin (hub midpoint at 0) and its bounding sphere.
  struct Placed {
    WheelShape shape;
    double sphere = 0;  // radius of the bounding sphere about the hub midpoint
    Point centre = Point::Zero();
  };
  std::vector<Placed> wheels(counts.size());
  double volume = 0;
  for (std::size_t i = 0; i < counts.size(); ++i) {
    WheelShape& w = wheels[i].shape;
    w.spokes = counts[i];
    w.radius = rng.uniform(kMinRadius, kMaxRadius);
    w.height = w.radius * rng.uniform(kMinHeight, kMaxHeight);
    w.axis = rng.unit_vector();
    std::tie(w.e1, w.e2) = frame_of(w.axis);
    w.angle0 = rng.uniform(0.0, 2 * std::numbers::pi);
    w.base = options.bases;
    w.base_gap = 0.01 * w.radius;
    w.base_side = 2.5 * w.radius;
    w.origin = -0.5 * w.height * w.axis;
    double r = 0;
    for (const Point& p : wheel_points(w)) r = std::max(r, p.norm());
    wheels[i].sphere = r;
    const double reach = r + kClearance / 2;
    volume += 4.0 / 3.0 * std::numbers::pi * reach * reach * reach;
  }
  const double cube = std::max(kCube, std::cbrt(volume / kMaxDensity));

  // Random sequential placement: a wheel's centre is drawn until its bounding sphere
  // lies in the cube and keeps the clearance from every wheel placed before it.
  for (std::size_t i = 0; i < wheels.size(); ++i) {
    const double r = wheels[i].sphere;
    bool placed = false;
    for (int attempt = 0; attempt < kMaxAttempts && !placed; ++attempt) {
      const Point c(rng.uniform(r, cube - r), rng.uniform(r, cube - r), rng.uniform(r, cube - r));
      placed = std::all_of(
          wheels.begin(), wheels.begin() + static_cast<std::ptrdiff_t>(i),
          [&](const Placed& o) { return (c - o.centre).norm() >= r + o.sphere + kClearance; });
      if (placed) wheels[i].centre = c;
    }
    if (!placed) {
      throw std::runtime_error("multiwheel: could not place wheel " + std::to_string(i) +
                               " without overlap (seed " + std::to_string(options.seed) + ")");
    }
  }

  PlcInput input;
  input.source = "gen:multiwheel" + std::string(options.bases ? "_base" : "") +
                 "(seed=" + std::to_string(options.seed) + ")";
  for (Placed& p : wheels) {
    p.shape.origin += p.centre;
    append_wheel(input, p.shape);
  }
  return input;
}

}  // namespace sharpmesh::gen
