#include "sharpmesh/io/mesh_check.hpp"

#include "sharpmesh/io/detail/mesh_check_geometry.hpp"
#include "sharpmesh/kernels/constructions.hpp"
#include "sharpmesh/kernels/predicates.hpp"

#include <Eigen/Geometry>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string_view>
#include <utility>

namespace sharpmesh {
namespace {

constexpr std::uint32_t kNone = ~std::uint32_t(0);
constexpr double kPi = 3.14159265358979323846;

using detail::check::BoxGrid;
using detail::check::coplanar_triangles_overlap;
using detail::check::kFaceOut;
using detail::check::kTetEdges;
using detail::check::segment_crosses_triangle;
using detail::check::TetCorners;
using detail::check::tet_side;
using detail::check::triangle_meets_open_tet;

using Tri = std::array<std::uint32_t, 3>;

void add(CheckCount& c, std::vector<std::int64_t> ids, std::size_t max) {
  ++c.count;
  if (c.first.size() < max) c.first.push_back(std::move(ids));
}

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t(a) << 32) | b;
}
std::uint32_t key_lo(std::uint64_t k) { return static_cast<std::uint32_t>(k >> 32); }
std::uint32_t key_hi(std::uint64_t k) { return static_cast<std::uint32_t>(k); }

Tri sorted(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  if (a > b) std::swap(a, b);
  if (b > c) std::swap(b, c);
  if (a > b) std::swap(a, b);
  return {a, b, c};
}

struct DisjointSets {
  std::vector<std::uint32_t> parent;
  explicit DisjointSets(std::size_t n) : parent(n) {
    std::iota(parent.begin(), parent.end(), std::uint32_t(0));
  }
  std::uint32_t find(std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(std::uint32_t a, std::uint32_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// A PLC face's geometry for the on-face and crossing tests: its triangles (input
// coordinates) and a uniform grid over their 2D bounding boxes in the face's frame.
class FaceGeometry {
 public:
  FaceGeometry(const Plc& plc, Index f, double tol) {
    const PlcFace& face = plc.face(f);
    origin_ = face.origin;
    u_ = face.u;
    v_ = face.v;
    normal_ = face.normal;
    const auto tris = plc.face_triangles(f);
    // A face accepted as planar within the input's planarity tolerance is a band of
    // width w along its normal: its triangles follow its vertices, while a mesher puts
    // Steiner points on one plane in that band, up to w off the triangles. The face's
    // own w is added to the rounding tolerance (0 for an exactly planar face).
    {
      double hmin = std::numeric_limits<double>::infinity(), hmax = -hmin;
      for (const auto& t : tris)
        for (int k = 0; k < 3; ++k) {
          const double h = height(plc.point(t[k]));
          hmin = std::min(hmin, h);
          hmax = std::max(hmax, h);
        }
      if (hmax > hmin) tol += hmax - hmin;
    }
    tol_ = tol;
    lo_ = Vec3::Constant(std::numeric_limits<double>::infinity());
    hi_ = -lo_;
    Vec2 lo2 = Vec2::Constant(std::numeric_limits<double>::infinity()), hi2 = -lo2;
    slack_ = 0;
    for (const auto& t : tris) {
      std::array<Vec3, 3> c;
      std::array<Vec2, 3> q;
      for (int k = 0; k < 3; ++k) {
        const Vec3& p = plc.point(t[k]);
        c[k] = p;
        lo_ = lo_.cwiseMin(p);
        hi_ = hi_.cwiseMax(p);
        q[k] = local(p);
        slack_ = std::max(slack_, std::abs(height(p)));
      }
      corners_.push_back(c);
      const Vec2 tlo = q[0].cwiseMin(q[1]).cwiseMin(q[2]) - Vec2::Constant(tol);
      const Vec2 thi = q[0].cwiseMax(q[1]).cwiseMax(q[2]) + Vec2::Constant(tol);
      box2_.push_back({tlo, thi});
      lo2 = lo2.cwiseMin(tlo);
      hi2 = hi2.cwiseMax(thi);
      tri_area_.push_back(
          0.5 * (plc.point(t[1]) - plc.point(t[0])).cross(plc.point(t[2]) - plc.point(t[0])).norm());
      area_ += tri_area_.back();
    }
    lo_ -= Vec3::Constant(tol);
    hi_ += Vec3::Constant(tol);
    slack_ += 2 * tol;
    // Grid of about one triangle per cell.
    const std::size_t n = corners_.size();
    grid_ = std::clamp(static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n)))), 1, 512);
    glo_ = lo2;
    const Vec2 ext = (hi2 - lo2).cwiseMax(Vec2::Constant(std::numeric_limits<double>::min()));
    cell_ = ext / grid_;
    std::vector<std::uint32_t> count(static_cast<std::size_t>(grid_) * grid_ + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {
      for (std::size_t i = 0; i < n; ++i) {
        const auto [x0, x1, y0, y1] = cells(box2_[i][0], box2_[i][1]);
        for (int y = y0; y <= y1; ++y)
          for (int x = x0; x <= x1; ++x) {
            const std::size_t cell = static_cast<std::size_t>(y) * grid_ + x;
            if (pass == 0) ++count[cell + 1];
            else cell_tri_[offset_[cell] + count[cell]++] = static_cast<std::uint32_t>(i);
          }
      }
      if (pass == 0) {
        offset_.assign(count.begin(), count.end());
        std::partial_sum(offset_.begin(), offset_.end(), offset_.begin());
        cell_tri_.resize(offset_.back());
        std::fill(count.begin(), count.end(), 0);
      }
    }
    seen_.assign(n, 0);
  }

  double area() const { return area_; }
  std::size_t size() const { return corners_.size(); }
  double triangle_area(std::size_t i) const { return tri_area_[i]; }
  // A point of triangle i (rounded), away from its edges.
  Vec3 inner_point(std::size_t i) const {
    return (corners_[i][0] + corners_[i][1] + corners_[i][2]) / 3;
  }

  // The face's triangle nearest to p among those within the tolerance; -1 if none.
  int locate(const Vec3& p) {
    if ((p.array() < lo_.array()).any() || (p.array() > hi_.array()).any()) return -1;
    const Vec2 q = local(p);
    int best = -1;
    double dbest = tol_;
    for_candidates(q, q, [&](std::uint32_t i) {
      const auto& c = corners_[i];
      const double d = distance_point_triangle(p, c[0], c[1], c[2]);
      if (d <= dbest) best = static_cast<int>(i), dbest = d;
      return false;
    });
    return best;
  }

  // Within the tolerance of the face (its triangles).
  bool contains(const Vec3& p) {
    if ((p.array() < lo_.array()).any() || (p.array() > hi_.array()).any()) return false;
    const Vec2 q = local(p);
    bool found = false;
    for_candidates(q, q, [&](std::uint32_t i) {
      const auto& c = corners_[i];
      found = distance_point_triangle(p, c[0], c[1], c[2]) <= tol_;
      return found;
    });
    return found;
  }

  // Exactly: does segment pq cross the face (its closed triangles), p and q strictly on
  // opposite sides of the triangle crossed?
  bool crossed_by(const Vec3& p, const Vec3& q) {
    const Vec2 a = local(p), b = local(q);
    bool found = false;
    for_candidates(a.cwiseMin(b), a.cwiseMax(b), [&](std::uint32_t i) {
      const auto& c = corners_[i];
      found = segment_crosses_triangle(p.data(), q.data(), c[0].data(), c[1].data(), c[2].data());
      return found;
    });
    return found;
  }

  // Can the tet with these corners meet the face (conservative)?
  bool may_meet(const std::array<const Vec3*, 4>& t) const {
    Vec3 lo = *t[0], hi = *t[0];
    double hmin = height(*t[0]), hmax = hmin;
    for (int k = 1; k < 4; ++k) {
      lo = lo.cwiseMin(*t[k]);
      hi = hi.cwiseMax(*t[k]);
      const double h = height(*t[k]);
      hmin = std::min(hmin, h);
      hmax = std::max(hmax, h);
    }
    if ((hi.array() < lo_.array()).any() || (lo.array() > hi_.array()).any()) return false;
    return hmin <= slack_ && hmax >= -slack_;
  }

 private:
  Vec2 local(const Vec3& p) const {
    const Vec3 d = p - origin_;
    return {d.dot(u_), d.dot(v_)};
  }
  double height(const Vec3& p) const { return (p - origin_).dot(normal_); }

  std::array<int, 4> cells(const Vec2& lo, const Vec2& hi) const {
    auto cell = [&](double x, double o, double w) {
      const double c = std::floor((x - o) / w);
      if (!(c > 0)) return 0;  // also NaN
      return c >= grid_ - 1 ? grid_ - 1 : static_cast<int>(c);
    };
    return {cell(lo.x(), glo_.x(), cell_.x()), cell(hi.x(), glo_.x(), cell_.x()),
            cell(lo.y(), glo_.y(), cell_.y()), cell(hi.y(), glo_.y(), cell_.y())};
  }

  // Calls visit(triangle) for every triangle whose box meets [lo, hi], once each, until
  // visit returns true.
  template <class Visit>
  void for_candidates(const Vec2& lo, const Vec2& hi, Visit&& visit) {
    if (corners_.empty()) return;
    if (++stamp_ == 0) {
      std::fill(seen_.begin(), seen_.end(), 0);
      stamp_ = 1;
    }
    const auto [x0, x1, y0, y1] = cells(lo, hi);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const std::size_t cell = static_cast<std::size_t>(y) * grid_ + x;
        for (std::uint32_t k = offset_[cell]; k < offset_[cell + 1]; ++k) {
          const std::uint32_t i = cell_tri_[k];
          if (seen_[i] == stamp_) continue;
          seen_[i] = stamp_;
          const auto& b = box2_[i];
          if ((hi.array() < b[0].array()).any() || (lo.array() > b[1].array()).any()) continue;
          if (visit(i)) return;
        }
      }
  }

  double tol_;
  Vec3 origin_, u_, v_, normal_;
  Vec3 lo_, hi_;
  double slack_ = 0, area_ = 0;
  std::vector<std::array<Vec3, 3>> corners_;
  std::vector<double> tri_area_;
  std::vector<std::array<Vec2, 2>> box2_;
  int grid_ = 1;
  Vec2 glo_, cell_;
  std::vector<std::uint32_t> offset_, cell_tri_;
  std::vector<std::uint32_t> seen_;
  std::uint32_t stamp_ = 0;
};

// Runs fn(begin, end, out) over [0, n) in fixed chunks, in parallel, and returns the
// chunks' outputs in order (so the report's first offenders do not depend on the thread
// count).
template <class Out, class Fn>
std::vector<Out> in_chunks(std::size_t n, std::size_t chunk, Fn&& fn) {
  const std::size_t chunks = (n + chunk - 1) / chunk;
  std::vector<Out> out(chunks);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks), [&](const auto& r) {
    for (std::size_t c = r.begin(); c != r.end(); ++c)
      fn(c * chunk, std::min(n, (c + 1) * chunk), out[c]);
  });
  return out;
}

class Checker {
 public:
  Checker(const Plc& plc, const TetMesh& mesh, const CheckOptions& options)
      : plc_(plc), mesh_(mesh), o_(options), nv_(mesh.points.size()), nt_(mesh.tets.size()) {}

  CheckReport run() {
    r_.num_vertices = nv_;
    r_.num_tets = nt_;
    r_.num_plc_vertices = plc_.num_points();
    r_.num_plc_segments = plc_.num_segments();
    r_.num_plc_faces = plc_.num_faces();
    const Vec3 diag = plc_.input_hi() - plc_.input_lo();
    const double scale = std::max(diag.norm(), std::max(plc_.input_lo().cwiseAbs().maxCoeff(),
                                                        plc_.input_hi().cwiseAbs().maxCoeff()));
    tol_ = o_.relative_tolerance * scale;
    r_.tolerance = tol_;
    r_.quality.kappa = o_.kappa;

    classify_vertices();
    check_tets();
    build_triangles();
    tet_components();
    check_boundary();
    choose_mode();
    if (domain_) {
      build_tet_grid();
      check_boundary_overlaps();
      check_domain_cover();
    } else {
      check_cover();
    }
    report_missing_vertices();
    build_edges();
    check_segments();
    check_faces();
    check_listed();
    if (domain_) {
      count_regions();
      check_boundary_on_faces();
      check_holes();
    }
    if (domain_ || o_.empty_spheres_in_hull) check_empty_spheres();
    quality();

    auto& a = r_.triangulation;
    const bool common = nt_ > 0 && a.inverted_tets.count == 0 && a.flat_tets.count == 0 &&
                        a.overshared_triangles.count == 0 && a.same_side_triangles.count == 0 &&
                        a.unused_vertices.count == 0 && a.duplicate_vertices.count == 0 &&
                        a.cover_count == 1;
    if (domain_)
      a.passed = common && a.open_boundary_edges.count == a.pinched_boundary_edges.count &&
                 a.boundary_off_faces.count == 0 && a.boundary_overlaps.count == 0 &&
                 a.filled_holes.count == 0 && a.cavities_without_holes.count == 0;
    else
      a.passed = common && a.open_boundary_edges.count == 0 &&
                 a.nonmanifold_boundary_vertices.count == 0 && a.reflex_boundary_edges.count == 0 &&
                 a.nonconvex_boundary_vertices.count == 0 && a.tet_components == 1 &&
                 a.boundary_components == 1;
    r_.delaunay.passed = r_.delaunay.violations.count == 0 && r_.delaunay.sphere_violations.count == 0;
    auto& c = r_.conformity;
    c.passed = c.missing_vertices.count == 0 && c.broken_segments.count == 0 &&
               c.uncovered_faces.count == 0 && c.crossing_edges.count == 0 &&
               c.flat_tets_on_faces.count == 0 &&
               c.unlisted_faces.count == 0 && c.unlisted_edges.count == 0;
    return std::move(r_);
  }

 private:
  const double* pt(std::uint32_t v) const { return mesh_.points[v].data(); }
  const Vec3& P(std::uint32_t v) const { return mesh_.points[v]; }
  std::int64_t id(std::uint32_t v) const { return static_cast<std::int64_t>(v) + o_.id_base; }
  std::int64_t tid(std::uint32_t t) const { return static_cast<std::int64_t>(t) + o_.id_base; }
  std::size_t ex() const { return o_.max_examples; }
  TetCorners corners(std::uint32_t t) const {
    const auto& v = mesh_.tets[t];
    return {pt(v[0]), pt(v[1]), pt(v[2]), pt(v[3])};
  }

  // Duplicate coordinates, and the map between PLC points and mesh vertices (exact
  // coordinates).
  void classify_vertices() {
    std::vector<std::uint32_t> order(nv_);
    std::iota(order.begin(), order.end(), std::uint32_t(0));
    const auto coord_less = [](const Vec3& p, const Vec3& q) {
      if (p.x() != q.x()) return p.x() < q.x();
      if (p.y() != q.y()) return p.y() < q.y();
      return p.z() < q.z();
    };
    tbb::parallel_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
      if (coord_less(P(a), P(b))) return true;
      if (coord_less(P(b), P(a))) return false;
      return a < b;
    });
    for (std::size_t i = 1; i < nv_; ++i)
      if (P(order[i - 1]) == P(order[i]))
        add(r_.triangulation.duplicate_vertices, {id(order[i - 1]), id(order[i])}, ex());
    mesh_input_.assign(nv_, kNone);
    plc_to_mesh_.assign(plc_.num_points(), kNone);
    for (Index i = 0; i < plc_.num_points(); ++i) {
      const Vec3& p = plc_.point(i);
      const auto it = std::lower_bound(order.begin(), order.end(), p,
                                       [&](std::uint32_t v, const Vec3& q) { return coord_less(P(v), q); });
      if (it != order.end() && P(*it) == p) {
        plc_to_mesh_[i] = *it;
        mesh_input_[*it] = i;
      } else {
        missing_plc_.push_back(i);
      }
    }
  }

  // A PLC vertex that is no mesh vertex is missing; for a domain only when it lies in
  // the meshed region (in a closed tet, exactly).
  void report_missing_vertices() {
    for (const Index i : missing_plc_) {
      if (domain_ && !in_closed_domain(plc_.point(i)))
        add(r_.conformity.outside_vertices, {static_cast<std::int64_t>(i)}, ex());
      else
        add(r_.conformity.missing_vertices, {static_cast<std::int64_t>(i)}, ex());
    }
  }

  void check_tets() {
    good_.assign(nt_, 0);
    std::vector<char> used(nv_, 0);
    auto& a = r_.triangulation;
    for (std::uint32_t t = 0; t < nt_; ++t) {
      const auto& v = mesh_.tets[t];
      const Sign s = orient3d(pt(v[0]), pt(v[1]), pt(v[2]), pt(v[3]));
      if (s == Sign::negative) good_[t] = 1;
      else if (s == Sign::positive) add(a.inverted_tets, {tid(t)}, ex());
      else add(a.flat_tets, {tid(t)}, ex());
      a.volume += (P(v[1]) - P(v[0])).dot((P(v[2]) - P(v[0])).cross(P(v[3]) - P(v[0]))) / 6;
      for (auto w : v) used[w] = 1;
    }
    for (std::uint32_t v = 0; v < nv_; ++v)
      if (!used[v]) add(a.unused_vertices, {id(v)}, ex());
  }

  // Every triangle of every tet, grouped: boundary (one tet), interior (two: opposite
  // sides, local Delaunay), overshared (more).
  void build_triangles() {
    struct Rec {
      Tri v;
      std::uint32_t tf;  // tet * 4 + the local vertex opposite the triangle
    };
    std::vector<Rec> recs;
    recs.reserve(4 * nt_);
    for (std::uint32_t t = 0; t < nt_; ++t) {
      const auto& v = mesh_.tets[t];
      for (int k = 0; k < 4; ++k) {
        const auto& f = kFaceOut[k];
        recs.push_back({sorted(v[f[0]], v[f[1]], v[f[2]]), 4 * t + static_cast<std::uint32_t>(k)});
      }
    }
    tbb::parallel_sort(recs.begin(), recs.end(), [](const Rec& x, const Rec& y) {
      return x.v != y.v ? x.v < y.v : x.tf < y.tf;
    });
    nb_.assign(4 * nt_, kNone);
    auto& a = r_.triangulation;
    auto& d = r_.delaunay;
    for (std::size_t i = 0, j = 0; i < recs.size(); i = j) {
      j = i + 1;
      while (j < recs.size() && recs[j].v == recs[i].v) ++j;
      const Tri& tri = recs[i].v;
      const auto index = static_cast<std::uint32_t>(tris_.size());
      tris_.push_back(tri);
      if (j - i == 1) {
        boundary_.push_back(recs[i].tf);
        boundary_tri_.push_back(index);
        continue;
      }
      const auto tri_ids = [&] { return std::vector<std::int64_t>{id(tri[0]), id(tri[1]), id(tri[2])}; };
      if (j - i > 2) {
        add(a.overshared_triangles, tri_ids(), ex());
        continue;
      }
      ++r_.num_interior_triangles;
      const std::uint32_t f1 = recs[i].tf, f2 = recs[i + 1].tf;
      nb_[f1] = f2;
      nb_[f2] = f1;
      const std::uint32_t t1 = f1 >> 2, t2 = f2 >> 2;
      const std::uint32_t d1 = mesh_.tets[t1][f1 & 3], d2 = mesh_.tets[t2][f2 & 3];
      const Sign s1 = orient3d(pt(tri[0]), pt(tri[1]), pt(tri[2]), pt(d1));
      const Sign s2 = orient3d(pt(tri[0]), pt(tri[1]), pt(tri[2]), pt(d2));
      if (s1 == Sign::zero || s2 != -s1) {
        add(a.same_side_triangles, tri_ids(), ex());
        continue;
      }
      if (!good_[t1] || !good_[t2]) continue;
      const auto& v = mesh_.tets[t1];  // orient3d(v) < 0: swap two for insphere's convention
      const Sign in = insphere(pt(v[1]), pt(v[0]), pt(v[2]), pt(v[3]), pt(d2));
      if (in == Sign::positive) {
        add(d.violations, {tid(t1), tid(t2), id(d2)}, ex());
        const Vec3 c = circumcenter(P(v[0]), P(v[1]), P(v[2]), P(v[3]));
        const double radius = (P(v[0]) - c).norm();
        const double depth = (radius - (P(d2) - c).norm()) / radius;
        if (std::isfinite(depth)) d.max_violation_depth = std::max(d.max_violation_depth, depth);
      }
      else if (in == Sign::zero) add(d.cospherical, {tid(t1), tid(t2), id(d2)}, ex());
    }
    r_.num_triangles = tris_.size();
    r_.num_boundary_triangles = boundary_.size();
    // Triangles grouped by their smallest vertex (tris_ is sorted).
    tri_offset_.assign(nv_ + 1, 0);
    for (const auto& t : tris_) ++tri_offset_[t[0] + 1];
    std::partial_sum(tri_offset_.begin(), tri_offset_.end(), tri_offset_.begin());
  }

  // Face-connected components of the tets.
  void tet_components() {
    DisjointSets sets(nt_);
    for (std::uint32_t f = 0; f < nb_.size(); ++f)
      if (nb_[f] != kNone) sets.unite(f >> 2, nb_[f] >> 2);
    tet_comp_.resize(nt_);
    for (std::uint32_t t = 0; t < nt_; ++t) {
      tet_comp_[t] = sets.find(t);
      if (tet_comp_[t] == t) ++r_.triangulation.tet_components;
    }
  }

  // The boundary triangles: a closed, oriented 2-manifold (each edge in one triangle each
  // way round, one disk of triangles around each vertex), convex at every edge and
  // vertex, connected. Also their connected components and the volume each encloses.
  void check_boundary() {
    auto& a = r_.triangulation;
    auto& out = out_;  // outward oriented
    out.reserve(boundary_.size());
    Vec3 center = Vec3::Zero();
    if (nv_ > 0) {
      Vec3 lo = P(0), hi = P(0);
      for (const auto& p : mesh_.points) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
      center = 0.5 * (lo + hi);
      mesh_lo_ = lo;
      mesh_hi_ = hi;
    }
    std::vector<double> tri_volume;
    tri_volume.reserve(boundary_.size());
    for (const std::uint32_t tf : boundary_) {
      const auto& v = mesh_.tets[tf >> 2];
      const auto& f = kFaceOut[tf & 3];
      out.push_back({v[f[0]], v[f[1]], v[f[2]]});
      const Tri& t = out.back();
      tri_volume.push_back((P(t[0]) - center).dot((P(t[1]) - center).cross(P(t[2]) - center)) / 6);
      a.hull_volume += tri_volume.back();
    }

    // Edges: each undirected boundary edge must occur once each way round.
    struct Dir {
      std::uint64_t key;
      std::uint32_t forward;  // 1 when running from the smaller vertex id to the larger
      std::uint32_t tri;
    };
    std::vector<Dir> dirs;
    dirs.reserve(3 * out.size());
    for (std::uint32_t i = 0; i < out.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t from = out[i][k], to = out[i][(k + 1) % 3];
        dirs.push_back({edge_key(from, to), from < to ? 1u : 0u, i});
      }
    tbb::parallel_sort(dirs.begin(), dirs.end(), [](const Dir& x, const Dir& y) {
      return x.key != y.key ? x.key < y.key : (x.forward != y.forward ? x.forward < y.forward : x.tri < y.tri);
    });
    DisjointSets sets(nv_);
    for (std::size_t i = 0, j = 0; i < dirs.size(); i = j) {
      j = i + 1;
      while (j < dirs.size() && dirs[j].key == dirs[i].key) ++j;
      const std::uint32_t lo = key_lo(dirs[i].key), hi = key_hi(dirs[i].key);
      sets.unite(lo, hi);
      if (j - i != 2 || dirs[i].forward != 0 || dirs[i + 1].forward != 1) {
        add(a.open_boundary_edges, {id(lo), id(hi)}, ex());
        std::size_t forward = 0;
        for (std::size_t k = i; k < j; ++k) forward += dirs[k].forward;
        if (j - i > 2 && 2 * forward == j - i) add(a.pinched_boundary_edges, {id(lo), id(hi)}, ex());
        continue;
      }
      const Tri& t1 = out[dirs[i].tri];
      const Tri& t2 = out[dirs[i + 1].tri];
      std::uint32_t y = t2[0];
      for (auto w : t2)
        if (w != lo && w != hi) y = w;
      if (orient3d(pt(t1[0]), pt(t1[1]), pt(t1[2]), pt(y)) == Sign::negative) {
        if (rounding_dent(t1[0], t1[1], t1[2], y)) add(a.rounded_dents, {id(lo), id(hi)}, ex());
        else add(a.reflex_boundary_edges, {id(lo), id(hi)}, ex());
      }
    }
    std::vector<char> on_boundary(nv_, 0);
    for (const auto& t : out)
      for (auto w : t) on_boundary[w] = 1;
    std::vector<std::uint32_t> comp_of_root(nv_, kNone);
    for (std::uint32_t v = 0; v < nv_; ++v)
      if (on_boundary[v] && comp_of_root[sets.find(v)] == kNone) {
        comp_of_root[sets.find(v)] = static_cast<std::uint32_t>(a.boundary_components++);
        bcomp_vertex_.push_back(sets.find(v));  // the component's smallest vertex
      }
    bcomp_.resize(out.size());
    bcomp_volume_.assign(a.boundary_components, 0);
    for (std::size_t i = 0; i < out.size(); ++i) {
      bcomp_[i] = comp_of_root[sets.find(out[i][0])];
      bcomp_volume_[bcomp_[i]] += tri_volume[i];
    }

    // Around each vertex: the triangles form one cycle, and every boundary neighbour is
    // on the inner side of every triangle at the vertex.
    struct Corner {
      std::uint32_t v, from, to;
    };
    std::vector<Corner> corners;
    corners.reserve(3 * out.size());
    for (const auto& t : out)
      for (int k = 0; k < 3; ++k) corners.push_back({t[k], t[(k + 1) % 3], t[(k + 2) % 3]});
    tbb::parallel_sort(corners.begin(), corners.end(), [](const Corner& x, const Corner& y) {
      return x.v != y.v ? x.v < y.v : (x.from != y.from ? x.from < y.from : x.to < y.to);
    });
    for (std::size_t i = 0, j = 0; i < corners.size(); i = j) {
      j = i + 1;
      while (j < corners.size() && corners[j].v == corners[i].v) ++j;
      const std::uint32_t v = corners[i].v;
      const std::size_t deg = j - i;
      bool manifold = true;
      for (std::size_t k = i + 1; k < j; ++k)
        if (corners[k].from == corners[k - 1].from) manifold = false;
      if (manifold) {
        const auto next = [&](std::uint32_t from) -> std::uint32_t {
          const auto it = std::lower_bound(corners.begin() + i, corners.begin() + j, from,
                                           [](const Corner& c, std::uint32_t f) { return c.from < f; });
          return it != corners.begin() + j && it->from == from ? it->to : kNone;
        };
        std::size_t steps = 1;
        std::uint32_t cur = corners[i].to;
        while (cur != corners[i].from && cur != kNone && steps <= deg) {
          cur = next(cur);
          ++steps;
        }
        manifold = cur == corners[i].from && steps == deg;
      }
      if (!manifold) {
        add(a.nonmanifold_boundary_vertices, {id(v)}, ex());
        continue;
      }
      if (deg > o_.max_convexity_degree) {
        ++a.partially_tested_vertices;
        continue;
      }
      bool convex = true;
      for (std::size_t k = i; k < j && convex; ++k)
        for (std::size_t m = i; m < j; ++m) {
          const std::uint32_t w = corners[m].from;
          if (w == corners[k].from || w == corners[k].to) continue;
          if (orient3d(pt(v), pt(corners[k].from), pt(corners[k].to), pt(w)) == Sign::negative &&
              !rounding_dent(v, corners[k].from, corners[k].to, w)) {
            add(a.nonconvex_boundary_vertices, {id(v), id(w)}, ex());
            convex = false;
            break;
          }
        }
    }
  }

  // The boundary bends inward at y beyond the outward triangle abc (exactly), but only by
  // rounding: one of the points is not an input point (a Steiner point rounded onto a
  // hull face) and y is within the tolerance of abc's plane.
  bool rounding_dent(std::uint32_t a, std::uint32_t b, std::uint32_t c, std::uint32_t y) const {
    if (mesh_input_[a] != kNone && mesh_input_[b] != kNone && mesh_input_[c] != kNone &&
        mesh_input_[y] != kNone)
      return false;
    const Vec3 n = (P(b) - P(a)).cross(P(c) - P(a));
    const double len = n.norm();
    return len > 0 && n.dot(P(y) - P(a)) / len <= tol_;
  }

  // Hull or domain (CoverMode): automatic takes the hull when the boundary is one
  // convex surface around one component of tets.
  void choose_mode() {
    const auto& a = r_.triangulation;
    switch (o_.covers) {
      case CoverMode::hull: domain_ = false; break;
      case CoverMode::domain: domain_ = true; break;
      case CoverMode::automatic:
        domain_ = nt_ > 0 && !(a.reflex_boundary_edges.count == 0 &&
                               a.nonconvex_boundary_vertices.count == 0 &&
                               a.boundary_components == 1 && a.tet_components == 1);
        break;
    }
    r_.triangulation.covers = domain_ ? CoverMode::domain : CoverMode::hull;
    if (domain_) tri_face_.assign(tris_.size(), kNone);
  }

  // How many tets contain a generic point (exactly): a point strictly inside one tet and
  // on no face of any tet containing it.
  void check_cover() {
    auto& a = r_.triangulation;
    if (nt_ == 0) return;
    constexpr int kAttempts = 8;
    for (int attempt = 0; attempt < kAttempts; ++attempt) {
      std::uint32_t t0 = static_cast<std::uint32_t>((nt_ * attempt) / kAttempts);
      while (t0 < nt_ && !good_[t0]) ++t0;
      if (t0 >= nt_) continue;
      const auto& v = mesh_.tets[t0];
      const Vec3 c = 0.25 * (P(v[0]) + P(v[1]) + P(v[2]) + P(v[3]));
      if (tet_side(corners(t0), c.data()) != 1) continue;
      std::int64_t count = 0;
      bool generic = true;
      for (std::uint32_t t = 0; t < nt_ && generic; ++t) {
        if (!good_[t]) continue;
        const auto& w = mesh_.tets[t];
        bool outside_box = false;
        for (int k = 0; k < 3 && !outside_box; ++k) {
          const double lo = std::min({P(w[0])[k], P(w[1])[k], P(w[2])[k], P(w[3])[k]});
          const double hi = std::max({P(w[0])[k], P(w[1])[k], P(w[2])[k], P(w[3])[k]});
          outside_box = c[k] < lo || c[k] > hi;
        }
        if (outside_box) continue;
        const int s = tet_side(corners(t), c.data());
        if (s == 1) ++count;
        else if (s == 0) generic = false;
      }
      if (generic) {
        a.cover_count = count;
        break;
      }
    }
  }

  // ---- domain mode: a grid of the tets, overlaps at the boundary, one witness per
  // ---- component, point location

  std::array<Vec3, 2> tet_box(std::uint32_t t) const {
    const auto& v = mesh_.tets[t];
    Vec3 lo = P(v[0]), hi = P(v[0]);
    for (int k = 1; k < 4; ++k) lo = lo.cwiseMin(P(v[k])), hi = hi.cwiseMax(P(v[k]));
    return {lo, hi};
  }

  void build_tet_grid() {
    tet_grid_.init(mesh_lo_, mesh_hi_, static_cast<double>(nt_) / 8);
    tet_grid_.fill(nt_, [&](std::size_t t) {
      const auto b = tet_box(static_cast<std::uint32_t>(t));
      return std::pair{b[0], b[1]};
    });
  }

  // The good tets whose boxes meet [lo, hi], each once, in increasing order.
  void tets_near(const Vec3& lo, const Vec3& hi, std::vector<std::uint32_t>& out) const {
    out.clear();
    tet_grid_.visit(lo, hi, [&](std::uint32_t t) {
      if (!good_[t]) return false;
      const auto b = tet_box(t);
      if (!((b[1].array() < lo.array()).any() || (b[0].array() > hi.array()).any())) out.push_back(t);
      return false;
    });
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
  }

  // Tets containing p (exactly, 1 strictly inside); -1 when p lies on the boundary of one.
  std::int64_t count_containing(const Vec3& p) const {
    std::vector<std::uint32_t> near;
    tets_near(p, p, near);
    std::int64_t count = 0;
    for (const std::uint32_t t : near) {
      const int s = tet_side(corners(t), p.data());
      if (s == 0) return -1;
      if (s == 1) ++count;
    }
    return count;
  }
  // p lies in a closed tet (exactly).
  bool in_closed_domain(const Vec3& p) const {
    std::vector<std::uint32_t> near;
    tets_near(p, p, near);
    for (const std::uint32_t t : near)
      if (tet_side(corners(t), p.data()) >= 0) return true;
    return false;
  }
  // p lies in a closed tet or within `tol` of one (rounded distances).
  bool near_domain(const Vec3& p, double tol) const {
    std::vector<std::uint32_t> near;
    tets_near(p - Vec3::Constant(tol), p + Vec3::Constant(tol), near);
    for (const std::uint32_t t : near) {
      if (tet_side(corners(t), p.data()) >= 0) return true;
      const auto& v = mesh_.tets[t];
      for (const auto& f : kFaceOut)
        if (distance_point_triangle(p, P(v[f[0]]), P(v[f[1]]), P(v[f[2]])) <= tol) return true;
    }
    return false;
  }

  // No tet but its own meets a boundary triangle in area: neither through the tet's
  // interior nor with a face of the tet lying on the triangle's plane over part of it.
  // Then near a generic point of the triangle only its own tet exists: one side is
  // covered once, the other not at all (docs/check.md, the domain argument).
  void check_boundary_overlaps() {
    struct Hit {
      std::uint32_t tri, tet;
    };
    const auto hits = in_chunks<std::vector<Hit>>(out_.size(), 1024, [&](std::size_t b, std::size_t e,
                                                                        std::vector<Hit>& res) {
      std::vector<std::uint32_t> near;
      for (std::size_t i = b; i < e; ++i) {
        const Tri& tri = out_[i];
        const double* A = pt(tri[0]);
        const double* B = pt(tri[1]);
        const double* C = pt(tri[2]);
        const Vec3 lo = P(tri[0]).cwiseMin(P(tri[1])).cwiseMin(P(tri[2]));
        const Vec3 hi = P(tri[0]).cwiseMax(P(tri[1])).cwiseMax(P(tri[2]));
        tets_near(lo, hi, near);
        const std::uint32_t own = boundary_[i] >> 2;
        for (const std::uint32_t t : near) {
          if (t == own) continue;
          const TetCorners tc = corners(t);
          int pos = 0, neg = 0;
          std::array<int, 4> side{};
          for (int k = 0; k < 4; ++k) {
            side[k] = to_int(orient3d(A, B, C, tc[k]));
            pos += side[k] > 0;
            neg += side[k] < 0;
          }
          bool hit = false;
          if (pos > 0 && neg > 0) {
            hit = triangle_meets_open_tet(A, B, C, tc);
          } else if (pos + neg == 1) {  // a face of t on the triangle's plane
            const int far = side[0] != 0 ? 0 : side[1] != 0 ? 1 : side[2] != 0 ? 2 : 3;
            const auto& f = kFaceOut[far];
            hit = coplanar_triangles_overlap(A, B, C, tc[f[0]], tc[f[1]], tc[f[2]]);
          }
          if (hit) res.push_back({static_cast<std::uint32_t>(i), t});
        }
      }
    });
    for (const auto& chunk : hits)
      for (const Hit& h : chunk) {
        const Tri& t = out_[h.tri];
        add(r_.triangulation.boundary_overlaps, {id(t[0]), id(t[1]), id(t[2]), tid(h.tet)}, ex());
      }
  }

  // A generic point in every face-connected component of tets, covered once.
  void check_domain_cover() {
    auto& a = r_.triangulation;
    if (nt_ == 0) return;
    constexpr int kAttempts = 8;
    std::vector<std::int64_t> count(nt_, -2);  // per component root: -2 untried, -1 no generic point yet
    std::vector<std::uint8_t> attempts(nt_, 0);
    for (std::uint32_t t = 0; t < nt_; ++t) {
      const std::uint32_t root = tet_comp_[t];
      if (count[root] >= 0 || attempts[root] >= kAttempts || !good_[t]) continue;
      ++attempts[root];
      count[root] = -1;
      const auto& v = mesh_.tets[t];
      const Vec3 c = 0.25 * (P(v[0]) + P(v[1]) + P(v[2]) + P(v[3]));
      if (tet_side(corners(t), c.data()) != 1) continue;
      count[root] = count_containing(c);
    }
    a.cover_count = 1;
    for (std::uint32_t t = 0; t < nt_; ++t)
      if (tet_comp_[t] == t && count[t] != 1) {
        a.cover_count = count[t] < 0 ? -1 : count[t];
        break;
      }
  }

  // ---- domain mode: after (c) has found the triangles on the faces

  // Every boundary triangle lies on an input face: it is one of the face's covering
  // triangles in (c) (three vertices on the face, its centroid in the face).
  void check_boundary_on_faces() {
    for (std::size_t i = 0; i < out_.size(); ++i)
      if (tri_face_[boundary_tri_[i]] == kNone) {
        const Tri& t = out_[i];
        add(r_.triangulation.boundary_off_faces, {id(t[0]), id(t[1]), id(t[2])}, ex());
      }
  }

  // The input's volume holes: none in a tet (but on an input face), and every cavity of the region
  // (a boundary component enclosing a negative volume: its tets outside it) holds one,
  // found as the innermost boundary component around the hole point (exact winding
  // numbers by ray casting).
  void check_holes() {
    auto& a = r_.triangulation;
    const std::size_t nc = bcomp_volume_.size();
    std::vector<char> explained(nc, 0);
    const auto holes = plc_.volume_holes();
    for (std::size_t k = 0; k < holes.size(); ++k) {
      const Vec3& p = holes[k];
      std::vector<std::uint32_t> near;
      tets_near(p, p, near);
      int in = -1;
      for (const std::uint32_t t : near) in = std::max(in, tet_side(corners(t), p.data()));
      if (in == 1) {
        add(a.filled_holes, {static_cast<std::int64_t>(k)}, ex());
        continue;
      }
      if (in == 0) {
        // On a triangle, edge or vertex of the mesh: in the domain unless on an input face
        // (between a region and the hole, where it decides nothing).
        bool on_face = false;
        for (Index f = 0; f < plc_.num_faces() && !on_face; ++f)
          on_face = FaceGeometry(plc_, f, tol_).contains(p);
        if (!on_face) add(a.filled_holes, {static_cast<std::int64_t>(k)}, ex());
        continue;
      }
      std::vector<int> w;
      if (!winding_numbers(p, w)) continue;
      std::uint32_t inner = kNone;
      for (std::uint32_t c = 0; c < nc; ++c)
        if (w[c] != 0 && (inner == kNone || std::abs(bcomp_volume_[c]) < std::abs(bcomp_volume_[inner])))
          inner = c;
      if (inner != kNone) explained[inner] = 1;
    }
    for (std::uint32_t c = 0; c < nc; ++c) {
      if (!(bcomp_volume_[c] < 0)) continue;
      ++a.cavities;
      if (!explained[c]) add(a.cavities_without_holes, {id(bcomp_vertex_[c])}, ex());
    }
  }

  // The winding number of every boundary component around p (not on the boundary),
  // exactly: the signed crossings of a segment from p to a point far outside the mesh
  // (positive where it leaves the tets' side). False when all of 8 directions hit an
  // edge, a vertex or a triangle's plane.
  bool winding_numbers(const Vec3& p, std::vector<int>& w) const {
    static constexpr double kDirs[8][3] = {
        {0.5377, 0.8123, 0.2251}, {-0.3271, 0.4417, 0.8355}, {0.7071, -0.5519, 0.4417},
        {-0.6133, -0.6733, 0.4127}, {0.1913, -0.2777, -0.9414}, {-0.8721, 0.3301, -0.3611},
        {0.4441, 0.6189, -0.6477}, {-0.2333, -0.8713, -0.4317}};
    const Vec3 center = 0.5 * (mesh_lo_ + mesh_hi_);
    const double reach = 2 * ((mesh_hi_ - mesh_lo_).norm() + (p - center).norm()) + 1;
    for (const auto& d : kDirs) {
      const Vec3 q = p + reach * Vec3(d[0], d[1], d[2]);
      w.assign(bcomp_volume_.size(), 0);
      bool degenerate = false;
      for (std::size_t i = 0; i < out_.size() && !degenerate; ++i) {
        const double* A = pt(out_[i][0]);
        const double* B = pt(out_[i][1]);
        const double* C = pt(out_[i][2]);
        const Sign sp = orient3d(A, B, C, p.data()), sq = orient3d(A, B, C, q.data());
        if (sp == Sign::zero && sq == Sign::zero) {
          degenerate = true;  // the segment in the triangle's plane
          break;
        }
        if (sp == Sign::zero || sq == Sign::zero || sp == sq) continue;
        const int s1 = to_int(orient3d(p.data(), q.data(), A, B));
        const int s2 = to_int(orient3d(p.data(), q.data(), B, C));
        const int s3 = to_int(orient3d(p.data(), q.data(), C, A));
        if (s1 != 0 && s1 == s2 && s2 == s3) {
          w[bcomp_[i]] += sp == Sign::positive ? 1 : -1;
        } else if ((s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0)) {
          degenerate = true;  // through an edge or a vertex
        }
      }
      if (!degenerate) return true;
    }
    return false;
  }

  // Face-connected components of tets across the triangles on no input face.
  void count_regions() {
    DisjointSets sets(nt_);
    for (std::uint32_t f = 0; f < nb_.size(); ++f) {
      if (nb_[f] == kNone || nb_[f] < f) continue;
      const auto& v = mesh_.tets[f >> 2];
      const auto& k = kFaceOut[f & 3];
      const Tri tri = sorted(v[k[0]], v[k[1]], v[k[2]]);
      const auto at = std::lower_bound(tris_.begin(), tris_.end(), tri) - tris_.begin();
      if (tri_face_[static_cast<std::size_t>(at)] == kNone) sets.unite(f >> 2, nb_[f] >> 2);
    }
    for (std::uint32_t t = 0; t < nt_; ++t)
      if (sets.find(t) == t) ++r_.triangulation.regions;
  }

  // (b) for the whole mesh: every tet's circumsphere against the vertices in its
  // bounding box (a grid of the vertices), exact insphere. The box is the rounded
  // sphere's, grown by a bound on the rounded centre's error, so that every vertex inside
  // or on the exact sphere is tested.
  void check_empty_spheres() {
    auto& d = r_.delaunay;
    d.spheres_tested = true;
    if (nt_ == 0) return;
    BoxGrid grid;
    grid.init(mesh_lo_, mesh_hi_, static_cast<double>(nv_) / 2);
    grid.fill(nv_, [&](std::size_t v) { return std::pair{P(static_cast<std::uint32_t>(v)), P(static_cast<std::uint32_t>(v))}; });
    // Per chunk of tets: the counts, the first offenders, the deepest violation.
    struct Found {
      CheckCount inside, on;
      double depth = 0;
    };
    constexpr double kEps = std::numeric_limits<double>::epsilon();
    const auto found = in_chunks<Found>(nt_, 4096, [&](std::size_t b, std::size_t e, Found& res) {
      for (std::size_t ti = b; ti < e; ++ti) {
        const auto t = static_cast<std::uint32_t>(ti);
        if (!good_[t]) continue;
        const auto& v = mesh_.tets[t];
        const Vec3 c = circumcenter(P(v[0]), P(v[1]), P(v[2]), P(v[3]));
        double radius = 0, longest = 0;
        for (int k = 0; k < 4; ++k) radius = std::max(radius, (P(v[k]) - c).norm());
        for (const auto& ed : kTetEdges) longest = std::max(longest, (P(v[ed[0]]) - P(v[ed[1]])).norm());
        const double det = std::abs((P(v[1]) - P(v[0])).dot((P(v[2]) - P(v[0])).cross(P(v[3]) - P(v[0]))));
        // The centre solves a 3x3 system of determinant det: its rounding error is at
        // most a small multiple of eps * longest^3 / det times (radius + longest).
        const double margin = 1e-9 * radius + 64 * kEps * longest * longest * longest / det * (radius + longest);
        const double reach = radius + margin;
        Vec3 lo = c - Vec3::Constant(reach), hi = c + Vec3::Constant(reach);
        const bool finite = std::isfinite(reach) && c.allFinite();
        if (!finite) lo = mesh_lo_, hi = mesh_hi_;  // every vertex
        grid.visit(lo, hi, [&](std::uint32_t x) {
          if (x == v[0] || x == v[1] || x == v[2] || x == v[3]) return false;
          if (finite && (P(x) - c).squaredNorm() > reach * reach) return false;
          const Sign in = insphere(pt(v[1]), pt(v[0]), pt(v[2]), pt(v[3]), pt(x));
          if (in == Sign::negative) return false;
          if (in == Sign::positive) {
            add(res.inside, {tid(t), id(x)}, ex());
            const double depth = (radius - (P(x) - c).norm()) / radius;
            if (std::isfinite(depth)) res.depth = std::max(res.depth, depth);
          } else {
            add(res.on, {tid(t), id(x)}, ex());
          }
          return false;
        });
      }
    });
    const auto merge = [&](CheckCount& into, const CheckCount& from) {
      into.count += from.count;
      for (const auto& ids : from.first)
        if (into.first.size() < ex()) into.first.push_back(ids);
    };
    for (const Found& f : found) {
      merge(d.sphere_violations, f.inside);
      merge(d.sphere_cospherical, f.on);
      d.max_sphere_violation_depth = std::max(d.max_sphere_violation_depth, f.depth);
    }
  }

  // Distinct edges of the tets, the vertex adjacency and the tets at each vertex.
  void build_edges() {
    std::vector<std::uint64_t> keys;
    keys.reserve(6 * nt_);
    for (const auto& t : mesh_.tets)
      for (const auto& e : kTetEdges) keys.push_back(edge_key(t[e[0]], t[e[1]]));
    tbb::parallel_sort(keys.begin(), keys.end());
    keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
    edges_ = std::move(keys);
    r_.num_edges = edges_.size();
    adj_offset_.assign(nv_ + 1, 0);
    for (const auto k : edges_) ++adj_offset_[key_lo(k) + 1], ++adj_offset_[key_hi(k) + 1];
    std::partial_sum(adj_offset_.begin(), adj_offset_.end(), adj_offset_.begin());
    adj_.resize(adj_offset_.back());
    std::vector<std::uint32_t> fill(adj_offset_.begin(), adj_offset_.end() - 1);
    for (const auto k : edges_) {
      adj_[fill[key_lo(k)]++] = key_hi(k);
      adj_[fill[key_hi(k)]++] = key_lo(k);
    }
    vt_offset_.assign(nv_ + 1, 0);
    for (const auto& t : mesh_.tets)
      for (auto w : t) ++vt_offset_[w + 1];
    std::partial_sum(vt_offset_.begin(), vt_offset_.end(), vt_offset_.begin());
    vt_.resize(vt_offset_.back());
    fill.assign(vt_offset_.begin(), vt_offset_.end() - 1);
    for (std::uint32_t t = 0; t < nt_; ++t)
      for (auto w : mesh_.tets[t]) vt_[fill[w]++] = t;
  }

  // Each PLC segment as a chain of mesh edges from its first endpoint to its second,
  // through Steiner vertices within the tolerance of the segment, strictly advancing.
  // For a domain, a segment without a chain whose midpoint is not within the tolerance
  // of a tet lies outside the region (its interior meets no face but its own, so it is
  // in the region or out of it as a whole).
  void check_segments() {
    auto& c = r_.conformity;
    chains_.assign(plc_.num_segments(), {});
    chain_ok_.assign(plc_.num_segments(), 0);
    const auto broken = [&](Index s, std::int64_t at) {
      const PlcSegment& seg = plc_.segment(s);
      if (domain_ && !near_domain(0.5 * (plc_.point(seg.a) + plc_.point(seg.b)), tol_))
        add(c.outside_segments, {static_cast<std::int64_t>(s)}, ex());
      else
        add(c.broken_segments, {static_cast<std::int64_t>(s), at}, ex());
    };
    for (Index s = 0; s < plc_.num_segments(); ++s) {
      const PlcSegment& seg = plc_.segment(s);
      const std::uint32_t ma = plc_to_mesh_[seg.a], mb = plc_to_mesh_[seg.b];
      if (ma == kNone || mb == kNone) {
        broken(s, -1);
        continue;
      }
      const Vec3& A = plc_.point(seg.a);
      const Vec3& B = plc_.point(seg.b);
      const Vec3 ab = B - A;
      const double len2 = ab.squaredNorm();
      auto& chain = chains_[s];
      chain.push_back(ma);
      std::uint32_t u = ma;
      double tu = 0;
      for (;;) {
        std::uint32_t best = kNone;
        double tbest = std::numeric_limits<double>::infinity();
        for (std::uint32_t k = adj_offset_[u]; k < adj_offset_[u + 1]; ++k) {
          const std::uint32_t w = adj_[k];
          double t = 1;
          if (w != mb) {
            if (mesh_input_[w] != kNone) continue;  // input points lie on no other segment
            t = (P(w) - A).dot(ab) / len2;
            if (!(t > tu && t < 1)) continue;
            if (distance_point_segment(P(w), A, B) > tol_) continue;
          }
          if (t < tbest) best = w, tbest = t;
        }
        if (best == kNone) {
          broken(s, id(u));
          break;
        }
        chain.push_back(best);
        u = best;
        tu = tbest;
        if (best == mb) {
          chain_ok_[s] = 1;
          c.segment_edges += chain.size() - 1;
          break;
        }
      }
    }
  }

  // Each PLC face: the mesh vertices on it (flood fill from its boundary chains), the
  // mesh triangles on it, their covering test, and the edges crossing it.
  void check_faces() {
    on_.assign(nv_, kNone);
    tested_.assign(nv_, kNone);
    tet_seen_.assign(nt_, kNone);
    std::vector<std::array<std::uint32_t, 3>> crossings;  // lo, hi, face
    for (Index f = 0; f < plc_.num_faces(); ++f) {
      FaceGeometry geom(plc_, f, tol_);
      const PlcFace& face = plc_.face(f);
      std::vector<std::uint32_t> on_list;
      bool verifiable = true;
      const auto seed = [&](std::uint32_t m) {
        if (m == kNone || on_[m] == f) return;
        on_[m] = tested_[m] = f;
        on_list.push_back(m);
      };
      for (Index v : face.vertices) seed(plc_to_mesh_[v]);
      const auto seed_segment = [&](Index s) {
        if (!chain_ok_[s]) verifiable = false;
        for (auto m : chains_[s]) seed(m);
      };
      for (Index s : face.boundary_segments) seed_segment(s);
      for (Index s : face.interior_segments) seed_segment(s);
      for (std::size_t i = 0; i < on_list.size(); ++i) {
        const std::uint32_t u = on_list[i];
        for (std::uint32_t k = adj_offset_[u]; k < adj_offset_[u + 1]; ++k) {
          const std::uint32_t w = adj_[k];
          if (tested_[w] == f) continue;
          tested_[w] = f;
          const bool on = mesh_input_[w] != kNone ? plc_.face_has_vertex(f, mesh_input_[w])
                                                  : geom.contains(P(w));
          if (on) {
            on_[w] = f;
            on_list.push_back(w);
          }
        }
      }
      // Tets with all four vertices on the face: flat up to rounding, their two sides
      // would both count as the face.
      for (const std::uint32_t u : on_list)
        for (std::uint32_t k = vt_offset_[u]; k < vt_offset_[u + 1]; ++k) {
          const auto& t = mesh_.tets[vt_[k]];
          if (*std::min_element(t.begin(), t.end()) != u) continue;
          if (std::all_of(t.begin(), t.end(), [&](std::uint32_t w) { return on_[w] == f; }))
            add(r_.conformity.flat_tets_on_faces, {tid(vt_[k]), static_cast<std::int64_t>(f)}, ex());
        }
      check_cover_of_face(f, face, geom, on_list, verifiable);
      find_crossings(f, geom, on_list, crossings);
    }
    std::sort(crossings.begin(), crossings.end());
    crossings.erase(std::unique(crossings.begin(), crossings.end()), crossings.end());
    for (const auto& x : crossings)
      add(r_.conformity.crossing_edges, {id(x[0]), id(x[1]), static_cast<std::int64_t>(x[2])}, ex());
  }

  // The cells of face f: its triangles (Plc::face_triangles) grouped across the edges
  // that are no segment, numbered by their first triangle. For a domain, each cell is
  // covered by mesh triangles or lies outside the region as a whole: its relative
  // interior meets no other face, so no boundary triangle but its own.
  struct FaceCells {
    std::vector<std::uint32_t> cell;  // per face triangle
    std::uint32_t count = 0;
    std::vector<std::pair<std::uint64_t, std::uint32_t>> directed;  // (from << 32 | to) -> face triangle, sorted
    // The cell on the left of the directed edge x -> y (counterclockwise about the face
    // normal); kNone if no triangle has it.
    std::uint32_t left_of(Index x, Index y) const {
      const std::uint64_t key = (std::uint64_t(x) << 32) | y;
      const auto it = std::lower_bound(directed.begin(), directed.end(), std::pair{key, std::uint32_t(0)});
      return it != directed.end() && it->first == key ? cell[it->second] : kNone;
    }
  };
  FaceCells face_cells(Index f) const {
    FaceCells fc;
    const auto tris = plc_.face_triangles(f);
    DisjointSets sets(tris.size());
    for (std::uint32_t i = 0; i < tris.size(); ++i)
      for (int k = 0; k < 3; ++k)
        fc.directed.push_back({(std::uint64_t(tris[i][k]) << 32) | tris[i][(k + 1) % 3], i});
    std::sort(fc.directed.begin(), fc.directed.end());
    for (const auto& [key, i] : fc.directed) {
      const auto x = static_cast<Index>(key >> 32), y = static_cast<Index>(key);
      if (plc_.find_segment(x, y) != kNoIndex) continue;
      const std::uint64_t back = (std::uint64_t(y) << 32) | x;
      const auto it = std::lower_bound(fc.directed.begin(), fc.directed.end(), std::pair{back, std::uint32_t(0)});
      if (it != fc.directed.end() && it->first == back) sets.unite(i, it->second);
    }
    fc.cell.assign(tris.size(), kNone);
    std::vector<std::uint32_t> dense(tris.size(), kNone);
    for (std::uint32_t i = 0; i < tris.size(); ++i) {
      const std::uint32_t root = sets.find(i);
      if (dense[root] == kNone) dense[root] = fc.count++;
      fc.cell[i] = dense[root];
    }
    return fc;
  }

  void check_cover_of_face(Index f, const PlcFace& face, FaceGeometry& geom,
                           const std::vector<std::uint32_t>& on_list, bool verifiable) {
    auto& c = r_.conformity;
    // Directed edges: of the covering triangles (oriented counterclockwise about the
    // face normal), and the expected ones along the boundary chains (each loop with the
    // face on its left) and interior segments (both ways).
    struct Dir {
      std::uint64_t key;
      std::uint8_t forward;   // from the smaller id to the larger
      std::uint8_t expected;  // 1: expected, 0: from a covering triangle
    };
    std::vector<Dir> dirs;
    const auto push = [&](std::uint32_t from, std::uint32_t to, std::uint8_t expected) {
      dirs.push_back({edge_key(from, to), static_cast<std::uint8_t>(from < to), expected});
    };
    // For a domain, the cells of the face holding a covering triangle (the hull: all).
    FaceCells cells;
    std::vector<char> covered;
    if (domain_) {
      cells = face_cells(f);
      covered.assign(cells.count, 0);
      verifiable = true;  // decided per covered cell below
    }
    double area = 0;
    std::uint64_t count = 0;
    for (const std::uint32_t u : on_list)
      for (std::uint32_t k = tri_offset_[u]; k < tri_offset_[u + 1]; ++k) {
        Tri t = tris_[k];
        if (on_[t[1]] != f || on_[t[2]] != f) continue;
        const Vec3 centroid = (P(t[0]) + P(t[1]) + P(t[2])) / 3;
        if (domain_) {
          const int at = geom.locate(centroid);
          if (at < 0) continue;  // e.g. over a hole
          covered[cells.cell[static_cast<std::size_t>(at)]] = 1;
        } else if (!geom.contains(centroid)) {
          continue;  // e.g. over a hole
        }
        if (domain_ && tri_face_[k] == kNone) tri_face_[k] = f;
        const Vec3 n = (P(t[1]) - P(t[0])).cross(P(t[2]) - P(t[0]));
        if (n.dot(face.normal) < 0) std::swap(t[1], t[2]);
        area += 0.5 * n.norm();
        ++count;
        for (int e = 0; e < 3; ++e) push(t[e], t[(e + 1) % 3], 0);
      }
    c.face_triangles += count;
    const auto is_covered = [&](std::uint32_t cell) { return !domain_ || cell == kNone || covered[cell]; };
    for (const auto& loop : face.loops)
      for (std::size_t i = 0; i < loop.size(); ++i) {
        const Index x = loop[i], y = loop[(i + 1) % loop.size()];
        if (domain_ && !is_covered(cells.left_of(x, y))) continue;
        const Index s = plc_.find_segment(x, y);
        if (s == kNoIndex || !chain_ok_[s]) {
          verifiable = false;
          continue;
        }
        const auto& ch = chains_[s];
        const bool along = plc_.segment(s).a == x;
        for (std::size_t j = 0; j + 1 < ch.size(); ++j)
          along ? push(ch[j], ch[j + 1], 1) : push(ch[j + 1], ch[j], 1);
      }
    for (Index s : face.interior_segments) {
      const PlcSegment& seg = plc_.segment(s);
      // The cells on the left of a -> b and of b -> a (the hull: both covered).
      const bool left = !domain_ || is_covered(cells.left_of(seg.a, seg.b));
      const bool right = !domain_ || is_covered(cells.left_of(seg.b, seg.a));
      if (!left && !right) continue;
      if (!chain_ok_[s]) {
        if (domain_) verifiable = false;
        continue;
      }
      const auto& ch = chains_[s];
      for (std::size_t j = 0; j + 1 < ch.size(); ++j) {
        if (left) push(ch[j], ch[j + 1], 1);
        if (right) push(ch[j + 1], ch[j], 1);
      }
    }
    std::sort(dirs.begin(), dirs.end(), [](const Dir& a, const Dir& b) { return a.key < b.key; });
    std::vector<std::int64_t> bad;
    for (std::size_t i = 0, j = 0; i < dirs.size() && bad.empty(); i = j) {
      j = i + 1;
      while (j < dirs.size() && dirs[j].key == dirs[i].key) ++j;
      int have[2] = {0, 0}, want[2] = {0, 0};
      bool constrained = false;
      for (std::size_t k = i; k < j; ++k) {
        if (dirs[k].expected) {
          constrained = true;
          ++want[dirs[k].forward];
        } else {
          ++have[dirs[k].forward];
        }
      }
      if (!constrained) want[0] = want[1] = 1;  // an inner edge: one triangle on each side
      if (have[0] != want[0] || have[1] != want[1])
        bad = {static_cast<std::int64_t>(f), id(key_lo(dirs[i].key)), id(key_hi(dirs[i].key))};
    }
    // The area the covering must have: the face's, or for a domain its covered cells'.
    double want_area = geom.area();
    bool any = true;
    if (domain_) {
      want_area = 0;
      any = false;
      for (std::size_t i = 0; i < geom.size(); ++i)
        if (covered[cells.cell[i]]) want_area += geom.triangle_area(i), any = true;
      // An uncovered cell must lie outside the region: a point inside it in no tet.
      std::vector<char> seen(cells.count, 0);
      for (std::size_t i = 0; i < geom.size(); ++i) {
        const std::uint32_t cell = cells.cell[i];
        if (covered[cell] || seen[cell]) continue;
        seen[cell] = 1;
        if (in_closed_domain(geom.inner_point(i))) {
          if (bad.empty()) bad = {static_cast<std::int64_t>(f)};
        } else {
          add(c.outside_face_cells, {static_cast<std::int64_t>(f), static_cast<std::int64_t>(cell)}, ex());
        }
      }
    }
    if (any) {
      const double dev = want_area > 0 ? std::abs(area - want_area) / want_area
                                       : std::numeric_limits<double>::infinity();
      c.max_face_area_deviation = std::max(c.max_face_area_deviation, dev);
      if (bad.empty() && (!verifiable || count == 0 || !(dev <= o_.area_tolerance)))
        bad = {static_cast<std::int64_t>(f)};
    } else if (bad.empty() && count > 0) {
      bad = {static_cast<std::int64_t>(f)};
    }
    if (!bad.empty()) add(c.uncovered_faces, std::move(bad), ex());
  }

  // Mesh edges crossing face f, neither endpoint on it: the edges of the tets that may
  // meet the face, found by a walk from the tets at the mesh vertices on the face (its
  // vertices, its segments' chains and the vertices found on it from them).
  void find_crossings(Index f, FaceGeometry& geom, const std::vector<std::uint32_t>& on_list,
                      std::vector<std::array<std::uint32_t, 3>>& crossings) {
    std::vector<std::uint32_t> stack;
    const auto visit = [&](std::uint32_t t) {
      if (tet_seen_[t] == f) return;
      tet_seen_[t] = f;
      const auto& v = mesh_.tets[t];
      if (geom.may_meet({&P(v[0]), &P(v[1]), &P(v[2]), &P(v[3])})) stack.push_back(t);
    };
    for (const std::uint32_t u : on_list)
      for (std::uint32_t k = vt_offset_[u]; k < vt_offset_[u + 1]; ++k) visit(vt_[k]);
    while (!stack.empty()) {
      const std::uint32_t t = stack.back();
      stack.pop_back();
      const auto& v = mesh_.tets[t];
      for (const auto& e : kTetEdges) {
        const std::uint32_t p = v[e[0]], q = v[e[1]];
        if (on_[p] == f || on_[q] == f) continue;
        if (geom.crossed_by(P(p), P(q))) crossings.push_back({std::min(p, q), std::max(p, q), f});
      }
      for (int k = 0; k < 4; ++k)
        if (nb_[4 * t + k] != kNone) visit(nb_[4 * t + k] >> 2);
    }
  }

  // The triangles and edges the mesh lists as boundary triangles and subsegments.
  void check_listed() {
    auto& c = r_.conformity;
    for (const auto& face : mesh_.faces) {
      const Tri t = sorted(face.v[0], face.v[1], face.v[2]);
      if (!std::binary_search(tris_.begin(), tris_.end(), t))
        add(c.unlisted_faces, {id(face.v[0]), id(face.v[1]), id(face.v[2])}, ex());
    }
    for (const auto& e : mesh_.edges)
      if (!std::binary_search(edges_.begin(), edges_.end(), edge_key(e.v[0], e.v[1])))
        add(c.unlisted_edges, {id(e.v[0]), id(e.v[1])}, ex());
  }

  void quality() {
    auto& q = r_.quality;
    for (std::uint32_t t = 0; t < nt_; ++t) {
      const auto& v = mesh_.tets[t];
      const double ratio = radius_edge_ratio(P(v[0]), P(v[1]), P(v[2]), P(v[3]));
      const double r = std::isnan(ratio) ? std::numeric_limits<double>::infinity() : ratio;
      const auto bin = std::upper_bound(kRatioBinEdges.begin(), kRatioBinEdges.end(), r) -
                       kRatioBinEdges.begin() - 1;
      ++q.ratio_histogram[static_cast<std::size_t>(std::max<std::ptrdiff_t>(bin, 0))];
      if (r > o_.kappa) add(q.above_kappa, {tid(t)}, ex());
      if (q.worst_ratio_tet < 0 || r > q.worst_ratio) {
        q.worst_ratio = r;
        q.worst_ratio_tet = tid(t);
      }
      for (const double angle : dihedral_angles(P(v[0]), P(v[1]), P(v[2]), P(v[3]))) {
        if (!std::isfinite(angle)) continue;
        const double deg = angle * 180 / kPi;
        q.min_dihedral = std::min(q.min_dihedral, deg);
        q.max_dihedral = std::max(q.max_dihedral, deg);
        const int b = static_cast<int>(deg / kDihedralBinDegrees);
        ++q.dihedral_histogram[static_cast<std::size_t>(std::clamp(b, 0, kDihedralBins - 1))];
      }
    }
  }

  const Plc& plc_;
  const TetMesh& mesh_;
  const CheckOptions& o_;
  const std::size_t nv_, nt_;
  double tol_ = 0;
  CheckReport r_;
  bool domain_ = false;                   // the statement of (a): a domain, not the hull

  std::vector<char> good_;                // tet is right-handed
  std::vector<std::uint32_t> mesh_input_;  // mesh vertex -> PLC vertex with its coordinates
  std::vector<std::uint32_t> plc_to_mesh_;
  std::vector<Index> missing_plc_;        // PLC vertices that are no mesh vertex
  std::vector<Tri> tris_;                 // distinct triangles, sorted
  std::vector<std::uint32_t> tri_offset_;  // tris_ by smallest vertex
  std::vector<Index> tri_face_;           // domain: per triangle, the face it covers in (c), or kNone
  std::vector<std::uint32_t> boundary_;   // tet * 4 + face of the boundary triangles
  std::vector<std::uint32_t> boundary_tri_;  // their triangles in tris_
  std::vector<Tri> out_;                  // the boundary triangles, outward
  std::vector<std::uint32_t> bcomp_;      // per boundary triangle: its boundary component
  std::vector<double> bcomp_volume_;      // per boundary component: the volume it encloses (signed)
  std::vector<std::uint32_t> bcomp_vertex_;  // per boundary component: its smallest vertex
  std::vector<std::uint32_t> tet_comp_;   // per tet: its component's smallest tet
  Vec3 mesh_lo_ = Vec3::Zero(), mesh_hi_ = Vec3::Zero();
  BoxGrid tet_grid_;
  std::vector<std::uint32_t> nb_;         // per tet face: the neighbour's tet * 4 + face
  std::vector<std::uint64_t> edges_;      // distinct edges, sorted keys
  std::vector<std::uint32_t> adj_offset_, adj_;
  std::vector<std::uint32_t> vt_offset_, vt_;
  std::vector<std::vector<std::uint32_t>> chains_;
  std::vector<char> chain_ok_;
  std::vector<std::uint32_t> on_, tested_, tet_seen_;  // stamps: the face being checked
};

// ---- output ----

class Json {
 public:
  Json& key(std::string_view k) {
    prefix();
    out_ += '"';
    out_ += k;
    out_ += "\":";
    after_key_ = true;
    return *this;
  }
  Json& number(double x) {
    prefix();
    if (!std::isfinite(x)) {
      out_ += "null";
    } else {
      char buf[32];
      const auto r = std::to_chars(buf, buf + sizeof buf, x);
      out_.append(buf, r.ptr);
    }
    need_comma_ = true;
    return *this;
  }
  Json& integer(std::int64_t x) {
    prefix();
    out_ += std::to_string(x);
    need_comma_ = true;
    return *this;
  }
  Json& string(std::string_view v) {  // v holds no character that needs escaping
    prefix();
    out_ += '"';
    out_ += v;
    out_ += '"';
    need_comma_ = true;
    return *this;
  }
  Json& boolean(bool b) {
    prefix();
    out_ += b ? "true" : "false";
    need_comma_ = true;
    return *this;
  }
  Json& open(char c) {
    prefix();
    out_ += c;
    need_comma_ = false;
    return *this;
  }
  Json& close(char c) {
    out_ += c;
    need_comma_ = true;
    return *this;
  }
  Json& count(std::string_view k, const CheckCount& c) {
    key(k).open('{').key("count").integer(static_cast<std::int64_t>(c.count)).key("first").open('[');
    for (const auto& ids : c.first) {
      open('[');
      for (auto i : ids) integer(i);
      close(']');
    }
    return close(']').close('}');
  }
  std::string str() && { return std::move(out_); }

 private:
  void prefix() {
    if (after_key_) after_key_ = false;
    else if (need_comma_) out_ += ',';
  }
  std::string out_;
  bool need_comma_ = false;
  bool after_key_ = false;
};

std::string fmt(double x) {
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  if (std::isnan(x)) return "nan";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, 6);
  return std::string(buf, r.ptr);
}

std::string list_ids(const std::vector<std::vector<std::int64_t>>& first) {
  std::string s;
  for (const auto& ids : first) {
    s += s.empty() ? " (" : ", ";
    for (std::size_t i = 0; i < ids.size(); ++i) {
      if (i > 0) s += ' ';
      s += std::to_string(ids[i]);
    }
  }
  return s.empty() ? s : s + ")";
}

void line_if(std::string& s, const CheckCount& c, const char* what) {
  if (c.count == 0) return;
  s += "    " + std::to_string(c.count) + " " + what + list_ids(c.first) + "\n";
}

}  // namespace

CheckReport check_mesh(const Plc& plc, const TetMesh& mesh, const CheckOptions& options) {
  validate(mesh);
  if (!(options.kappa > 0) || !std::isfinite(options.kappa))
    throw std::invalid_argument("check_mesh: kappa must be a positive number");
  if (!(options.relative_tolerance >= 0) || !std::isfinite(options.relative_tolerance))
    throw std::invalid_argument("check_mesh: relative_tolerance must be a non-negative number");
  if (!(options.area_tolerance >= 0) || !std::isfinite(options.area_tolerance))
    throw std::invalid_argument("check_mesh: area_tolerance must be a non-negative number");
  if (mesh.tets.size() >= (std::size_t(1) << 30))
    throw std::invalid_argument("check_mesh: more than 2^30 tetrahedra");
  const int k = plc.scale_exponent();
  if (k == 0) return Checker(plc, mesh, options).run();
  // The Plc holds the input times 2^k (Plc::scale_exponent); so must the mesh, whose
  // files are in the input's coordinates, for the exact tests to agree with the mesher's.
  // The scaling is exact both ways; only the report's lengths and volumes go back.
  TetMesh scaled = mesh;
  for (auto& p : scaled.points)
    for (int i = 0; i < 3; ++i) p[i] = std::ldexp(p[i], k);
  CheckReport r = Checker(plc, scaled, options).run();
  r.tolerance = std::ldexp(r.tolerance, -k);
  r.triangulation.volume = std::ldexp(r.triangulation.volume, -3 * k);
  r.triangulation.hull_volume = std::ldexp(r.triangulation.hull_volume, -3 * k);
  return r;
}

std::string to_json(const CheckReport& r) {
  Json j;
  j.open('{');
  j.key("valid").boolean(r.valid());
  j.key("counts").open('{');
  j.key("vertices").integer(static_cast<std::int64_t>(r.num_vertices));
  j.key("tets").integer(static_cast<std::int64_t>(r.num_tets));
  j.key("triangles").integer(static_cast<std::int64_t>(r.num_triangles));
  j.key("boundary_triangles").integer(static_cast<std::int64_t>(r.num_boundary_triangles));
  j.key("interior_triangles").integer(static_cast<std::int64_t>(r.num_interior_triangles));
  j.key("edges").integer(static_cast<std::int64_t>(r.num_edges));
  j.key("plc_vertices").integer(static_cast<std::int64_t>(r.num_plc_vertices));
  j.key("plc_segments").integer(static_cast<std::int64_t>(r.num_plc_segments));
  j.key("plc_faces").integer(static_cast<std::int64_t>(r.num_plc_faces));
  j.close('}');
  j.key("tolerance").number(r.tolerance);

  const auto& a = r.triangulation;
  j.key("triangulation").open('{');
  j.key("passed").boolean(a.passed);
  j.key("covers").string(a.covers == CoverMode::domain ? "domain" : "hull");
  j.count("inverted_tets", a.inverted_tets);
  j.count("flat_tets", a.flat_tets);
  j.count("overshared_triangles", a.overshared_triangles);
  j.count("same_side_triangles", a.same_side_triangles);
  j.count("open_boundary_edges", a.open_boundary_edges);
  j.count("nonmanifold_boundary_vertices", a.nonmanifold_boundary_vertices);
  j.count("reflex_boundary_edges", a.reflex_boundary_edges);
  j.count("nonconvex_boundary_vertices", a.nonconvex_boundary_vertices);
  j.count("rounded_dents", a.rounded_dents);
  j.count("unused_vertices", a.unused_vertices);
  j.count("duplicate_vertices", a.duplicate_vertices);
  j.key("partially_tested_vertices").integer(static_cast<std::int64_t>(a.partially_tested_vertices));
  j.key("tet_components").integer(static_cast<std::int64_t>(a.tet_components));
  j.key("boundary_components").integer(static_cast<std::int64_t>(a.boundary_components));
  j.key("cover_count").integer(a.cover_count);
  j.key("volume").number(a.volume);
  j.key("hull_volume").number(a.hull_volume);
  j.count("pinched_boundary_edges", a.pinched_boundary_edges);
  j.key("regions").integer(static_cast<std::int64_t>(a.regions));
  j.count("boundary_off_faces", a.boundary_off_faces);
  j.count("boundary_overlaps", a.boundary_overlaps);
  j.key("cavities").integer(static_cast<std::int64_t>(a.cavities));
  j.count("filled_holes", a.filled_holes);
  j.count("cavities_without_holes", a.cavities_without_holes);
  j.close('}');

  j.key("delaunay").open('{');
  j.key("passed").boolean(r.delaunay.passed);
  j.count("violations", r.delaunay.violations);
  j.count("cospherical", r.delaunay.cospherical);
  j.key("max_violation_depth").number(r.delaunay.max_violation_depth);
  j.key("spheres_tested").boolean(r.delaunay.spheres_tested);
  j.count("sphere_violations", r.delaunay.sphere_violations);
  j.count("sphere_cospherical", r.delaunay.sphere_cospherical);
  j.key("max_sphere_violation_depth").number(r.delaunay.max_sphere_violation_depth);
  j.close('}');

  const auto& c = r.conformity;
  j.key("conformity").open('{');
  j.key("passed").boolean(c.passed);
  j.count("missing_vertices", c.missing_vertices);
  j.count("broken_segments", c.broken_segments);
  j.count("uncovered_faces", c.uncovered_faces);
  j.count("crossing_edges", c.crossing_edges);
  j.count("flat_tets_on_faces", c.flat_tets_on_faces);
  j.count("unlisted_faces", c.unlisted_faces);
  j.count("unlisted_edges", c.unlisted_edges);
  j.key("segment_edges").integer(static_cast<std::int64_t>(c.segment_edges));
  j.key("face_triangles").integer(static_cast<std::int64_t>(c.face_triangles));
  j.key("max_face_area_deviation").number(c.max_face_area_deviation);
  j.count("outside_vertices", c.outside_vertices);
  j.count("outside_segments", c.outside_segments);
  j.count("outside_face_cells", c.outside_face_cells);
  j.close('}');

  const auto& q = r.quality;
  j.key("quality").open('{');
  j.key("kappa").number(q.kappa);
  j.count("above_kappa", q.above_kappa);
  j.key("worst_ratio").number(q.worst_ratio);
  j.key("worst_ratio_tet").integer(q.worst_ratio_tet);
  j.key("min_dihedral").number(q.min_dihedral);
  j.key("max_dihedral").number(q.max_dihedral);
  j.key("ratio_bin_edges").open('[');
  for (double e : kRatioBinEdges) j.number(e);
  j.close(']');
  j.key("ratio_histogram").open('[');
  for (auto n : q.ratio_histogram) j.integer(static_cast<std::int64_t>(n));
  j.close(']');
  j.key("dihedral_bin_degrees").number(kDihedralBinDegrees);
  j.key("dihedral_histogram").open('[');
  for (auto n : q.dihedral_histogram) j.integer(static_cast<std::int64_t>(n));
  j.close(']');
  j.close('}');
  j.close('}');
  return std::move(j).str();
}

std::string summary(const CheckReport& r) {
  const auto n = [](std::uint64_t x) { return std::to_string(x); };
  const auto& a = r.triangulation;
  const auto& d = r.delaunay;
  const auto& c = r.conformity;
  const auto& q = r.quality;
  std::string s;
  s += "mesh: " + n(r.num_vertices) + " vertices, " + n(r.num_tets) + " tets, " +
       n(r.num_triangles) + " triangles (" + n(r.num_boundary_triangles) + " on the boundary), " +
       n(r.num_edges) + " edges\n";
  s += "input: " + n(r.num_plc_vertices) + " vertices, " + n(r.num_plc_segments) + " segments, " +
       n(r.num_plc_faces) + " faces; tolerance " + fmt(r.tolerance) + "\n";

  const bool domain = a.covers == CoverMode::domain;
  if (domain)
    s += std::string("(a) triangulation of a domain bounded by input faces: ") + (a.passed ? "ok" : "FAILED") +
         " (volume " + fmt(a.volume) + " in " + n(a.tet_components) + " components, " + n(a.regions) +
         " regions, " + n(a.boundary_components) + " boundary components, " + n(a.cavities) + " cavities)\n";
  else
    s += std::string("(a) triangulation of the convex hull: ") + (a.passed ? "ok" : "FAILED") +
         " (volume " + fmt(a.volume) + ", enclosed by the boundary " + fmt(a.hull_volume) + ")\n";
  line_if(s, a.inverted_tets, "inverted tets");
  line_if(s, a.flat_tets, "flat tets");
  line_if(s, a.overshared_triangles, "triangles in three or more tets");
  line_if(s, a.same_side_triangles, "triangles whose two tets overlap");
  if (domain) {
    if (a.open_boundary_edges.count > a.pinched_boundary_edges.count)
      s += "    " + n(a.open_boundary_edges.count - a.pinched_boundary_edges.count) +
           " boundary edges not closed (not as often one way round as the other; first non-manifold edges" +
           list_ids(a.open_boundary_edges.first) + ")\n";
    if (a.pinched_boundary_edges.count > 0 || a.nonmanifold_boundary_vertices.count > 0)
      s += "    note: the boundary is pinched at " + n(a.pinched_boundary_edges.count) + " edges" +
           list_ids(a.pinched_boundary_edges.first) + " and " + n(a.nonmanifold_boundary_vertices.count) +
           " vertices" + list_ids(a.nonmanifold_boundary_vertices.first) + " (parts of the domain touch there)\n";
    line_if(s, a.boundary_off_faces, "boundary triangles on no input face");
    line_if(s, a.boundary_overlaps, "boundary triangles met by another tet (triangle, tet)");
    line_if(s, a.filled_holes, "hole points of the input inside a tet (hole)");
    line_if(s, a.cavities_without_holes, "cavities holding no hole point of the input (a vertex of the cavity)");
  } else {
    line_if(s, a.open_boundary_edges, "boundary edges not closed (open or non-manifold)");
    line_if(s, a.nonmanifold_boundary_vertices, "boundary vertices whose triangles are not one disk");
    line_if(s, a.reflex_boundary_edges, "reflex boundary edges (boundary not convex)");
    line_if(s, a.nonconvex_boundary_vertices, "non-convex boundary vertices (vertex, neighbour beyond)");
  }
  if (!domain && a.rounded_dents.count > 0)
    s += "    note: " + n(a.rounded_dents.count) +
         " inward bends within the tolerance at Steiner points accepted as rounding" +
         list_ids(a.rounded_dents.first) + "\n";
  line_if(s, a.unused_vertices, "unused vertices");
  line_if(s, a.duplicate_vertices, "duplicate vertices");
  if (!domain && a.tet_components != 1 && r.num_tets > 0) s += "    " + n(a.tet_components) + " face-connected components of tets\n";
  if (!domain && a.boundary_components != 1 && r.num_tets > 0) s += "    " + n(a.boundary_components) + " boundary components\n";
  if (a.cover_count != 1 && r.num_tets > 0)
    s += a.cover_count < 0 ? "    no generic test point found\n"
                           : "    a generic point is covered by " + std::to_string(a.cover_count) + " tets\n";
  if (r.num_tets == 0) s += "    no tets\n";
  if (a.partially_tested_vertices > 0)
    s += "    note: " + n(a.partially_tested_vertices) + " boundary vertices of high degree tested at their edges only\n";

  s += std::string("(b) Delaunay: ") + (d.passed ? "ok" : "FAILED") + " (" + n(d.violations.count) +
       " of " + n(r.num_interior_triangles) + " interior triangles not locally Delaunay, " +
       n(d.cospherical.count) + " cospherical" +
       (d.violations.count > 0 ? ", deepest violation " + fmt(d.max_violation_depth) + " of the radius" : "") +
       ")\n";
  line_if(s, d.violations, "violations (tet, neighbour, its vertex inside the sphere)");
  if (d.spheres_tested) {
    s += "    every tet's circumsphere against every vertex: " + n(d.sphere_violations.count) +
         " vertices inside, " + n(d.sphere_cospherical.count) + " on the sphere" +
         (d.sphere_violations.count > 0 ? ", deepest " + fmt(d.max_sphere_violation_depth) + " of the radius" : "") + "\n";
    line_if(s, d.sphere_violations, "vertices inside a tet's circumsphere (tet, vertex)");
  }

  s += std::string("(c) conformity to the input: ") + (c.passed ? "ok" : "FAILED") + " (" +
       n(r.num_plc_segments - c.broken_segments.count) + "/" + n(r.num_plc_segments) +
       " segments as " + n(c.segment_edges) + " edges, " +
       n(r.num_plc_faces - c.uncovered_faces.count) + "/" + n(r.num_plc_faces) + " faces as " +
       n(c.face_triangles) + " triangles, largest face area deviation " +
       fmt(c.max_face_area_deviation) + ")\n";
  line_if(s, c.missing_vertices, "input vertices missing from the mesh");
  line_if(s, c.broken_segments, "segments not a chain of mesh edges (segment, vertex reached)");
  line_if(s, c.uncovered_faces, "faces not a union of mesh triangles (face[, edge where it fails])");
  line_if(s, c.crossing_edges, "mesh edges crossing a face (edge, face)");
  line_if(s, c.flat_tets_on_faces, "tets lying flat in a face, all four vertices on it (tet, face)");
  line_if(s, c.unlisted_faces, "listed boundary triangles that are no mesh triangle");
  line_if(s, c.unlisted_edges, "listed subsegments that are no mesh edge");
  if (c.outside_vertices.count + c.outside_segments.count + c.outside_face_cells.count > 0)
    s += "    note: outside the domain (not required): " + n(c.outside_vertices.count) + " vertices" +
         list_ids(c.outside_vertices.first) + ", " + n(c.outside_segments.count) + " segments" +
         list_ids(c.outside_segments.first) + ", " + n(c.outside_face_cells.count) + " face cells" +
         list_ids(c.outside_face_cells.first) + "\n";

  s += "(d) quality: worst radius-edge ratio " + fmt(q.worst_ratio) + " (tet " +
       std::to_string(q.worst_ratio_tet) + "), " + n(q.above_kappa.count) + " tets above " +
       fmt(q.kappa) + "; dihedral angles " + fmt(q.min_dihedral) + " to " + fmt(q.max_dihedral) +
       " degrees\n";
  s += "    radius-edge:";
  for (std::size_t i = 0; i < q.ratio_histogram.size(); ++i) {
    if (q.ratio_histogram[i] == 0) continue;
    s += " [" + fmt(kRatioBinEdges[i]) +
         (i + 1 < kRatioBinEdges.size() ? "," + fmt(kRatioBinEdges[i + 1]) + ")" : ",inf)") + " " +
         n(q.ratio_histogram[i]);
  }
  s += "\n    dihedral:";
  for (int i = 0; i < kDihedralBins; ++i) {
    if (q.dihedral_histogram[static_cast<std::size_t>(i)] == 0) continue;
    s += " [" + fmt(i * kDihedralBinDegrees) + "," + fmt((i + 1) * kDihedralBinDegrees) + ") " +
         n(q.dihedral_histogram[static_cast<std::size_t>(i)]);
  }
  s += std::string("\nresult: ") + (r.valid() ? "valid" : "INVALID") + "\n";
  return s;
}

}  // namespace sharpmesh
