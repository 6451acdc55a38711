#include "sharpmesh/modules/regions.hpp"

#include "sharpmesh/modules/conformity.hpp"
#include "sharpmesh/modules/log.hpp"
#include "sharpmesh/kernels/predicates.hpp"

#include <algorithm>
#include <array>
#include <climits>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

namespace sharpmesh {

namespace {

using Triple = std::array<Index, 3>;
using Quad = std::array<Index, 4>;

Quad sorted_tet(const Delaunay3& dt, Delaunay3::TetId t) {
  Quad q{dt.tet_vertex(t, 0), dt.tet_vertex(t, 1), dt.tet_vertex(t, 2), dt.tet_vertex(t, 3)};
  std::sort(q.begin(), q.end());
  return q;
}

Triple sorted_face(const Delaunay3& dt, Delaunay3::TetId t, int i) {
  Triple f{};
  int k = 0;
  for (int j = 0; j < 4; ++j)
    if (j != i) f[k++] = dt.tet_vertex(t, j);
  std::sort(f.begin(), f.end());
  return f;
}

int to_attribute(double a, const char* what, std::size_t index) {
  const double r = std::nearbyint(a);
  if (!std::isfinite(a) || r < double(INT_MIN) + 2 || r > double(INT_MAX) - 2) {
    logger()->warn("{} {}: attribute {} is not a representable integer; using 0", what, index, a);
    return 0;
  }
  if (r != a) logger()->warn("{} {}: attribute {} written as the integer {}", what, index, a, r);
  return static_cast<int>(r);
}

std::string point_text(const Vec3& p) {
  std::ostringstream os;
  os.precision(17);
  os << '(' << p.x() << ", " << p.y() << ", " << p.z() << ')';
  return os.str();
}

}  // namespace

namespace detail {

void tets_containing(const Delaunay3& dt, const Vec3& p, Delaunay3::VertexId hint,
                     std::vector<Delaunay3::TetId>& out) {
  out.clear();
  if (dt.dimension() < 3) return;
  if (hint != Delaunay3::kNoVertex && hint >= dt.num_vertices()) hint = Delaunay3::kNoVertex;
  const Delaunay3::Location loc = dt.locate(p, hint);
  auto add = [&](Delaunay3::TetId t) {
    if (t != Delaunay3::kNoTet && !dt.is_infinite(t)) out.push_back(t);
  };
  switch (loc.type) {
    case Delaunay3::LocateType::in_tet:
      add(loc.tet);
      break;
    case Delaunay3::LocateType::on_face:
      add(loc.tet);
      add(dt.tet_neighbor(loc.tet, loc.i));
      break;
    case Delaunay3::LocateType::on_edge: {
      const auto a = dt.tet_vertex(loc.tet, loc.i), b = dt.tet_vertex(loc.tet, loc.j);
      std::vector<Delaunay3::TetId> star;
      dt.incident_tets(a, star);
      for (auto t : star)
        if (dt.tet_index(t, b) >= 0) add(t);
      break;
    }
    case Delaunay3::LocateType::on_vertex: {
      std::vector<Delaunay3::TetId> star;
      dt.incident_tets(dt.tet_vertex(loc.tet, loc.i), star);
      for (auto t : star) add(t);
      break;
    }
    case Delaunay3::LocateType::outside_hull:
    case Delaunay3::LocateType::empty:
      break;
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
}

Index preferred_region(const Regions& regions, std::span<const Delaunay3::TetId> tets) {
  // Rank: interior non-hole regions (0) before holes (1) before the exterior (2); then by
  // region index.
  Index best = Regions::kNoRegion;
  int best_rank = 3;
  for (auto t : tets) {
    const Index r = regions.region_of_tet(t);
    if (r == Regions::kNoRegion) continue;
    const RegionInfo& info = regions.regions()[r];
    const int rank = info.exterior ? 2 : info.hole ? 1 : 0;
    if (rank < best_rank || (rank == best_rank && r < best)) {
      best = r;
      best_rank = rank;
    }
  }
  return best;
}

}  // namespace detail

std::vector<int> Regions::tet_attributes(const Delaunay3& dt) const {
  std::vector<int> out;
  out.reserve(dt.num_finite_tets());
  dt.for_each_finite_tet([&](Delaunay3::TetId t) {
    const Index r = region_of_tet(t);
    out.push_back(r == kNoRegion ? 0 : regions_[r].attribute);
  });
  return out;
}

bool Regions::encloses_volume() const {
  return std::any_of(regions_.begin(), regions_.end(),
                     [](const RegionInfo& r) { return !r.dropped(); });
}

std::size_t Regions::num_dropped_tets() const {
  std::size_t n = 0;
  for (const RegionInfo& r : regions_)
    if (r.dropped()) n += r.num_tets;
  return n;
}

Regions compute_regions(const MeshStore& store,
                        std::span<const MeshTriangleOnFace> face_triangles) {
  return Regions::compute(store, face_triangles, {});
}

Regions Regions::compute(const MeshStore& store, std::span<const MeshTriangleOnFace> face_triangles,
                         std::span<const char> excluded) {
  const Delaunay3& dt = store.delaunay();
  auto is_excluded = [&](Delaunay3::TetId t) { return !excluded.empty() && excluded[t]; };
  const Plc& plc = store.plc();

  // Triangles on input faces block the fill.
  std::vector<Triple> blocking;
  blocking.reserve(face_triangles.size());
  for (const MeshTriangleOnFace& f : face_triangles) {
    Triple v = f.v;
    std::sort(v.begin(), v.end());
    blocking.push_back(v);
  }
  std::sort(blocking.begin(), blocking.end());
  blocking.erase(std::unique(blocking.begin(), blocking.end()), blocking.end());
  auto blocked = [&](const Triple& f) {
    return std::binary_search(blocking.begin(), blocking.end(), f);
  };

  // Flood fill into components (in tet-id order; renumbered canonically below).
  struct Component {
    Quad key{};  // smallest sorted tet
    bool exterior = false;
    std::size_t tets = 0;
  };
  std::vector<Component> comps;
  constexpr Index kUnset = Regions::kNoRegion;
  std::vector<Index> comp_of(dt.num_tet_slots(), kUnset);
  std::vector<Delaunay3::TetId> stack;
  dt.for_each_finite_tet([&](Delaunay3::TetId seed) {
    if (comp_of[seed] != kUnset || is_excluded(seed)) return;
    const Index c = static_cast<Index>(comps.size());
    Component comp;
    comp.key = sorted_tet(dt, seed);
    comp_of[seed] = c;
    stack.assign(1, seed);
    while (!stack.empty()) {
      const Delaunay3::TetId t = stack.back();
      stack.pop_back();
      ++comp.tets;
      comp.key = std::min(comp.key, sorted_tet(dt, t));
      for (int i = 0; i < 4; ++i) {
        const Delaunay3::TetId u = dt.tet_neighbor(t, i);
        if (dt.is_infinite(u)) {
          comp.exterior = true;
          continue;
        }
        if (comp_of[u] != kUnset || is_excluded(u)) continue;
        if (blocked(sorted_face(dt, t, i))) continue;
        comp_of[u] = c;
        stack.push_back(u);
      }
    }
    comps.push_back(comp);
  });

  // Canonical order: exterior components first, then by smallest tet.
  std::vector<Index> order(comps.size());
  for (Index i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](Index a, Index b) {
    if (comps[a].exterior != comps[b].exterior) return comps[a].exterior;
    return comps[a].key < comps[b].key;
  });
  std::vector<Index> rank(comps.size());
  for (Index i = 0; i < order.size(); ++i) rank[order[i]] = i;

  Regions out;
  out.regions_.resize(comps.size());
  for (Index i = 0; i < order.size(); ++i) {
    out.regions_[i].exterior = comps[order[i]].exterior;
    out.regions_[i].num_tets = comps[order[i]].tets;
  }
  out.tet_region_.assign(dt.num_tet_slots(), Regions::kNoRegion);
  for (std::size_t t = 0; t < comp_of.size(); ++t)
    if (comp_of[t] != kUnset) out.tet_region_[t] = rank[comp_of[t]];

  // Hole points, then region points.
  std::vector<Delaunay3::TetId> tets;
  // Points outside the input's bounding box were reported by Plc::build already.
  auto locate = [&](const Vec3& p, const char* what, std::size_t k) -> Index {
    detail::tets_containing(dt, p, Delaunay3::kNoVertex, tets);
    if (tets.empty()) {
      if (!plc.outside_input_box(p))
        logger()->warn("{}: {} {} at {} lies outside the enclosing box; ignored", plc.source(),
                       what, k, point_text(plc.to_input(p)));
      return Regions::kNoRegion;
    }
    const Index r = detail::preferred_region(out, tets);
    if (r == Regions::kNoRegion) {  // only in tets left out (RegionLocator's boundary tets)
      logger()->debug("{}: {} {} at {} lies in boundary tets only; ignored", plc.source(), what, k,
                      point_text(plc.to_input(p)));
      return r;
    }
    for (auto t : tets)
      if (out.region_of_tet(t) != r) {
        logger()->warn(
            "{}: {} {} at {} lies on an input face between regions; taken to be in region {}",
            plc.source(), what, k, point_text(plc.to_input(p)), r);
        break;
      }
    return r;
  };
  const auto holes = plc.volume_holes();
  for (std::size_t k = 0; k < holes.size(); ++k) {
    const Index r = locate(holes[k], "hole point", k);
    if (r == Regions::kNoRegion) continue;
    if (out.regions_[r].exterior) {
      if (!plc.outside_input_box(holes[k])) {
        const int line = plc.volume_hole_line(k);
        logger()->warn("{}{}: volume hole {} at {} lies in the exterior region (connected to the "
                       "enclosing box); ignored",
                       plc.source(), line > 0 ? ":" + std::to_string(line) : std::string(), k + 1,
                       point_text(plc.to_input(holes[k])));
      }
      continue;
    }
    out.regions_[r].hole = true;
  }
  const auto points = plc.regions();
  int min_attr = 0, max_attr = 0;
  std::vector<int> attrs(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    attrs[k] = to_attribute(points[k].attribute, "region point", k);
    min_attr = std::min(min_attr, attrs[k]);
    max_attr = std::max(max_attr, attrs[k]);
  }
  for (std::size_t k = 0; k < points.size(); ++k) {
    const Index r = locate(points[k].point, "region point", k);
    if (r == Regions::kNoRegion) continue;
    RegionInfo& info = out.regions_[r];
    if (info.hole) {
      logger()->warn("{}: region point {} lies in a hole; the hole wins", plc.source(), k);
      continue;
    }
    if (info.region_point != kNoIndex) {
      if (attrs[info.region_point] != attrs[k])
        logger()->warn(
            "{}: region points {} and {} lie in the same region with attributes {} and {}; "
            "using {}",
            plc.source(), info.region_point, k, attrs[info.region_point], attrs[k],
            attrs[info.region_point]);
      continue;
    }
    info.region_point = static_cast<Index>(k);
  }
  const int hole_attr = min_attr - 1;
  int next = max_attr + 1;
  for (RegionInfo& info : out.regions_) {
    if (info.hole)
      info.attribute = hole_attr;
    else if (info.region_point != kNoIndex)
      info.attribute = attrs[info.region_point];
    else if (info.exterior)
      info.attribute = 0;
    else
      info.attribute = next++;
  }
  return out;
}

std::vector<char> Regions::dropped_tet_flags(const Delaunay3& dt) const {
  std::vector<char> flags(dt.num_tet_slots(), 0);
  dt.for_each_finite_tet([&](Delaunay3::TetId t) {
    const Index r = region_of_tet(t);
    flags[t] = r != kNoRegion && regions_[r].dropped() ? 1 : 0;
  });
  return flags;
}

Regions compute_regions(const MeshStore& store) {
  const std::vector<MeshTriangleOnFace> faces = mesh_face_triangles(store);
  return compute_regions(store, faces);
}

namespace {

// Closed segment s0-s1 meets closed triangle abc (a coplanar pair counts as meeting when
// their bounding boxes overlap: conservative).
bool segment_meets_triangle(const double* s0, const double* s1, const double* a, const double* b,
                            const double* c) {
  const Sign o0 = orient3d(a, b, c, s0), o1 = orient3d(a, b, c, s1);
  if (o0 == o1 && o0 != Sign::zero) return false;
  if (o0 == Sign::zero && o1 == Sign::zero) {
    for (int k = 0; k < 3; ++k) {
      const double lo = std::min({a[k], b[k], c[k]}), hi = std::max({a[k], b[k], c[k]});
      if (std::max(s0[k], s1[k]) < lo || std::min(s0[k], s1[k]) > hi) return false;
    }
    return true;
  }
  const Sign e0 = orient3d(s0, s1, a, b), e1 = orient3d(s0, s1, b, c), e2 = orient3d(s0, s1, c, a);
  const bool nonneg = e0 != Sign::negative && e1 != Sign::negative && e2 != Sign::negative;
  const bool nonpos = e0 != Sign::positive && e1 != Sign::positive && e2 != Sign::positive;
  return nonneg || nonpos;
}

// p in the closed tet abcd (orient3d(a,b,c,d) > 0).
bool point_in_tet(const double* p, const double* a, const double* b, const double* c,
                  const double* d) {
  return orient3d(p, b, c, d) != Sign::negative && orient3d(a, p, c, d) != Sign::negative &&
         orient3d(a, b, p, d) != Sign::negative && orient3d(a, b, c, p) != Sign::negative;
}

// Closed tet t (vertices v, orient3d > 0) meets closed triangle tri: a triangle vertex in
// the tet, a triangle edge through a tet face, or a tet edge through the triangle.
bool tet_meets_triangle(const std::array<const double*, 4>& v,
                        const std::array<const double*, 3>& tri) {
  for (const double* p : tri)
    if (point_in_tet(p, v[0], v[1], v[2], v[3])) return true;
  static constexpr int kFace[4][3] = {{1, 2, 3}, {0, 2, 3}, {0, 1, 3}, {0, 1, 2}};
  for (int e = 0; e < 3; ++e)
    for (const auto& f : kFace)
      if (segment_meets_triangle(tri[e], tri[(e + 1) % 3], v[f[0]], v[f[1]], v[f[2]])) return true;
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j)
      if (segment_meets_triangle(v[i], v[j], tri[0], tri[1], tri[2])) return true;
  return false;
}

}  // namespace

std::vector<char> tets_touching_input_faces(const MeshStore& store) {
  const Delaunay3& dt = store.delaunay();
  const Plc& plc = store.plc();
  std::vector<char> out(dt.num_tet_slots(), 0);
  std::vector<std::array<Index, 3>> tris;
  for (Index f = 0; f < plc.num_faces(); ++f)
    if (!plc.face(f).box)
      for (const auto& t : plc.face_triangles(f)) tris.push_back(t);
  if (tris.empty()) return out;

  // A uniform grid over the box; each triangle in the cells its bounding box overlaps.
  const Vec3 lo = plc.box_lo(), hi = plc.box_hi();
  const int k = std::clamp(static_cast<int>(std::cbrt(double(tris.size())) * 2), 1, 64);
  const Vec3 cell = ((hi - lo) / k).cwiseMax(Vec3::Constant(1e-300));
  auto cell_range = [&](Vec3 a, Vec3 b, std::array<int, 3>& c0, std::array<int, 3>& c1) {
    for (int i = 0; i < 3; ++i) {
      c0[i] = std::clamp(static_cast<int>(std::floor((a[i] - lo[i]) / cell[i])), 0, k - 1);
      c1[i] = std::clamp(static_cast<int>(std::floor((b[i] - lo[i]) / cell[i])), 0, k - 1);
    }
  };
  std::vector<std::vector<Index>> grid(static_cast<std::size_t>(k) * k * k);
  auto cell_id = [&](int x, int y, int z) { return (static_cast<std::size_t>(z) * k + y) * k + x; };
  for (Index i = 0; i < tris.size(); ++i) {
    const Vec3 a = plc.point(tris[i][0]), b = plc.point(tris[i][1]), c = plc.point(tris[i][2]);
    std::array<int, 3> c0{}, c1{};
    cell_range(a.cwiseMin(b).cwiseMin(c), a.cwiseMax(b).cwiseMax(c), c0, c1);
    for (int z = c0[2]; z <= c1[2]; ++z)
      for (int y = c0[1]; y <= c1[1]; ++y)
        for (int x = c0[0]; x <= c1[0]; ++x) grid[cell_id(x, y, z)].push_back(i);
  }
  std::vector<std::uint32_t> stamp(tris.size(), 0);
  std::uint32_t now = 0;
  dt.for_each_finite_tet([&](Delaunay3::TetId t) {
    std::array<const double*, 4> v{};
    Vec3 a = dt.point(dt.tet_vertex(t, 0)), b = a;
    for (int i = 0; i < 4; ++i) {
      v[i] = dt.point_data(dt.tet_vertex(t, i));
      const Vec3 p = dt.point(dt.tet_vertex(t, i));
      a = a.cwiseMin(p);
      b = b.cwiseMax(p);
    }
    std::array<int, 3> c0{}, c1{};
    cell_range(a, b, c0, c1);
    ++now;
    for (int z = c0[2]; z <= c1[2]; ++z)
      for (int y = c0[1]; y <= c1[1]; ++y)
        for (int x = c0[0]; x <= c1[0]; ++x)
          for (Index i : grid[cell_id(x, y, z)]) {
            if (stamp[i] == now) continue;
            stamp[i] = now;
            const std::array<const double*, 3> tri{plc.point(tris[i][0]).data(),
                                                   plc.point(tris[i][1]).data(),
                                                   plc.point(tris[i][2]).data()};
            // Bounding boxes first (exact comparisons of the coordinates).
            bool apart = false;
            for (int d = 0; d < 3 && !apart; ++d)
              apart = std::min({tri[0][d], tri[1][d], tri[2][d]}) > b[d] ||
                      std::max({tri[0][d], tri[1][d], tri[2][d]}) < a[d];
            if (!apart && tet_meets_triangle(v, tri)) {
              out[t] = 1;
              return;
            }
          }
  });
  return out;
}

RegionLocator::RegionLocator(const MeshStore& store) : mesh_(store.delaunay()) {
  const std::vector<MeshTriangleOnFace> faces = mesh_face_triangles(store);
  ConformityOptions co;
  co.check_mesh_validity = false;  // the store keeps its mesh valid; faces and subsegments decide
  conforming_ = check_conformity(store, faces, co).conforms();
  if (conforming_) {
    regions_ = Regions::compute(store, faces, {});
  } else {
    const std::vector<char> boundary = tets_touching_input_faces(store);
    regions_ = Regions::compute(store, faces, boundary);
  }
}

int RegionLocator::region_of(const Vec3& p, Index hint) const {
  thread_local std::vector<Delaunay3::TetId> tets;
  detail::tets_containing(mesh_, p, hint == kNoIndex ? Delaunay3::kNoVertex : hint, tets);
  if (tets.empty()) return -1;
  const Index r = detail::preferred_region(regions_, tets);
  return r == Regions::kNoRegion ? kBoundary : static_cast<int>(r);
}

std::optional<bool> RegionLocator::tet_is_exterior(Delaunay3::TetId t,
                                                   const std::array<Index, 4>& sorted) const {
  if (t >= mesh_.num_tet_slots() || !mesh_.is_alive(t) || mesh_.is_infinite(t)) return std::nullopt;
  std::array<Index, 4> v;
  for (int i = 0; i < 4; ++i) v[i] = mesh_.tet_vertex(t, i);
  std::sort(v.begin(), v.end());
  if (v != sorted) return std::nullopt;
  const Index r = regions_.region_of_tet(t);
  return r != Regions::kNoRegion && regions_.regions()[r].dropped();
}

bool RegionLocator::is_exterior(const Vec3& p, Index hint) const {
  thread_local std::vector<Delaunay3::TetId> tets;
  detail::tets_containing(mesh_, p, hint == kNoIndex ? Delaunay3::kNoVertex : hint, tets);
  if (tets.empty()) return true;
  for (auto t : tets) {
    const Index r = regions_.region_of_tet(t);
    if (r == Regions::kNoRegion || !regions_.regions()[r].dropped()) return false;
  }
  return true;
}

}  // namespace sharpmesh
