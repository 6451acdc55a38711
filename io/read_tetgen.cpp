#include "sharpmesh/io/read_tetgen.hpp"

#include "sharpmesh/io/detail/text_scanner.hpp"
#include "sharpmesh/modules/errors.hpp"

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <optional>

namespace sharpmesh {
namespace {

using detail::capped_reserve;
using detail::TextScanner;

// Largest count accepted for any list: ids are 32-bit.
constexpr std::int64_t kMaxCount = std::numeric_limits<std::int32_t>::max();

std::int64_t read_count(TextScanner& in, std::string_view what) {
  const std::int64_t n = in.integer(what);
  if (n < 0 || n > kMaxCount) {
    in.fail(std::string(what) + " must be between 0 and " + std::to_string(kMaxCount) +
            ", found " + std::to_string(n));
  }
  return n;
}

PlcInput::Point read_point(TextScanner& in, std::string_view what) {
  PlcInput::Point p;
  for (int k = 0; k < 3; ++k) p[k] = in.real(what);
  return p;
}

// The node section: "<#points> [<dimension (3)> [<#attributes> [<markers 0|1>]]]" and
// one line per point "<index> <x> <y> <z> [attributes...] [marker]". Returns the index
// of the first node (0 or 1), or -1 when the list is empty.
int read_nodes(TextScanner& in, PlcInput& out, bool record_lines) {
  in.expect_record("the node list header");
  const std::int64_t n = read_count(in, "number of nodes");
  if (in.has_token()) {
    const std::int64_t dim = in.integer("dimension");
    if (dim != 3) in.fail("dimension must be 3, found " + std::to_string(dim));
  }
  std::int64_t num_attributes = 0;
  if (in.has_token()) {
    num_attributes = in.integer("number of node attributes");
    if (num_attributes < 0) {
      in.fail("number of node attributes is negative: " + std::to_string(num_attributes));
    }
  }
  bool markers = false;
  if (in.has_token()) markers = in.integer("node boundary marker flag") != 0;
  // Trailing attributes may be left out (TetGen fills them with 0), but never more than
  // the file could hold, at two bytes a value: a header claiming 10^9 attributes is a
  // broken header (TetGen would try to allocate them), not a file to accept silently.
  if (n > 0 && num_attributes > static_cast<std::int64_t>(in.size() / 2) / n)
    in.fail("the header claims " + std::to_string(num_attributes) + " attributes for each of " +
            std::to_string(n) + " nodes, more than the file's " + std::to_string(in.size()) +
            " bytes could hold");

  out.points.reserve(capped_reserve(static_cast<std::uint64_t>(n), in.size(), 8));
  if (record_lines) out.point_lines.reserve(out.points.capacity());
  int first = -1;
  for (std::int64_t i = 0; i < n; ++i) {
    in.expect_record("node " + std::to_string(i + 1) + " of " + std::to_string(n));
    const std::int64_t index = in.integer("node index");
    if (i == 0) {
      if (index != 0 && index != 1) {
        in.fail("the first node index must be 0 or 1, found " + std::to_string(index));
      }
      first = static_cast<int>(index);
    } else if (index != first + i) {
      in.fail("node index " + std::to_string(index) + " out of sequence (expected " +
              std::to_string(first + i) + ")");
    }
    out.points.push_back(read_point(in, "a node coordinate"));
    // Attributes and the boundary marker are optional at the end of the line (TetGen
    // defaults them); when present they must be numbers.
    for (std::int64_t a = 0; a < num_attributes && in.has_token(); ++a) {
      in.real("a node attribute");
    }
    if (markers && in.has_token()) in.integer("a node boundary marker");
    if (record_lines) out.point_lines.push_back(in.line());
  }
  return first;
}

// Reads one vertex index of a facet polygon, checking its range.
std::uint32_t read_corner(TextScanner& in, int first, std::size_t num_points) {
  const std::int64_t v = in.integer_continued("a polygon corner index");
  const std::int64_t lo = first < 0 ? 0 : first;
  if (v < lo || v >= lo + static_cast<std::int64_t>(num_points)) {
    if (num_points == 0) in.fail("polygon corner " + std::to_string(v) + ": there are no nodes");
    in.fail("polygon corner index " + std::to_string(v) + " out of range [" +
            std::to_string(lo) + ", " +
            std::to_string(lo + static_cast<std::int64_t>(num_points) - 1) + "]");
  }
  return static_cast<std::uint32_t>(v - lo);
}

std::vector<std::uint32_t> read_polygon_corners(TextScanner& in, std::int64_t count, int first,
                                                std::size_t num_points) {
  std::vector<std::uint32_t> corners;
  corners.reserve(capped_reserve(static_cast<std::uint64_t>(count), in.size(), 2));
  for (std::int64_t k = 0; k < count; ++k) corners.push_back(read_corner(in, first, num_points));
  return corners;
}

std::int64_t read_corner_count(TextScanner& in) {
  const std::int64_t nv = read_count(in, "number of polygon corners");
  if (nv < 1) in.fail("a polygon needs at least 1 corner, found 0");
  return nv;
}

// .poly facets: "<#polygons> [<#holes> [<marker>]]", then the polygons
// "<#corners> <v1> ... <vn>", then the holes "<index> <x> <y> <z>".
void read_poly_facets(TextScanner& in, PlcInput& out, int first) {
  in.expect_record("the facet list header");
  const std::int64_t n = read_count(in, "number of facets");
  bool markers = false;
  if (in.has_token()) markers = in.integer("facet boundary marker flag") != 0;
  out.facets.reserve(capped_reserve(static_cast<std::uint64_t>(n), in.size(), 4));
  for (std::int64_t f = 0; f < n; ++f) {
    in.expect_record("facet " + std::to_string(f + 1) + " of " + std::to_string(n));
    PlcInput::Facet facet;
    facet.line = in.line();
    const std::int64_t num_polygons = read_count(in, "number of polygons");
    if (num_polygons < 1) in.fail("facet " + std::to_string(f + 1) + " has no polygons");
    std::int64_t num_holes = 0;
    if (in.has_token()) num_holes = read_count(in, "number of facet holes");
    if (markers && in.has_token()) facet.marker = static_cast<int>(in.integer("facet marker"));
    facet.polygons.reserve(capped_reserve(static_cast<std::uint64_t>(num_polygons), in.size(), 4));
    for (std::int64_t p = 0; p < num_polygons; ++p) {
      in.expect_record("polygon " + std::to_string(p + 1) + " of facet " + std::to_string(f + 1));
      const std::int64_t nv = read_corner_count(in);
      facet.polygons.push_back(read_polygon_corners(in, nv, first, out.points.size()));
    }
    facet.holes.reserve(capped_reserve(static_cast<std::uint64_t>(num_holes), in.size(), 8));
    std::vector<int> hole_lines;
    for (std::int64_t h = 0; h < num_holes; ++h) {
      in.expect_record("hole " + std::to_string(h + 1) + " of facet " + std::to_string(f + 1));
      in.integer("facet hole index");
      hole_lines.push_back(in.line());
      facet.holes.push_back(read_point(in, "a facet hole coordinate"));
    }
    out.facets.push_back(std::move(facet));
    if (!hole_lines.empty()) {
      out.facet_hole_lines.resize(out.facets.size());
      out.facet_hole_lines.back() = std::move(hole_lines);
    }
  }
}

// .smesh facets: "<#corners> <v1> ... <vn> [<marker>]".
void read_smesh_facets(TextScanner& in, PlcInput& out, int first) {
  in.expect_record("the facet list header");
  const std::int64_t n = read_count(in, "number of facets");
  bool markers = false;
  if (in.has_token()) markers = in.integer("facet boundary marker flag") != 0;
  out.facets.reserve(capped_reserve(static_cast<std::uint64_t>(n), in.size(), 4));
  for (std::int64_t f = 0; f < n; ++f) {
    in.expect_record("facet " + std::to_string(f + 1) + " of " + std::to_string(n));
    PlcInput::Facet facet;
    facet.line = in.line();
    const std::int64_t nv = read_corner_count(in);
    facet.polygons.push_back(read_polygon_corners(in, nv, first, out.points.size()));
    if (markers && in.has_token()) facet.marker = static_cast<int>(in.integer("facet marker"));
    out.facets.push_back(std::move(facet));
  }
}

// Optional trailing parts: the volume hole list and the region list. A file may end
// before either header (TetGen treats a missing list as empty).
void read_holes_and_regions(TextScanner& in, PlcInput& out) {
  if (!in.next_record()) return;
  const std::int64_t num_holes = read_count(in, "number of volume holes");
  out.volume_holes.reserve(capped_reserve(static_cast<std::uint64_t>(num_holes), in.size(), 8));
  for (std::int64_t h = 0; h < num_holes; ++h) {
    in.expect_record("volume hole " + std::to_string(h + 1) + " of " + std::to_string(num_holes));
    in.integer("volume hole index");
    out.volume_hole_lines.push_back(in.line());
    out.volume_holes.push_back(read_point(in, "a volume hole coordinate"));
  }
  if (!in.next_record()) return;
  const std::int64_t num_regions = read_count(in, "number of regions");
  out.regions.reserve(capped_reserve(static_cast<std::uint64_t>(num_regions), in.size(), 8));
  for (std::int64_t r = 0; r < num_regions; ++r) {
    in.expect_record("region " + std::to_string(r + 1) + " of " + std::to_string(num_regions));
    in.integer("region index");
    out.region_lines.push_back(in.line());
    PlcInput::Region region;
    region.point = read_point(in, "a region coordinate");
    if (in.has_token()) region.attribute = in.real("region attribute");
    if (in.has_token()) region.max_volume = in.real("region volume constraint");
    out.regions.push_back(region);
  }
}

void expect_end(TextScanner& in, std::string_view after) {
  if (in.next_record()) {
    in.fail("unexpected content after the " + std::string(after) + ": " +
            detail::quote_token(in.peek()));
  }
}

std::string companion_path(const std::string& name) {
  return std::filesystem::path(name).replace_extension(".node").string();
}

}  // namespace

namespace {

// The body of parse_tetgen and read_tetgen, on a scanner over text or a streamed file.
// The companion .node comes from `read_companion` when given, else is streamed from disk.
PlcInput read_tetgen_from(TextScanner& in, const std::string& name, TetgenFormat format,
                          const CompanionReader& read_companion) {
  PlcInput out;
  out.source = name;
  out.files.push_back(name);
  int first = read_nodes(in, out, true);
  if (format == TetgenFormat::node) {
    out.index_base = std::max(first, 0);
    expect_end(in, "node list");
    return out;
  }
  if (out.points.empty()) {
    // "0 ..." : the points are in the .node file beside this one. Their lines are in
    // that file, so point_lines stays empty (unknown) rather than pointing into this one.
    const int header_line = in.line();
    const std::string node_path = companion_path(name);
    const auto failed = [&](const InputError& e) {
      return InputError(name, header_line,
                        "the node list is empty, so the nodes are read from " + node_path +
                            ", which failed: " + e.what());
    };
    PlcInput nodes;
    if (read_companion) {
      std::string node_text;
      try {
        node_text = read_companion(node_path);
      } catch (const InputError& e) {
        throw failed(e);
      }
      TextScanner node_in(node_text, node_path);
      first = read_nodes(node_in, nodes, false);
      expect_end(node_in, "node list");
    } else {
      std::optional<detail::InputFile> node_file;
      try {
        node_file.emplace(node_path);
      } catch (const InputError& e) {
        throw failed(e);
      }
      TextScanner node_in(*node_file);
      first = read_nodes(node_in, nodes, false);
      expect_end(node_in, "node list");
    }
    out.points = std::move(nodes.points);
    out.point_lines.clear();
    out.files.push_back(node_path);
  }
  out.index_base = std::max(first, 0);
  if (format == TetgenFormat::poly) {
    read_poly_facets(in, out, first);
  } else {
    read_smesh_facets(in, out, first);
  }
  read_holes_and_regions(in, out);
  expect_end(in, "region list");
  return out;
}

}  // namespace

PlcInput parse_tetgen(std::string_view text, const std::string& name, TetgenFormat format,
                      const CompanionReader& read_companion) {
  TextScanner in(text, name);
  return read_tetgen_from(in, name, format, read_companion);
}

PlcInput read_tetgen(const std::string& path, TetgenFormat format) {
  detail::InputFile file(path);
  TextScanner in(file);
  return read_tetgen_from(in, path, format, {});
}

}  // namespace sharpmesh
