#include "sharpmesh/io/write_poly.hpp"

#include "sharpmesh/io/atomic_file.hpp"
#include "sharpmesh/io/detail/hole_point.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace sharpmesh {
namespace {

// A coordinate with 17 significant digits (exact round trip of any double).
void put_real(std::ostream& out, double x) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 17);
  out.write(buf, r.ptr - buf);
}

void put_point(std::ostream& out, const Vec3& p) {
  for (int k = 0; k < 3; ++k) {
    out << ' ';
    put_real(out, p[k]);
  }
}

struct FacetText {
  std::vector<std::vector<Index>> polygons;
  std::vector<Vec3> holes;
};

// The polygons and hole points of face f. A loop is a hole when it runs clockwise about
// the face normal, decided exactly on the input coordinates projected along the
// normal's largest component.
FacetText face_facet(const Plc& plc, Index f) {
  const PlcFace& face = plc.face(f);
  const int axis = detail::projection_axis(face.normal);
  const int normal_sign = face.normal[axis] > 0 ? 1 : -1;
  auto project_loop = [&](const std::vector<Index>& loop) {
    std::vector<detail::Vec2> q;
    q.reserve(loop.size());
    for (Index v : loop) q.push_back(detail::project(plc.point(v), axis));
    return q;
  };

  FacetText text;
  std::vector<std::size_t> hole_loops;
  for (std::size_t l = 0; l < face.loops.size(); ++l) {
    text.polygons.push_back(face.loops[l]);
    const int o = detail::polygon_orientation(project_loop(face.loops[l]));
    if (o * normal_sign < 0) hole_loops.push_back(l);
  }
  for (Index s : face.interior_segments) {
    text.polygons.push_back({plc.segment(s).a, plc.segment(s).b});
  }
  for (Index v : face.isolated_points) text.polygons.push_back({v});

  std::vector<detail::Vec2> isolated;
  for (Index v : face.isolated_points) isolated.push_back(detail::project(plc.point(v), axis));
  for (std::size_t h : hole_loops) {
    std::vector<std::array<detail::Vec2, 2>> others;
    for (std::size_t l = 0; l < face.loops.size(); ++l) {
      if (l == h) continue;
      const auto& loop = face.loops[l];
      for (std::size_t k = 0; k < loop.size(); ++k) {
        others.push_back({detail::project(plc.point(loop[k]), axis),
                          detail::project(plc.point(loop[(k + 1) % loop.size()]), axis)});
      }
    }
    for (Index s : face.interior_segments) {
      others.push_back({detail::project(plc.point(plc.segment(s).a), axis),
                        detail::project(plc.point(plc.segment(s).b), axis)});
    }
    const auto q = detail::point_inside_loop(project_loop(face.loops[h]), others, isolated);
    if (!q) {
      throw std::runtime_error("write_poly: found no point strictly inside hole loop " +
                               std::to_string(h) + " of face " + std::to_string(f));
    }
    text.holes.push_back(
        plc.to_input(detail::lift(*q, axis, plc.point(face.loops[h][0]), face.normal)));
  }
  return text;
}

void put_facet(std::ostream& out, const FacetText& facet, int marker) {
  out << facet.polygons.size() << ' ' << facet.holes.size() << ' ' << marker << '\n';
  for (const auto& poly : facet.polygons) {
    out << poly.size();
    for (Index v : poly) out << ' ' << v + 1;
    out << '\n';
  }
  for (std::size_t h = 0; h < facet.holes.size(); ++h) {
    out << h + 1;
    put_point(out, facet.holes[h]);  // already in the input's coordinates
    out << '\n';
  }
}

}  // namespace

void write_poly(const Plc& plc, std::ostream& out) {
  const Index n = plc.num_input_points();
  // Facets first (a failure to find a hole point must come before any output).
  std::vector<FacetText> facets;
  std::vector<int> markers;
  for (Index f = 0; f < plc.num_faces(); ++f) {
    if (plc.face(f).box) continue;
    facets.push_back(face_facet(plc, f));
    markers.push_back(plc.face(f).marker);
  }
  for (Index s = 0; s < plc.num_segments(); ++s) {
    const PlcSegment& seg = plc.segment(s);
    if (seg.box || !plc.faces_of_segment(s).empty()) continue;
    facets.push_back({{{seg.a, seg.b}}, {}});
    markers.push_back(0);
  }

  out << "# sharpmesh: the validated PLC of " << (plc.source().empty() ? "<input>" : plc.source())
      << "\n# (without the enclosing box, which is added again when this file is read)\n";
  out << "# Part 1 - node list\n" << n << " 3 0 0\n";
  for (Index v = 0; v < n; ++v) {
    out << v + 1;
    put_point(out, plc.to_input(plc.point(v)));  // undoes Plc::build's scaling, exactly
    out << '\n';
  }
  out << "# Part 2 - facet list\n" << facets.size() << " 1\n";
  for (std::size_t f = 0; f < facets.size(); ++f) put_facet(out, facets[f], markers[f]);
  out << "# Part 3 - volume hole list\n" << plc.volume_holes().size() << '\n';
  for (std::size_t h = 0; h < plc.volume_holes().size(); ++h) {
    out << h + 1;
    put_point(out, plc.to_input(plc.volume_holes()[h]));
    out << '\n';
  }
  out << "# Part 4 - region list\n" << plc.regions().size() << '\n';
  for (std::size_t r = 0; r < plc.regions().size(); ++r) {
    const auto& region = plc.regions()[r];
    out << r + 1;
    put_point(out, plc.to_input(region.point));
    out << ' ';
    put_real(out, region.attribute);
    out << ' ';
    put_real(out, region.max_volume < 0 ? -1.0
                                        : std::ldexp(region.max_volume, -3 * plc.scale_exponent()));
    out << '\n';
  }
}

void write_poly(const Plc& plc, const std::string& path) {
  write_file_atomically(path, [&](std::ostream& out) { write_poly(plc, out); });
}

}  // namespace sharpmesh
