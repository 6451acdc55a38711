#include "convert.hpp"

#include "sharpmesh/modules/errors.hpp"

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

namespace py = pybind11;

namespace sharpmesh::python {
namespace {

using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Ints = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>;

[[noreturn]] void bad(const std::string& what) { throw InputError(what); }

// A (rows, cols) array (cols < 0: any); an empty array of any shape counts as (0, cols).
template <class Array>
Array table(const py::handle& obj, const char* name, py::ssize_t cols) {
  Array a = Array::ensure(obj);
  if (!a) {
    PyErr_Clear();
    bad(std::string(name) + ": expected a numeric array");
  }
  if (a.size() == 0) return Array(std::vector<py::ssize_t>{0, cols < 0 ? 0 : cols});
  if (a.ndim() != 2 || (cols >= 0 && a.shape(1) != cols))
    bad(std::string(name) + ": expected an array of shape (n, " +
        (cols < 0 ? std::string("k") : std::to_string(cols)) + ")");
  return a;
}

Ints vector_of_ints(const py::handle& obj, const std::string& name) {
  Ints a = Ints::ensure(obj);
  if (!a) {
    PyErr_Clear();
    bad(name + ": expected an array of integers");
  }
  if (a.size() == 0) return Ints(std::vector<py::ssize_t>{0});
  if (a.ndim() != 1) bad(name + ": expected a 1-D array");
  return a;
}

std::uint32_t vertex_id(std::int64_t v, const std::string& where) {
  // Ids up to 2^32 - 2: Plc::build refuses those not below the number of points.
  if (v < 0 || v >= static_cast<std::int64_t>(std::numeric_limits<std::uint32_t>::max()))
    bad(where + ": vertex id " + std::to_string(v) + " is out of range");
  return static_cast<std::uint32_t>(v);
}

int marker(std::int64_t m, const std::string& where) {
  if (m < std::numeric_limits<int>::min() || m > std::numeric_limits<int>::max())
    bad(where + ": marker " + std::to_string(m) + " does not fit a 32-bit int");
  return static_cast<int>(m);
}

PlcInput::Point point(const double* p) { return {p[0], p[1], p[2]}; }

template <class T>
py::array_t<T> new_array(std::vector<py::ssize_t> shape) {
  return py::array_t<T>(std::move(shape));
}

// Messages name a file's features by its own ids and lines (PlcInput's point_ids,
// index_base and *_lines). read() hands them out under "lines"; they come back with the
// PLC and are used where their sizes still match its arrays (a PLC whose arrays were
// changed in size names its features by their 0-based indices instead).
py::dict message_ids(const PlcInput& in) {
  py::dict m;
  m["index_base"] = in.index_base;
  m["point_ids"] = in.point_ids;
  m["point_lines"] = in.point_lines;
  std::vector<int> facet_lines, segment_lines;
  for (const auto& f : in.facets) facet_lines.push_back(f.line);
  for (const auto& s : in.segments) segment_lines.push_back(s.line);
  m["facet_lines"] = facet_lines;
  m["segment_lines"] = segment_lines;
  m["facet_hole_lines"] = in.facet_hole_lines;
  m["volume_hole_lines"] = in.volume_hole_lines;
  m["region_lines"] = in.region_lines;
  return m;
}

void read_message_ids(const py::dict& d, PlcInput& in) {
  if (!d.contains("lines") || d["lines"].is_none()) return;
  try {
    const py::dict m = d["lines"];
    auto ints = [&](const char* key) { return m[key].cast<std::vector<int>>(); };
    const auto point_ids = m["point_ids"].cast<std::vector<std::int64_t>>();
    const auto point_lines = ints("point_lines");
    const auto facet_lines = ints("facet_lines");
    const auto segment_lines = ints("segment_lines");
    const auto facet_hole_lines = m["facet_hole_lines"].cast<std::vector<std::vector<int>>>();
    const auto volume_hole_lines = ints("volume_hole_lines");
    const auto region_lines = ints("region_lines");
    const std::size_t n = in.points.size();
    if ((point_ids.empty() || point_ids.size() == n) && (point_lines.empty() || point_lines.size() == n)) {
      in.index_base = m["index_base"].cast<int>();
      in.point_ids = point_ids;
      in.point_lines = point_lines;
    }
    if (facet_lines.size() == in.facets.size())
      for (std::size_t f = 0; f < facet_lines.size(); ++f) in.facets[f].line = facet_lines[f];
    if (segment_lines.size() == in.segments.size())
      for (std::size_t s = 0; s < segment_lines.size(); ++s) in.segments[s].line = segment_lines[s];
    bool holes_match = facet_hole_lines.size() == in.facets.size();
    for (std::size_t f = 0; holes_match && f < facet_hole_lines.size(); ++f)
      holes_match = facet_hole_lines[f].size() == in.facets[f].holes.size();
    if (holes_match) in.facet_hole_lines = facet_hole_lines;
    if (volume_hole_lines.size() == in.volume_holes.size()) in.volume_hole_lines = volume_hole_lines;
    if (region_lines.size() == in.regions.size()) in.region_lines = region_lines;
  } catch (const py::cast_error&) {
    // Not read()'s: messages then use the 0-based indices.
  }
}

}  // namespace

PlcInput input_from_dict(const py::dict& d) {
  PlcInput in;
  in.source = py::str(d["source"]);
  in.index_base = 0;

  const Doubles points = table<Doubles>(d["points"], "points", 3);
  const py::ssize_t n = points.shape(0);
  in.points.reserve(static_cast<std::size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i) in.points.push_back(point(points.data(i, 0)));

  // Facets: an (m, k) array (one polygon of k vertices each) or a list of lists of polygons.
  const py::object facets_obj = d["facets"];
  const bool facet_table = py::isinstance<py::array>(facets_obj);
  std::size_t num_facets = 0;
  Ints table_ids;
  py::list facets;
  if (facet_table) {
    table_ids = table<Ints>(facets_obj, "faces", -1);
    num_facets = static_cast<std::size_t>(table_ids.shape(0));
  } else {
    facets = py::list(facets_obj);
    num_facets = facets.size();
  }
  const Ints facet_markers = vector_of_ints(d["facet_markers"], "face_markers");
  if (facet_markers.shape(0) != static_cast<py::ssize_t>(num_facets))
    bad("face_markers: expected one marker per face (" + std::to_string(num_facets) +
        "), found " + std::to_string(facet_markers.shape(0)));
  const py::object facet_holes = d["facet_holes"];
  if (!facet_holes.is_none() && py::len(facet_holes) != num_facets)
    bad("face_holes: expected one list of hole points per face (" +
        std::to_string(num_facets) + "), found " + std::to_string(py::len(facet_holes)));
  in.facets.resize(num_facets);
  for (std::size_t f = 0; f < num_facets; ++f) {
    PlcInput::Facet& facet = in.facets[f];
    const std::string where = "faces[" + std::to_string(f) + "]";
    if (facet_table) {
      const auto row = static_cast<py::ssize_t>(f);
      std::vector<std::uint32_t>& out = facet.polygons.emplace_back();
      out.reserve(static_cast<std::size_t>(table_ids.shape(1)));
      for (py::ssize_t i = 0; i < table_ids.shape(1); ++i)
        out.push_back(vertex_id(table_ids.at(row, i), where));
    } else {
      for (const py::handle polygon : py::list(facets[f])) {
        const Ints ids = vector_of_ints(polygon, where);
        std::vector<std::uint32_t>& out = facet.polygons.emplace_back();
        out.reserve(static_cast<std::size_t>(ids.shape(0)));
        for (py::ssize_t i = 0; i < ids.shape(0); ++i) out.push_back(vertex_id(ids.at(i), where));
      }
    }
    facet.marker = marker(facet_markers.at(static_cast<py::ssize_t>(f)), "face_markers");
    if (!facet_holes.is_none()) {
      const Doubles holes = table<Doubles>(py::list(facet_holes)[f],
                                           ("face_holes[" + std::to_string(f) + "]").c_str(), 3);
      for (py::ssize_t h = 0; h < holes.shape(0); ++h) facet.holes.push_back(point(holes.data(h, 0)));
    }
  }

  const Ints segments = table<Ints>(d["segments"], "segments", 2);
  const Ints segment_markers = vector_of_ints(d["segment_markers"], "segment_markers");
  if (segment_markers.shape(0) != segments.shape(0))
    bad("segment_markers: expected one marker per segment (" + std::to_string(segments.shape(0)) +
        "), found " + std::to_string(segment_markers.shape(0)));
  for (py::ssize_t s = 0; s < segments.shape(0); ++s) {
    const std::string where = "segments[" + std::to_string(s) + "]";
    PlcInput::Segment seg;
    seg.a = vertex_id(segments.at(s, 0), where);
    seg.b = vertex_id(segments.at(s, 1), where);
    seg.marker = marker(segment_markers.at(s), "segment_markers");
    in.segments.push_back(seg);
  }

  const Doubles holes = table<Doubles>(d["holes"], "holes", 3);
  for (py::ssize_t h = 0; h < holes.shape(0); ++h) in.volume_holes.push_back(point(holes.data(h, 0)));

  const Doubles regions = table<Doubles>(d["regions"], "regions", 5);
  for (py::ssize_t r = 0; r < regions.shape(0); ++r) {
    PlcInput::Region region;
    region.point = point(regions.data(r, 0));
    region.attribute = regions.at(r, 3);
    region.max_volume = regions.at(r, 4);
    in.regions.push_back(region);
  }
  read_message_ids(d, in);
  return in;
}

py::dict input_to_dict(const PlcInput& in) {
  py::dict d;
  auto points = new_array<double>({static_cast<py::ssize_t>(in.points.size()), 3});
  {
    auto p = points.mutable_unchecked<2>();
    for (std::size_t i = 0; i < in.points.size(); ++i)
      for (int k = 0; k < 3; ++k) p(static_cast<py::ssize_t>(i), k) = in.points[i][k];
  }
  d["points"] = points;

  py::list facets, facet_holes;
  auto facet_markers = new_array<std::int64_t>({static_cast<py::ssize_t>(in.facets.size())});
  bool any_facet_holes = false;
  for (std::size_t f = 0; f < in.facets.size(); ++f) {
    const PlcInput::Facet& facet = in.facets[f];
    py::list polygons;
    for (const auto& polygon : facet.polygons) {
      auto ids = new_array<std::int64_t>({static_cast<py::ssize_t>(polygon.size())});
      auto w = ids.mutable_unchecked<1>();
      for (std::size_t i = 0; i < polygon.size(); ++i) w(static_cast<py::ssize_t>(i)) = polygon[i];
      polygons.append(ids);
    }
    facets.append(polygons);
    facet_markers.mutable_at(static_cast<py::ssize_t>(f)) = facet.marker;
    auto holes = new_array<double>({static_cast<py::ssize_t>(facet.holes.size()), 3});
    auto w = holes.mutable_unchecked<2>();
    for (std::size_t h = 0; h < facet.holes.size(); ++h)
      for (int k = 0; k < 3; ++k) w(static_cast<py::ssize_t>(h), k) = facet.holes[h][k];
    any_facet_holes = any_facet_holes || !facet.holes.empty();
    facet_holes.append(holes);
  }
  d["facets"] = facets;
  d["facet_markers"] = facet_markers;
  d["facet_holes"] = any_facet_holes ? py::object(facet_holes) : py::object(py::none());

  auto segments = new_array<std::int64_t>({static_cast<py::ssize_t>(in.segments.size()), 2});
  auto segment_markers = new_array<std::int64_t>({static_cast<py::ssize_t>(in.segments.size())});
  for (std::size_t s = 0; s < in.segments.size(); ++s) {
    segments.mutable_at(static_cast<py::ssize_t>(s), 0) = in.segments[s].a;
    segments.mutable_at(static_cast<py::ssize_t>(s), 1) = in.segments[s].b;
    segment_markers.mutable_at(static_cast<py::ssize_t>(s)) = in.segments[s].marker;
  }
  d["segments"] = segments;
  d["segment_markers"] = segment_markers;

  auto holes = new_array<double>({static_cast<py::ssize_t>(in.volume_holes.size()), 3});
  for (std::size_t h = 0; h < in.volume_holes.size(); ++h)
    for (int k = 0; k < 3; ++k) holes.mutable_at(static_cast<py::ssize_t>(h), k) = in.volume_holes[h][k];
  d["holes"] = holes;

  auto regions = new_array<double>({static_cast<py::ssize_t>(in.regions.size()), 5});
  for (std::size_t r = 0; r < in.regions.size(); ++r) {
    const auto i = static_cast<py::ssize_t>(r);
    for (int k = 0; k < 3; ++k) regions.mutable_at(i, k) = in.regions[r].point[k];
    regions.mutable_at(i, 3) = in.regions[r].attribute;
    regions.mutable_at(i, 4) = in.regions[r].max_volume;
  }
  d["regions"] = regions;
  d["source"] = in.source;
  d["files"] = in.files;
  d["lines"] = message_ids(in);
  return d;
}

py::dict mesh_to_dict(const TetMesh& m, const Plc& plc) {
  py::dict d;
  const auto np = static_cast<py::ssize_t>(m.points.size());
  const auto nt = static_cast<py::ssize_t>(m.tets.size());
  const auto nf = static_cast<py::ssize_t>(m.faces.size());
  const auto ne = static_cast<py::ssize_t>(m.edges.size());

  auto points = new_array<double>({np, 3});
  {
    auto w = points.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < np; ++i)
      for (int k = 0; k < 3; ++k) w(i, k) = m.points[static_cast<std::size_t>(i)][k];
  }
  auto tets = new_array<std::int64_t>({nt, 4});
  auto tet_regions = new_array<std::int32_t>({nt});
  {
    auto w = tets.mutable_unchecked<2>();
    auto r = tet_regions.mutable_unchecked<1>();
    for (py::ssize_t t = 0; t < nt; ++t) {
      const auto& tet = m.tets[static_cast<std::size_t>(t)];
      for (int k = 0; k < 4; ++k) w(t, k) = tet[static_cast<std::size_t>(k)];
      r(t) = m.tet_region.empty() ? 0 : m.tet_region[static_cast<std::size_t>(t)];
    }
  }
  auto faces = new_array<std::int64_t>({nf, 3});
  auto face_markers = new_array<std::int32_t>({nf});
  auto face_ids = new_array<std::int64_t>({nf});
  {
    auto w = faces.mutable_unchecked<2>();
    auto mk = face_markers.mutable_unchecked<1>();
    auto id = face_ids.mutable_unchecked<1>();
    for (py::ssize_t f = 0; f < nf; ++f) {
      const TetMesh::Face& face = m.faces[static_cast<std::size_t>(f)];
      for (int k = 0; k < 3; ++k) w(f, k) = face.v[static_cast<std::size_t>(k)];
      // TetMesh's face marker is the Plc face id (io/to_tet_mesh.hpp); the user's marker
      // and facet index are the Plc face's.
      const auto pf = static_cast<std::size_t>(face.marker);
      if (face.marker >= 0 && pf < plc.faces().size()) {
        const PlcFace& plc_face = plc.faces()[pf];
        mk(f) = plc_face.box ? -1 : plc_face.marker;
        id(f) = plc_face.box || plc_face.facet == kNoIndex ? -1 : static_cast<std::int64_t>(plc_face.facet);
      } else {
        mk(f) = -1;
        id(f) = -1;
      }
    }
  }
  auto edges = new_array<std::int64_t>({ne, 2});
  auto edge_markers = new_array<std::int32_t>({ne});
  {
    auto w = edges.mutable_unchecked<2>();
    auto mk = edge_markers.mutable_unchecked<1>();
    for (py::ssize_t e = 0; e < ne; ++e) {
      const TetMesh::Edge& edge = m.edges[static_cast<std::size_t>(e)];
      w(e, 0) = edge.v[0];
      w(e, 1) = edge.v[1];
      const auto ps = static_cast<std::size_t>(edge.marker);
      mk(e) = edge.marker >= 0 && ps < plc.segments().size() && !plc.segments()[ps].box
                  ? plc.segments()[ps].marker
                  : -1;
    }
  }
  auto kinds = new_array<std::int8_t>({np});
  auto owner_dim = new_array<std::int8_t>({np});
  auto owner_id = new_array<std::int32_t>({np});
  auto point_markers = new_array<std::int32_t>({np});
  {
    auto k = kinds.mutable_unchecked<1>();
    auto od = owner_dim.mutable_unchecked<1>();
    auto oi = owner_id.mutable_unchecked<1>();
    auto pm = point_markers.mutable_unchecked<1>();
    for (py::ssize_t i = 0; i < np; ++i) {
      const auto v = static_cast<std::size_t>(i);
      k(i) = m.point_kind.empty() ? -1 : static_cast<std::int8_t>(m.point_kind[v]);
      od(i) = m.point_owner_dim.empty() ? -1 : m.point_owner_dim[v];
      oi(i) = m.point_owner_id.empty() ? -1 : m.point_owner_id[v];
      pm(i) = m.point_marker.empty() ? 0 : m.point_marker[v];
    }
  }
  d["points"] = points;
  d["tets"] = tets;
  d["tet_regions"] = tet_regions;
  d["boundary_faces"] = faces;
  d["boundary_markers"] = face_markers;
  d["boundary_face_ids"] = face_ids;
  d["edges"] = edges;
  d["edge_markers"] = edge_markers;
  d["point_kinds"] = kinds;
  d["point_owner_dim"] = owner_dim;
  d["point_owner_id"] = owner_id;
  d["point_markers"] = point_markers;
  return d;
}

}  // namespace sharpmesh::python
