#include "modules/regions.hpp"

#include "modules/log.hpp"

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
    case Delaunay3::LocateType::in_tet: add(loc.tet); break;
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
    case Delaunay3::LocateType::empty: break;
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
  return std::any_of(regions_.begin(), regions_.end(), [](const RegionInfo& r) { return !r.dropped(); });
}

std::size_t Regions::num_dropped_tets() const {
  std::size_t n = 0;
  for (const RegionInfo& r : regions_)
    if (r.dropped()) n += r.num_tets;
  return n;
}

Regions compute_regions(const MeshStore& store, std::span<const MeshTriangleOnFace> face_triangles) {
  const Delaunay3& dt = store.delaunay();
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
  auto blocked = [&](const Triple& f) { return std::binary_search(blocking.begin(), blocking.end(), f); };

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
    if (comp_of[seed] != kUnset) return;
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
        if (comp_of[u] != kUnset) continue;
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
  auto locate = [&](const Vec3& p, const char* what, std::size_t k) -> Index {
    detail::tets_containing(dt, p, Delaunay3::kNoVertex, tets);
    if (tets.empty()) {
      logger()->warn("{}: {} {} at {} lies outside the enclosing box; ignored", plc.source(), what,
                     k, point_text(p));
      return Regions::kNoRegion;
    }
    const Index r = detail::preferred_region(out, tets);
    for (auto t : tets)
      if (out.region_of_tet(t) != r) {
        logger()->warn("{}: {} {} at {} lies on an input face between regions; taken to be in region {}",
                       plc.source(), what, k, point_text(p), r);
        break;
      }
    return r;
  };
  const auto holes = plc.volume_holes();
  for (std::size_t k = 0; k < holes.size(); ++k) {
    const Index r = locate(holes[k], "hole point", k);
    if (r == Regions::kNoRegion) continue;
    if (out.regions_[r].exterior) {
      logger()->warn("{}: hole point {} at {} lies in the exterior region; ignored", plc.source(), k,
                     point_text(holes[k]));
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
        logger()->warn("{}: region points {} and {} lie in the same region with attributes {} and {}; "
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
    if (info.hole) info.attribute = hole_attr;
    else if (info.region_point != kNoIndex) info.attribute = attrs[info.region_point];
    else if (info.exterior) info.attribute = 0;
    else info.attribute = next++;
  }
  return out;
}

Regions compute_regions(const MeshStore& store) {
  const std::vector<MeshTriangleOnFace> faces = mesh_face_triangles(store);
  return compute_regions(store, faces);
}

RegionLocator::RegionLocator(const MeshStore& store) : RegionLocator(store, compute_regions(store)) {}

RegionLocator::RegionLocator(const MeshStore& store, Regions regions)
    : mesh_(store.delaunay()), regions_(std::move(regions)) {}

int RegionLocator::region_of(const Vec3& p, Index hint) const {
  thread_local std::vector<Delaunay3::TetId> tets;
  detail::tets_containing(mesh_, p, hint == kNoIndex ? Delaunay3::kNoVertex : hint, tets);
  const Index r = detail::preferred_region(regions_, tets);
  return r == Regions::kNoRegion ? -1 : static_cast<int>(r);
}

bool RegionLocator::is_exterior(const Vec3& p, Index hint) const {
  const int r = region_of(p, hint);
  return r < 0 || regions_.regions()[static_cast<std::size_t>(r)].dropped();
}

}  // namespace sharpmesh
