#include "tools/bench/point_sets.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "sharpmesh/modules/errors.hpp"

namespace sharpmesh::bench {

double unit_double(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

std::uint64_t bounded_index(std::mt19937_64& rng, std::uint64_t bound) {
  // Draws below `threshold` would over-represent the small residues; 2^64 mod bound of
  // them are rejected.
  const std::uint64_t threshold = (0 - bound) % bound;
  for (;;) {
    const std::uint64_t r = rng();
    if (r >= threshold) return r % bound;
  }
}

PointSet uniform_cube_points(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  PointSet set{std::vector<Vec3>(n), "uniform"};
  for (Vec3& p : set.points) {
    // Three separate statements: the order of the draws is x, y, z.
    p.x() = unit_double(rng);
    p.y() = unit_double(rng);
    p.z() = unit_double(rng);
  }
  return set;
}

PointSet grid_points(std::size_t k, std::uint64_t seed) {
  PointSet set{{}, "grid"};
  set.points.reserve(k * k * k);
  for (std::size_t i = 0; i < k; ++i)
    for (std::size_t j = 0; j < k; ++j)
      for (std::size_t l = 0; l < k; ++l)
        set.points.emplace_back(static_cast<double>(i), static_cast<double>(j), static_cast<double>(l));
  std::mt19937_64 rng(seed);
  for (std::size_t i = set.size(); i > 1; --i) std::swap(set.points[i - 1], set.points[bounded_index(rng, i)]);
  return set;
}

PointSet sphere_points(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  PointSet set{{}, "sphere"};
  set.points.reserve(n);
  while (set.size() < n) {
    const double x = 2 * unit_double(rng) - 1;
    const double y = 2 * unit_double(rng) - 1;
    const double z = 2 * unit_double(rng) - 1;
    const double r2 = x * x + y * y + z * z;
    if (r2 > 1 || r2 < 1e-6) continue;
    const double r = std::sqrt(r2);  // correctly rounded: portable
    set.points.emplace_back(x / r, y / r, z / r);
  }
  return set;
}

namespace {

// Next line that is neither blank nor a comment, split into fields; false at EOF.
bool next_record(std::istream& in, int& line_no, std::vector<std::string>& fields) {
  std::string line;
  while (std::getline(in, line)) {
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream ss(line);
    fields.clear();
    for (std::string f; ss >> f;) fields.push_back(f);
    if (!fields.empty()) return true;
  }
  return false;
}

double parse_double(const std::string& path, int line, const std::string& text) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || !std::isfinite(v))
    throw InputError(path, line, "coordinate '" + text + "' is not a finite number");
  return v;
}

long long parse_count(const std::string& path, int line, const std::string& text,
                      const char* what) {
  std::size_t used = 0;
  long long v = -1;
  try {
    v = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || v < 0)
    throw InputError(path, line, std::string(what) + " '" + text + "' is not a non-negative integer");
  return v;
}

}  // namespace

PointSet read_node_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open the .node file");
  int line = 0;
  std::vector<std::string> f;
  if (!next_record(in, line, f)) throw InputError(path, line, "empty .node file (no header line)");
  const long long n = parse_count(path, line, f[0], "point count");
  const long long dim = f.size() > 1 ? parse_count(path, line, f[1], "dimension") : 3;
  const long long attrs = f.size() > 2 ? parse_count(path, line, f[2], "attribute count") : 0;
  const long long markers = f.size() > 3 ? parse_count(path, line, f[3], "boundary marker flag") : 0;
  if (dim != 3) throw InputError(path, line, "dimension is " + std::to_string(dim) + ", expected 3");
  if (markers > 1)
    throw InputError(path, line, "boundary marker flag is " + std::to_string(markers) + ", expected 0 or 1");
  const std::size_t min_fields = 4;
  const std::size_t max_fields = 4 + static_cast<std::size_t>(attrs) + static_cast<std::size_t>(markers);
  PointSet set{{}, "file"};
  set.points.reserve(static_cast<std::size_t>(std::min<long long>(n, 1LL << 26)));
  for (long long i = 0; i < n; ++i) {
    if (!next_record(in, line, f))
      throw InputError(path, line, "the header announces " + std::to_string(n) + " points, the file ends after " +
                                       std::to_string(i));
    if (f.size() < min_fields || f.size() > max_fields)
      throw InputError(path, line, "point line has " + std::to_string(f.size()) + " fields, expected " +
                                       std::to_string(min_fields) + " to " + std::to_string(max_fields));
    set.points.emplace_back(parse_double(path, line, f[1]), parse_double(path, line, f[2]),
                            parse_double(path, line, f[3]));
  }
  return set;
}

void write_node_file(const std::string& path, std::span<const Vec3> points) {
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> out(std::fopen(path.c_str(), "w"), &std::fclose);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  std::fprintf(out.get(), "%zu 3 0 0\n", points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    std::fprintf(out.get(), "%zu %.17g %.17g %.17g\n", i, points[i].x(), points[i].y(), points[i].z());
  if (std::fflush(out.get()) != 0 || std::ferror(out.get())) throw std::runtime_error(path + ": write failed");
}

std::vector<double> flat_coordinates(std::span<const Vec3> points) {
  std::vector<double> xyz;
  xyz.reserve(3 * points.size());
  for (const Vec3& p : points) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
  return xyz;
}

}  // namespace sharpmesh::bench
