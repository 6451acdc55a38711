#include "sharpmesh/modules/detail/plc_builder.hpp"

#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/log.hpp"
#include "sharpmesh/modules/detail/plc_facet.hpp"
#include "sharpmesh/modules/detail/plc_messages.hpp"
#include "sharpmesh/modules/detail/plc_scale.hpp"

#include <Eigen/Geometry>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <exception>
#include <numeric>
#include <unordered_map>

namespace sharpmesh {
namespace {

std::uint64_t pack(Index a, Index b) { return (std::uint64_t(a) << 32) | b; }

// Input checks that come before any geometry: sizes, ids in range, finite numbers,
// distinct points.
void check_input(const PlcInput& in, const Plc::Options& opt) {
  const auto fail = [&](int line, const std::string& what) {
    throw InputError(in.source, line, what);
  };
  if (!(opt.box_margin > 0) || !(opt.box_margin <= Plc::Options::kMaxBoxMargin))
    fail(0, "option box_margin must be a positive number at most " +
                detail::fmt_double(Plc::Options::kMaxBoxMargin) + " (it is " +
                detail::fmt_double(opt.box_margin) + ")");
  if (!(opt.planarity_tolerance >= 0) || !std::isfinite(opt.planarity_tolerance))
    fail(0, "option planarity_tolerance must be a non-negative number (it is " +
                detail::fmt_double(opt.planarity_tolerance) + ")");
  const std::size_t n = in.points.size();
  if (n == 0) fail(0, "the PLC is empty: it has no points");
  if (n >= std::size_t(kNoIndex) - 16) fail(0, "too many points (" + std::to_string(n) + ")");
  for (std::size_t i = 0; i < n; ++i) {
    if (!in.points[i].allFinite())
      fail(detail::point_line(in, i), detail::vertex_name(in, i) +
                                          " has a non-finite coordinate " +
                                          detail::fmt_point(in.points[i]));
  }
  for (std::size_t f = 0; f < in.facets.size(); ++f) {
    const auto& facet = in.facets[f];
    for (std::size_t p = 0; p < facet.polygons.size(); ++p) {
      for (auto v : facet.polygons[p]) {
        if (v >= n)
          fail(facet.line, "facet " + std::to_string(f) + ", polygon " + std::to_string(p) +
                               ": vertex id " + std::to_string(v) + " is out of range (" +
                               std::to_string(n) + " points)");
      }
    }
    for (std::size_t h = 0; h < facet.holes.size(); ++h) {
      if (!facet.holes[h].allFinite())
        fail(facet.line, "facet " + std::to_string(f) + ": hole point " + std::to_string(h) +
                             " has a non-finite coordinate " + detail::fmt_point(facet.holes[h]));
    }
  }
  for (std::size_t s = 0; s < in.segments.size(); ++s) {
    const auto& seg = in.segments[s];
    if (seg.a >= n || seg.b >= n)
      fail(seg.line, "segment " + std::to_string(s) + ": vertex id " +
                         std::to_string(std::max(seg.a, seg.b)) + " is out of range (" +
                         std::to_string(n) + " points)");
    if (seg.a == seg.b)
      fail(seg.line, "segment " + std::to_string(s) + " has zero length: it joins " +
                         detail::vertex_name(in, seg.a) + " to itself");
  }
  for (std::size_t h = 0; h < in.volume_holes.size(); ++h) {
    if (!in.volume_holes[h].allFinite())
      fail(0, "volume hole " + std::to_string(h) + " has a non-finite coordinate " +
                  detail::fmt_point(in.volume_holes[h]));
  }
  for (std::size_t r = 0; r < in.regions.size(); ++r) {
    const auto& reg = in.regions[r];
    if (!reg.point.allFinite() || !std::isfinite(reg.attribute) || std::isnan(reg.max_volume))
      fail(0, "region " + std::to_string(r) + " has a non-finite number (point " +
                  detail::fmt_point(reg.point) + ", attribute " + detail::fmt_double(reg.attribute) +
                  ", max volume " + detail::fmt_double(reg.max_volume) + ")");
  }
  // Duplicate points: neighbours in lexicographic order.
  std::vector<Index> order(n);
  std::iota(order.begin(), order.end(), Index(0));
  const auto& P = in.points;
  const auto less = [&](Index a, Index b) {
    return std::lexicographical_compare(P[a].data(), P[a].data() + 3, P[b].data(),
                                        P[b].data() + 3);
  };
  std::sort(order.begin(), order.end(), [&](Index a, Index b) {
    return less(a, b) || (!less(b, a) && a < b);
  });
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Index a = order[i], b = order[i + 1];
    if (P[a] == P[b]) {
      const Index lo = std::min(a, b), hi = std::max(a, b);
      fail(detail::point_line(in, hi), "duplicate points: " + detail::vertex_name(in, lo) +
                                           " and " + detail::vertex_name(in, hi) +
                                           " are both " + detail::fmt_point(P[a]));
    }
  }
}

}  // namespace

Plc PlcBuilder::build(const PlcInput& raw, const Plc::Options& opt) {
  check_input(raw, opt);
  // Every later step works on the normalised coordinates (modules/detail/plc_scale.hpp):
  // the exact predicates of validation need them as much as the stages do.
  const int scale = detail::normalising_exponent(raw);
  detail::check_scaling(raw, scale);
  PlcInput scaled_copy;
  if (scale != 0) scaled_copy = detail::scaled_input(raw, scale);
  const PlcInput& in = scale != 0 ? scaled_copy : raw;
  const std::size_t n = in.points.size();
  Plc plc;
  plc.source_ = in.source;
  plc.scale_exponent_ = scale;
  plc.points_ = in.points;
  plc.num_input_points_ = static_cast<Index>(n);
  plc.point_lines_ = in.point_lines;
  plc.point_ids_ = in.point_ids;
  plc.index_base_ = in.index_base;
  plc.input_lo_ = plc.input_hi_ = in.points[0];
  for (const auto& p : in.points) {
    plc.input_lo_ = plc.input_lo_.cwiseMin(p);
    plc.input_hi_ = plc.input_hi_.cwiseMax(p);
  }
  const double diagonal = (plc.input_hi_ - plc.input_lo_).norm();
  const double tolerance = opt.planarity_tolerance * diagonal;

  // Facets, independently and in parallel; the error of the lowest facet wins.
  const std::size_t nf = in.facets.size();
  std::vector<detail::FacetFace> ff(nf);
  std::vector<std::exception_ptr> errors(nf);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 64), [&](const auto& r) {
    for (std::size_t f = r.begin(); f < r.end(); ++f) {
      try {
        ff[f] = detail::build_facet(in, f, tolerance, scale);
      } catch (...) {
        errors[f] = std::current_exception();
      }
    }
  });
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);

  // Segments: facet edges in facet order, then standalone segments, deduplicated.
  std::unordered_map<std::uint64_t, Index> seg_id;
  std::size_t edge_count = in.segments.size() + 12;
  for (const auto& f : ff) edge_count += f.edges.size();
  seg_id.reserve(edge_count);
  const auto add_segment = [&](Index a, Index b, int marker, int line, bool box) {
    if (a > b) std::swap(a, b);
    auto [it, inserted] = seg_id.try_emplace(pack(a, b), Index(plc.segments_.size()));
    if (inserted) {
      plc.segments_.push_back({a, b, box, marker, line});
    } else if (plc.segments_[it->second].marker == 0 && marker != 0) {
      plc.segments_[it->second].marker = marker;  // a standalone segment's marker wins
      plc.segments_[it->second].line = line;
    }
    return it->second;
  };
  const auto segment_of = [&](Index a, Index b) {
    if (a > b) std::swap(a, b);
    return seg_id.at(pack(a, b));
  };
  for (std::size_t f = 0; f < nf; ++f)
    for (const auto& e : ff[f].edges) add_segment(e[0], e[1], 0, in.facets[f].line, false);
  for (const auto& s : in.segments) add_segment(s.a, s.b, s.marker, s.line, false);

  // Faces: one per facet that has a region.
  plc.face_tri_offset_.push_back(0);
  for (std::size_t f = 0; f < nf; ++f) {
    auto& r = ff[f];
    if (!r.has_face) continue;
    PlcFace face;
    face.origin = r.origin;
    face.u = r.u;
    face.v = r.v;
    face.normal = r.normal;
    face.loops = std::move(r.loops);
    for (const auto& e : r.boundary_edges) face.boundary_segments.push_back(segment_of(e[0], e[1]));
    for (const auto& e : r.interior_edges) face.interior_segments.push_back(segment_of(e[0], e[1]));
    face.isolated_points = std::move(r.isolated_points);
    face.vertices = std::move(r.vertices);
    face.marker = in.facets[f].marker;
    face.facet = static_cast<Index>(f);
    face.line = in.facets[f].line;
    plc.faces_.push_back(std::move(face));
    plc.face_tris_.insert(plc.face_tris_.end(), r.triangles.begin(), r.triangles.end());
    plc.face_tri_offset_.push_back(static_cast<Index>(plc.face_tris_.size()));
    r = detail::FacetFace{};
  }

  // The enclosing box: the input's bounding box enlarged by box_margin x its longest side
  // (1 when all points coincide), strictly larger than the input in every direction.
  double longest = (plc.input_hi_ - plc.input_lo_).maxCoeff();
  if (!(longest > 0)) longest = 1;
  const double margin = opt.box_margin * longest;
  for (int i = 0; i < 3; ++i) {
    double lo = plc.input_lo_[i] - margin, hi = plc.input_hi_[i] + margin;
    if (!(lo < plc.input_lo_[i])) lo = std::nextafter(plc.input_lo_[i], -HUGE_VAL);
    if (!(hi > plc.input_hi_[i])) hi = std::nextafter(plc.input_hi_[i], HUGE_VAL);
    plc.box_lo_[i] = lo;
    plc.box_hi_[i] = hi;
  }
  if (!plc.box_lo_.allFinite() || !plc.box_hi_.allFinite())
    throw InputError(in.source, 0,
                     "the coordinates are too large for an enclosing box (input bounding box " +
                         detail::fmt_point(plc.to_input(plc.input_lo_)) + " to " +
                         detail::fmt_point(plc.to_input(plc.input_hi_)) + ")");
  if (!opt.add_box) {
    plc.box_lo_ = plc.input_lo_;
    plc.box_hi_ = plc.input_hi_;
  } else {
    assert((plc.box_lo_.array() < plc.input_lo_.array()).all() &&
           (plc.box_hi_.array() > plc.input_hi_.array()).all());
    const Index base = static_cast<Index>(n);
    for (int c = 0; c < 8; ++c) {
      plc.points_.emplace_back(c & 1 ? plc.box_hi_.x() : plc.box_lo_.x(),
                               c & 2 ? plc.box_hi_.y() : plc.box_lo_.y(),
                               c & 4 ? plc.box_hi_.z() : plc.box_lo_.z());
    }
    for (int c = 0; c < 8; ++c)
      for (int bit : {1, 2, 4})
        if (!(c & bit)) add_segment(base + c, base + (c | bit), 0, 0, true);
    for (int a = 0; a < 3; ++a) {
      const int b = (a + 1) % 3, cc = (a + 2) % 3;
      for (int side = 0; side < 2; ++side) {
        std::vector<Index> loop;
        for (auto [x, y] : {std::pair{0, 0}, {1, 0}, {1, 1}, {0, 1}})
          loop.push_back(base + ((side << a) | (x << b) | (y << cc)));
        // (e_b, e_c, e_a) is right-handed: this order is counterclockwise about +e_a.
        if (side == 0) std::reverse(loop.begin(), loop.end());
        PlcFace face;
        face.box = true;
        face.normal = (side ? 1.0 : -1.0) * Vec3::Unit(a);
        face.origin = plc.points_[loop[0]];
        face.u = (plc.points_[loop[1]] - plc.points_[loop[0]]).normalized();
        face.v = face.normal.cross(face.u);
        for (int k = 0; k < 4; ++k) face.boundary_segments.push_back(segment_of(loop[k], loop[(k + 1) % 4]));
        face.vertices = loop;
        std::sort(face.vertices.begin(), face.vertices.end());
        plc.face_tris_.push_back({loop[0], loop[1], loop[2]});
        plc.face_tris_.push_back({loop[0], loop[2], loop[3]});
        plc.face_tri_offset_.push_back(static_cast<Index>(plc.face_tris_.size()));
        face.loops.push_back(std::move(loop));
        plc.faces_.push_back(std::move(face));
      }
    }
  }

  build_incidence(plc);
  validate_intersections(plc, in);
  compute_angles(plc);
  plc.regions_ = in.regions;
  plc.volume_holes_ = in.volume_holes;
  plc.region_lines_ = in.region_lines;
  plc.volume_hole_lines_ = in.volume_hole_lines;
  // A volume hole outside the input's bounding box lies in the exterior region, where it
  // does nothing (TetGen ignores it too); said now, not only after meshing.
  const auto where = [&](int line) { return line > 0 ? ":" + std::to_string(line) : std::string(); };
  for (std::size_t k = 0; k < in.volume_holes.size(); ++k)
    if (plc.outside_input_box(in.volume_holes[k]))
      logger()->warn("{}{}: volume hole {} at {} lies outside the input's bounding box, in the "
                     "exterior region: it removes nothing and is ignored",
                     in.source, where(plc.volume_hole_line(k)), k + 1,
                     detail::fmt_point(raw.volume_holes[k]));

  logger()->debug("plc {}: {} points, {} segments, {} faces (box {}), min angle {:.4g} deg",
                  in.source, plc.num_points(), plc.num_segments(), plc.num_faces(),
                  opt.add_box ? "added" : "none", plc.angles_.min_overall());
  return plc;
}

void PlcBuilder::build_incidence(Plc& plc) {
  const Index nv = plc.num_points(), ns = plc.num_segments(), nf = plc.num_faces();
  const auto csr = [](Index n, auto&& for_each_pair, std::vector<Index>& offset,
                      std::vector<Index>& items) {
    offset.assign(std::size_t(n) + 1, 0);
    for_each_pair([&](Index key, Index) { ++offset[key + 1]; });
    for (Index i = 0; i < n; ++i) offset[i + 1] += offset[i];
    items.resize(offset[n]);
    std::vector<Index> fill(offset.begin(), offset.end() - 1);
    for_each_pair([&](Index key, Index value) { items[fill[key]++] = value; });
  };
  csr(nv, [&](auto&& f) {
        for (Index s = 0; s < ns; ++s) {
          f(plc.segments_[s].a, s);
          f(plc.segments_[s].b, s);
        }
      },
      plc.seg_at_offset_, plc.seg_at_);
  csr(nv, [&](auto&& f) {
        for (Index g = 0; g < nf; ++g)
          for (Index v : plc.faces_[g].vertices) f(v, g);
      },
      plc.face_at_offset_, plc.face_at_);
  csr(ns, [&](auto&& f) {
        for (Index g = 0; g < nf; ++g) {
          for (Index s : plc.faces_[g].boundary_segments) f(s, g);
          for (Index s : plc.faces_[g].interior_segments) f(s, g);
        }
      },
      plc.face_of_seg_offset_, plc.face_of_seg_);
  for (Index s = 0; s < ns; ++s) {  // a segment bounding a face twice is listed once
    auto b = plc.face_of_seg_.begin() + plc.face_of_seg_offset_[s];
    auto e = plc.face_of_seg_.begin() + plc.face_of_seg_offset_[s + 1];
    std::sort(b, e);
  }

  std::vector<std::uint64_t> keys(ns);
  std::vector<Index> values(ns);
  for (Index s = 0; s < ns; ++s) {
    keys[s] = pack(plc.segments_[s].a, plc.segments_[s].b);
    values[s] = s;
  }
  plc.segment_table_.build(keys, values);

  keys.clear();
  for (Index g = 0; g < nf; ++g)
    for (Index v : plc.faces_[g].vertices) keys.push_back(pack(v, g));
  plc.vertex_face_table_.build(keys, {});

  keys.clear();
  std::vector<std::vector<Index>> hubs(nf);
  for (Index v = 0; v < nv; ++v) {
    const auto fs = plc.faces_at(v);
    if (fs.size() > Plc::kHubDegree) {
      for (Index g : fs) hubs[g].push_back(v);
      continue;
    }
    for (std::size_t i = 0; i < fs.size(); ++i)
      for (std::size_t j = i + 1; j < fs.size(); ++j) keys.push_back(pack(fs[i], fs[j]));
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  plc.face_pair_table_.build(keys, {});
  plc.face_hub_offset_.assign(std::size_t(nf) + 1, 0);
  plc.face_hub_.clear();
  for (Index g = 0; g < nf; ++g) {
    plc.face_hub_.insert(plc.face_hub_.end(), hubs[g].begin(), hubs[g].end());
    plc.face_hub_offset_[g + 1] = static_cast<Index>(plc.face_hub_.size());
  }
}

}  // namespace sharpmesh
