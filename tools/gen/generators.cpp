#include "tools/gen/generators.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <sstream>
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

// A facet with outer polygon `polygon`, then `extra` polygons (a hole loop, or two
// vertices: a segment inside the facet) and hole points.
void add_facet(PlcInput& input, std::vector<std::uint32_t> polygon,
               std::vector<std::vector<std::uint32_t>> extra = {}, std::vector<Point> holes = {}) {
  PlcInput::Facet facet;
  facet.polygons.push_back(std::move(polygon));
  for (auto& p : extra) facet.polygons.push_back(std::move(p));
  facet.holes = std::move(holes);
  facet.marker = static_cast<int>(input.facets.size()) + 1;
  input.facets.push_back(std::move(facet));
}

// Degrees to radians as degrees * (pi / 180), the factor rounded first (degrees * pi / 180
// differs in the last bit for some angles): so the generated inputs keep the bits of the
// inputs the tests' mesh results were first recorded on.
double radians(double degrees) { return degrees * (std::numbers::pi / 180); }

std::string format_number(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

// The axis-aligned box [lo, hi]: its 8 corners (corner i has x = hi.x if bit 2 of i is
// set, y = hi.y if bit 1, z = hi.z if bit 0) and its 6 faces, in the order z = lo.z,
// z = hi.z, y = lo.y, y = hi.y, x = lo.x, x = hi.x. Returns the index of its first facet.
std::size_t append_box(PlcInput& input, const Point& lo, const Point& hi) {
  const std::uint32_t b = as_id(input.points.size());
  for (int i = 0; i < 8; ++i) {
    input.points.emplace_back((i & 4) != 0 ? hi.x() : lo.x(), (i & 2) != 0 ? hi.y() : lo.y(),
                              (i & 1) != 0 ? hi.z() : lo.z());
  }
  const std::size_t first = input.facets.size();
  add_facet(input, {b + 0, b + 4, b + 6, b + 2});
  add_facet(input, {b + 1, b + 5, b + 7, b + 3});
  add_facet(input, {b + 0, b + 4, b + 5, b + 1});
  add_facet(input, {b + 2, b + 6, b + 7, b + 3});
  add_facet(input, {b + 0, b + 2, b + 3, b + 1});
  add_facet(input, {b + 4, b + 6, b + 7, b + 5});
  return first;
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

// ---- Controls and hard sharp cases -------------------------------------------------

PlcInput cube() {
  PlcInput input;
  input.source = "gen:cube";
  append_box(input, Point(0, 0, 0), Point(1, 1, 1));
  return input;
}

PlcInput nested_cubes() {
  PlcInput input;
  input.source = "gen:nested_cubes";
  append_box(input, Point(0, 0, 0), Point(2, 2, 2));
  append_box(input, Point(0.5, 0.5, 0.5), Point(1.5, 1.5, 1.5));
  return input;
}

PlcInput tjunction() {
  PlcInput input;
  input.source = "gen:tjunction";
  // The hanging rectangle first: its top edge 0-1 lies in the cube's top face.
  input.points = {{0.5, 0.25, 1}, {0.5, 0.75, 1}, {0.5, 0.75, 0.3}, {0.5, 0.25, 0.3}};
  const std::size_t box = append_box(input, Point(0, 0, 0), Point(1, 1, 1));
  input.facets[box + 1].polygons.push_back({0, 1});  // the top face holds the T's edge
  add_facet(input, {0, 1, 2, 3});
  return input;
}

PlcInput needle(double angle_degrees) {
  if (!(angle_degrees > 0 && angle_degrees < 180)) {
    throw std::invalid_argument("needle: the angle must be in (0, 180) degrees, got " +
                                format_number(angle_degrees));
  }
  const double a = radians(angle_degrees);
  PlcInput input;
  input.source = "gen:needle(angle=" + format_number(angle_degrees) + ")";
  input.points = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, std::cos(a), std::sin(a)}};
  add_facet(input, {0, 1, 2});
  add_facet(input, {0, 1, 3});
  add_facet(input, {0, 2, 3});
  add_facet(input, {1, 2, 3});
  return input;
}

PlcInput fan(int count, double angle_degrees) {
  if (count < 1) {
    throw std::invalid_argument("fan: count must be at least 1, got " + std::to_string(count));
  }
  // Triangle k's half-plane is at azimuth k*angle: the count half-planes are distinct and
  // adjacent ones `angle` apart only if they fit in one turn.
  if (!(angle_degrees > 0 && angle_degrees * count <= 360)) {
    throw std::invalid_argument("fan: the angle must be in (0, 360/count] = (0, " +
                                format_number(360.0 / count) + "] degrees, got " +
                                format_number(angle_degrees));
  }
  constexpr double kPolarP = 60, kPolarQ = 90;  // polar angles of p_k and q_k, degrees
  PlcInput input;
  input.source =
      "gen:fan(count=" + std::to_string(count) + ",angle=" + format_number(angle_degrees) + ")";
  input.points.emplace_back(0, 0, 0);
  for (int k = 0; k < count; ++k) {
    const double phi = radians(k * angle_degrees);
    for (double polar : {kPolarP, kPolarQ}) {
      const double theta = radians(polar);
      input.points.emplace_back(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi),
                                std::cos(theta));
    }
    const std::uint32_t p = as_id(1 + 2 * static_cast<std::size_t>(k));
    add_facet(input, {0, p, p + 1});
  }
  return input;
}

PlcInput comb(int plates, double gap) {
  if (plates < 1) {
    throw std::invalid_argument("comb: plates must be at least 1, got " + std::to_string(plates));
  }
  // The plates' bottom edges must lie strictly inside the unit base.
  if (!(gap > 0 && (plates - 1) * gap < 1)) {
    throw std::invalid_argument("comb: the gap must be in (0, 1/(plates-1)), got " +
                                format_number(gap) + " for " + std::to_string(plates) + " plates");
  }
  PlcInput input;
  input.source = "gen:comb(plates=" + std::to_string(plates) + ",gap=" + format_number(gap) + ")";
  input.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  std::vector<std::vector<std::uint32_t>> bottom_edges;
  for (int k = 0; k < plates; ++k) {
    const double x = 0.5 + (k - (plates - 1) / 2.0) * gap;
    const std::uint32_t p = as_id(input.points.size());
    input.points.emplace_back(x, 0.25, 0);
    input.points.emplace_back(x, 0.75, 0);
    input.points.emplace_back(x, 0.75, 0.4);
    input.points.emplace_back(x, 0.25, 0.4);
    add_facet(input, {p, p + 1, p + 2, p + 3});
    bottom_edges.push_back({p, p + 1});
  }
  add_facet(input, {0, 1, 2, 3}, std::move(bottom_edges));
  return input;
}

PlcInput cube_slit(double angle_degrees) {
  // The slit's far edge is at x = 0.3 + 0.5 cos(angle): inside the cube (x > 0) below
  // acos(-0.6) = 126.87 degrees.
  const double a = radians(angle_degrees);
  if (!(angle_degrees > 0 && angle_degrees < 180 && 0.3 + 0.5 * std::cos(a) > 0)) {
    throw std::invalid_argument("cube_slit: the angle must be in (0, " +
                                format_number(std::acos(-0.6) * 180 / std::numbers::pi) +
                                ") degrees (the slit must stay inside the cube), got " +
                                format_number(angle_degrees));
  }
  PlcInput input;
  input.source = "gen:cube_slit(angle=" + format_number(angle_degrees) + ")";
  const double x = 0.3 + 0.5 * std::cos(a), z = 0.5 * std::sin(a);
  // The slit first: its hinge 0-1 lies in the cube's bottom face.
  input.points = {{0.3, 0.2, 0}, {0.3, 0.8, 0}, {x, 0.8, z}, {x, 0.2, z}};
  const std::size_t box = append_box(input, Point(0, 0, 0), Point(1, 1, 1));
  input.facets[box].polygons.push_back({0, 1});  // the bottom face holds the hinge
  add_facet(input, {0, 1, 2, 3});
  return input;
}

PlcInput cone(int sides) {
  if (sides < 3) {
    throw std::invalid_argument("cone: sides must be at least 3, got " + std::to_string(sides));
  }
  PlcInput input;
  input.source = "gen:cone(sides=" + std::to_string(sides) + ")";
  input.points.emplace_back(0, 0, 1);  // the apex
  std::vector<std::uint32_t> base;
  for (int k = 0; k < sides; ++k) {
    const double a = 2 * std::numbers::pi * k / sides;
    input.points.emplace_back(0.5 * std::cos(a), 0.5 * std::sin(a), 0);
    base.push_back(as_id(1 + static_cast<std::size_t>(k)));
  }
  add_facet(input, base);
  for (int k = 0; k < sides; ++k) {
    add_facet(input, {base[static_cast<std::size_t>(k)],
                      base[static_cast<std::size_t>((k + 1) % sides)], 0});
  }
  return input;
}

PlcInput coplanar_squares(double gap) {
  if (!(gap > 0 && std::isfinite(gap))) {
    throw std::invalid_argument("coplanar_squares: the gap must be positive, got " +
                                format_number(gap));
  }
  PlcInput input;
  input.source = "gen:coplanar_squares(gap=" + format_number(gap) + ")";
  input.points = {{0, 0, 0},         {1, 0, 0},         {1, 1, 0},         {0, 1, 0},
                  {0.25, 0.25, gap}, {1.25, 0.25, gap}, {1.25, 1.25, gap}, {0.25, 1.25, gap}};
  add_facet(input, {0, 1, 2, 3});
  add_facet(input, {4, 5, 6, 7});
  return input;
}

PlcInput lshape_hole() {
  PlcInput input;
  input.source = "gen:lshape_hole";
  input.points = {{0, 0, 0}, {2, 0, 0},       {2, 1, 0},       {1, 1, 0},       {1, 2, 0},
                  {0, 2, 0}, {0.25, 0.25, 0}, {0.75, 0.25, 0}, {0.75, 0.75, 0}, {0.25, 0.75, 0}};
  add_facet(input, {0, 1, 2, 3, 4, 5}, {{6, 7, 8, 9}}, {Point(0.5, 0.5, 0)});
  return input;
}

PlcInput leaning_segments(double angle_degrees) {
  PlcInput input;
  input.source = "gen:leaning_segments";
  const double a = radians(angle_degrees);
  const double len = 0.4, c = len * std::cos(a), h = len * std::sin(a);
  const double d = c / std::sqrt(2.0);
  input.points = {{0, 0, 0},     {0.5, 0, 0},        {1, 0, 0},         {1, 1, 0},
                  {0, 1, 0},     {0.5, 0.6, 0},      {d, d, h},         {0.5, c, h},
                  {0.5 + c, 0.6, h}};
  add_facet(input, {0, 1, 2, 3, 4}, {{5}});
  input.segments = {{0, 6, 0, 0}, {1, 7, 0, 0}, {5, 8, 0, 0}};
  return input;
}

// ---- By name ------------------------------------------------------------------------

namespace {

struct Example {
  std::string_view name;
  PlcInput (*make)();
};

// The named inputs with their parameters, in the order of example_names().
constexpr Example kExamples[] = {
    {"pyramid", [] { return pyramid(); }},
    {"cube", [] { return cube(); }},
    {"nested_cubes", [] { return nested_cubes(); }},
    {"tjunction", [] { return tjunction(); }},
    {"needle", [] { return needle(1); }},
    {"fan", [] { return fan(10, 3); }},
    {"comb", [] { return comb(8, 0.01); }},
    {"cube_slit2deg", [] { return cube_slit(2); }},
    {"cone", [] { return cone(64); }},
    {"coplanar_squares_1e-2", [] { return coplanar_squares(1e-2); }},
    {"coplanar_squares_1e-3", [] { return coplanar_squares(1e-3); }},
    {"lshape_hole", [] { return lshape_hole(); }},
    {"wheel12", [] { return wheel({.spokes = 12, .base = true}); }},
    {"wheel20", [] { return wheel({.spokes = 20, .base = true}); }},
    {"wheel20_nobase", [] { return wheel({.spokes = 20, .base = false}); }},
    {"multiwheel", [] { return multiwheel(); }},
    {"multiwheel_base", [] { return multiwheel({.bases = true}); }},
};

}  // namespace

std::vector<std::string> example_names() {
  std::vector<std::string> names;
  for (const Example& e : kExamples) names.emplace_back(e.name);
  return names;
}

PlcInput example(std::string_view name) {
  for (const Example& e : kExamples) {
    if (e.name != name) continue;
    PlcInput input = e.make();
    input.source = "gen:" + std::string(name);
    return input;
  }
  std::string known;
  for (const Example& e : kExamples) known += (known.empty() ? "" : ", ") + std::string(e.name);
  throw std::invalid_argument("unknown example '" + std::string(name) + "' (known: " + known + ")");
}

}  // namespace sharpmesh::gen
