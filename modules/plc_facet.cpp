#include "sharpmesh/modules/detail/plc_facet.hpp"

#include "sharpmesh/kernels/predicates.hpp"
#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/log.hpp"
#include "sharpmesh/modules/detail/plc_exact.hpp"
#include "sharpmesh/modules/detail/plc_messages.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <deque>
#include <numeric>
#include <stdexcept>

namespace sharpmesh::detail {
namespace {

using Pt2 = std::array<double, 2>;

// A 2D triangulation of a point set with constraint edges, built exactly: a sweep-line
// convex-hull triangulation (points in lexicographic order, each joined to the hull edges
// it sees), then every constraint inserted by Sloan's edge flipping. Triangles are
// counterclockwise; n[i] is the neighbour across the edge opposite v[i] (-1 on the hull)
// and bit i of c says that edge is a constraint.
class Cdt2 {
 public:
  struct Tri {
    int v[3];
    int n[3];
    std::uint8_t c;
  };
  enum class Status { ok, duplicate, collinear, vertex_on_edge, crossing };
  struct Result {
    Status status = Status::ok;
    int a = -1, b = -1;  // offending vertices (duplicate pair, the vertex, or the crossed edge)
  };

  std::vector<Pt2> p;
  std::vector<Tri> t;

  void reset() {
    p.clear();
    t.clear();
  }

  int orient(int a, int b, int c) const {
    return to_int(orient2d(p[a].data(), p[b].data(), p[c].data()));
  }

  static int index_of(const Tri& tri, int a) {
    return tri.v[0] == a ? 0 : tri.v[1] == a ? 1 : tri.v[2] == a ? 2 : -1;
  }
  // The edge {a, b} of triangle tt (the index of the vertex opposite it), or -1.
  int edge_index(int tt, int a, int b) const {
    const Tri& tri = t[tt];
    for (int i = 0; i < 3; ++i) {
      const int x = tri.v[(i + 1) % 3], y = tri.v[(i + 2) % 3];
      if ((x == a && y == b) || (x == b && y == a)) return i;
    }
    return -1;
  }
  bool constrained(int tt, int i) const { return (t[tt].c >> i) & 1; }

  Result triangulate() {
    const int n = static_cast<int>(p.size());
    order_.resize(n);
    std::iota(order_.begin(), order_.end(), 0);
    std::sort(order_.begin(), order_.end(), [&](int a, int b) { return p[a] < p[b]; });
    for (int i = 0; i + 1 < n; ++i) {
      if (p[order_[i]] == p[order_[i + 1]]) return {Status::duplicate, order_[i], order_[i + 1]};
    }
    if (n < 3) return {Status::collinear};
    int m = 2;
    while (m < n && orient(order_[0], order_[1], order_[m]) == 0) ++m;
    if (m == n) return {Status::collinear};
    t.clear();
    vt_.assign(n, -1);
    next_.assign(n, -1);
    prev_.assign(n, -1);
    hull_tri_.assign(n, -1);
    const int apex = order_[m];
    const int s = orient(order_[0], order_[1], apex);
    for (int j = 0; j + 1 < m; ++j) {
      const int a = order_[j], b = order_[j + 1];
      const int tt = s > 0 ? add_tri(a, b, apex) : add_tri(b, a, apex);
      if (j > 0) link(tt - 1, tt, a, apex);
    }
    if (s > 0) {  // hull o0 -> o1 -> ... -> o(m-1) -> apex -> o0
      for (int j = 0; j + 1 < m; ++j) set_hull(order_[j], order_[j + 1], j);
      set_hull(order_[m - 1], apex, m - 2);
      set_hull(apex, order_[0], 0);
    } else {  // hull o0 -> apex -> o(m-1) -> ... -> o1 -> o0
      set_hull(order_[0], apex, 0);
      set_hull(apex, order_[m - 1], m - 2);
      for (int j = 1; j < m; ++j) set_hull(order_[j], order_[j - 1], j - 1);
    }
    for (int q = m + 1; q < n; ++q) add_outside(order_[q], order_[q - 1]);
    return {};
  }

  // Finds the triangle with edge {a, b}: (triangle, edge index) or (-1, -1).
  std::pair<int, int> find_edge(int a, int b) const {
    std::pair<int, int> found{-1, -1};
    around(a, [&](int tt) {
      const int i = edge_index(tt, a, b);
      if (i >= 0) found = {tt, i};
      return i >= 0;
    });
    return found;
  }

  void set_constrained(int tt, int i) {
    t[tt].c |= std::uint8_t(1u << i);
    const int nb = t[tt].n[i];
    if (nb >= 0) {
      const int j = edge_index(nb, t[tt].v[(i + 1) % 3], t[tt].v[(i + 2) % 3]);
      t[nb].c |= std::uint8_t(1u << j);
    }
  }

  // Inserts constraint edge (a, b). Fails (leaving the triangulation valid but possibly
  // flipped) when a vertex lies on the open segment or the segment crosses a constraint.
  Result insert_constraint(int a, int b) {
    if (auto [te, ie] = find_edge(a, b); te >= 0) {
      set_constrained(te, ie);
      return {};
    }
    int t0 = -1, x = -1, y = -1;
    Result res;
    around(a, [&](int tt) {
      const int i = index_of(t[tt], a);
      const int pv = t[tt].v[(i + 1) % 3], qv = t[tt].v[(i + 2) % 3];
      const int op = orient(a, pv, b), oq = orient(a, qv, b);
      if (op == 0 && same_direction(a, pv, b)) {
        res = {Status::vertex_on_edge, pv};
        return true;
      }
      if (oq == 0 && same_direction(a, qv, b)) {
        res = {Status::vertex_on_edge, qv};
        return true;
      }
      if (op > 0 && oq < 0) {
        t0 = tt;
        x = pv;  // right of a -> b
        y = qv;  // left of a -> b
        return true;
      }
      return false;
    });
    if (res.status != Status::ok) return res;
    if (t0 < 0) throw std::logic_error("Cdt2: no triangle around a vertex sees the constraint");
    crossed_.clear();
    for (int tt = t0;;) {
      const int i = edge_index(tt, x, y);
      if (constrained(tt, i)) return {Status::crossing, x, y};
      crossed_.push_back({x, y});
      const int u = t[tt].n[i];
      if (u < 0) throw std::logic_error("Cdt2: constraint leaves the convex hull");
      const int c = t[u].v[edge_index(u, x, y)];
      if (c == b) break;
      const int oc = orient(a, b, c);
      if (oc == 0) return {Status::vertex_on_edge, c};
      (oc > 0 ? y : x) = c;
      tt = u;
    }
    // Sloan (1993): flip crossing edges whose quadrilateral is strictly convex until none
    // crosses; this terminates, the limit only guards against a broken invariant.
    std::deque<std::array<int, 2>> queue(crossed_.begin(), crossed_.end());
    const std::size_t k = queue.size();
    const std::size_t limit = 1000 + 20 * k * k;
    for (std::size_t guard = 0; !queue.empty(); ++guard) {
      if (guard > limit) throw std::logic_error("Cdt2: constraint insertion did not terminate");
      const auto [ex, ey] = queue.front();
      queue.pop_front();
      const auto [tt, i] = find_edge(ex, ey);
      if (tt < 0) throw std::logic_error("Cdt2: lost a crossing edge");
      const int u = t[tt].n[i];
      const int c = t[tt].v[i];
      const int d = t[u].v[edge_index(u, ex, ey)];
      if (orient(c, d, ex) * orient(c, d, ey) < 0) {
        flip(tt, i);
        if (c != a && c != b && d != a && d != b && orient(a, b, c) * orient(a, b, d) < 0)
          queue.push_back({c, d});
      } else {
        queue.push_back({ex, ey});
      }
    }
    const auto [te, ie] = find_edge(a, b);
    if (te < 0) throw std::logic_error("Cdt2: constraint missing after flips");
    set_constrained(te, ie);
    return {};
  }

  int triangle_at(int v) const { return vt_[v]; }

  // Calls f(triangle) for the triangles around vertex a until f returns true.
  template <class F>
  void around(int a, F&& f) const {
    const int t0 = vt_[a];
    if (t0 < 0) return;
    int tt = t0;
    do {
      if (f(tt)) return;
      tt = t[tt].n[(index_of(t[tt], a) + 1) % 3];  // counterclockwise about a
    } while (tt >= 0 && tt != t0);
    if (tt == t0) return;
    for (tt = t[t0].n[(index_of(t[t0], a) + 2) % 3]; tt >= 0;
         tt = t[tt].n[(index_of(t[tt], a) + 2) % 3]) {  // clockwise from t0
      if (f(tt)) return;
    }
  }

 private:
  int add_tri(int a, int b, int c) {
    const int id = static_cast<int>(t.size());
    t.push_back({{a, b, c}, {-1, -1, -1}, 0});
    vt_[a] = vt_[b] = vt_[c] = id;
    return id;
  }
  void link(int t1, int t2, int a, int b) {
    const int i = edge_index(t1, a, b), j = edge_index(t2, a, b);
    t[t1].n[i] = t2;
    t[t2].n[j] = t1;
  }
  void set_hull(int a, int b, int tt) {
    next_[a] = b;
    prev_[b] = a;
    hull_tri_[a] = tt;
  }
  // Joins p (lexicographically after every vertex so far) to the hull edges it sees;
  // `last`, the previous point, is on the hull and one of its edges is visible.
  void add_outside(int pv, int last) {
    const auto visible = [&](int a, int b) { return orient(a, b, pv) < 0; };
    const int n = static_cast<int>(p.size());
    int h1 = last, h0 = last;
    for (int g = 0; visible(h1, next_[h1]); ++g) {
      if (g > n) throw std::logic_error("Cdt2: whole hull visible");
      h1 = next_[h1];
    }
    for (int g = 0; visible(prev_[h0], h0); ++g) {
      if (g > n) throw std::logic_error("Cdt2: whole hull visible");
      h0 = prev_[h0];
    }
    if (h0 == h1) throw std::logic_error("Cdt2: no visible hull edge");
    int first = -1, prev_t = -1;
    for (int a = h0; a != h1; a = next_[a]) {
      const int b = next_[a];
      const int tt = add_tri(a, pv, b);
      link(tt, hull_tri_[a], a, b);
      if (prev_t >= 0) link(prev_t, tt, a, pv);
      if (first < 0) first = tt;
      prev_t = tt;
    }
    for (int a = next_[h0]; a != h1;) {
      const int nx = next_[a];
      next_[a] = prev_[a] = hull_tri_[a] = -1;
      a = nx;
    }
    next_[h0] = pv;
    prev_[pv] = h0;
    next_[pv] = h1;
    prev_[h1] = pv;
    hull_tri_[h0] = first;
    hull_tri_[pv] = prev_t;
  }
  // Collinear a, x, b: does x - a point the same way as b - a?
  bool same_direction(int a, int x, int b) const {
    for (int i = 0; i < 2; ++i) {
      if (p[x][i] != p[a][i]) return (p[x][i] > p[a][i]) == (p[b][i] > p[a][i]);
    }
    return false;
  }
  void replace_neighbor(int tt, int old_n, int new_n) {
    if (tt < 0) return;
    for (int i = 0; i < 3; ++i) {
      if (t[tt].n[i] == old_n) {
        t[tt].n[i] = new_n;
        return;
      }
    }
  }
  // Flips the edge opposite v[i] of triangle tt: (c, x, y) + (d, y, x) -> (c, x, d) + (c, d, y).
  void flip(int tt, int i) {
    const Tri T = t[tt];
    const int c = T.v[i], x = T.v[(i + 1) % 3], y = T.v[(i + 2) % 3];
    const int u = T.n[i];
    const Tri U = t[u];
    const int j = edge_index(u, x, y);
    const int d = U.v[j];
    const int n_yc = T.n[(i + 1) % 3], n_cx = T.n[(i + 2) % 3];
    const int n_xd = U.n[(j + 1) % 3], n_dy = U.n[(j + 2) % 3];
    const int f_yc = (T.c >> ((i + 1) % 3)) & 1, f_cx = (T.c >> ((i + 2) % 3)) & 1;
    const int f_xd = (U.c >> ((j + 1) % 3)) & 1, f_dy = (U.c >> ((j + 2) % 3)) & 1;
    t[tt] = {{c, x, d}, {n_xd, u, n_cx}, std::uint8_t(f_xd | (f_cx << 2))};
    t[u] = {{c, d, y}, {n_dy, n_yc, tt}, std::uint8_t(f_dy | (f_yc << 1))};
    replace_neighbor(n_xd, u, tt);
    replace_neighbor(n_yc, tt, u);
    vt_[c] = vt_[x] = vt_[d] = tt;
    vt_[y] = u;
  }

  std::vector<int> order_, vt_, next_, prev_, hull_tri_;
  std::vector<std::array<int, 2>> crossed_;
};

std::uint64_t edge_key(Index a, Index b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t(a) << 32) | b;
}

// Splits a closed loop that visits a vertex twice into simple loops.
void split_loop(const std::vector<Index>& loop, std::vector<std::vector<Index>>& out) {
  std::vector<Index> path;
  for (Index w : loop) {
    auto it = std::find(path.begin(), path.end(), w);
    if (it != path.end()) {
      out.emplace_back(it, path.end());
      path.erase(it + 1, path.end());
    } else {
      path.push_back(w);
    }
  }
  if (path.size() >= 3) out.push_back(std::move(path));
}

}  // namespace

FacetFace build_facet(const PlcInput& in, std::size_t index, double planarity_tolerance,
                      int scale_exponent) {
  const PlcInput::Facet& facet = in.facets[index];
  const auto& P = in.points;
  const std::string name = "facet " + std::to_string(index);
  const auto fail = [&](const std::string& what) {
    throw InputError(in.source, facet.line, name + ": " + what);
  };
  FacetFace out;

  if (facet.polygons.empty()) fail("has no polygons");
  bool closed = false;
  std::vector<std::uint64_t> seen;
  for (std::size_t pi = 0; pi < facet.polygons.size(); ++pi) {
    const auto& poly = facet.polygons[pi];
    const std::string pname = "polygon " + std::to_string(pi);
    if (poly.empty()) fail(pname + " has no vertices");
    const std::size_t m = poly.size();
    const std::size_t num_edges = m == 1 ? 0 : m == 2 ? 1 : m;
    for (std::size_t k = 0; k < num_edges; ++k) {
      const Index a = poly[k], b = poly[(k + 1) % m];
      if (a == b)
        fail(pname + " has a zero-length edge: " + vertex_name(in, a) + " twice in a row");
      out.edges.push_back(a < b ? std::array<Index, 2>{a, b} : std::array<Index, 2>{b, a});
    }
    if (m >= 3) {
      closed = true;
      std::vector<Index> distinct(poly.begin(), poly.end());
      std::sort(distinct.begin(), distinct.end());
      distinct.erase(std::unique(distinct.begin(), distinct.end()), distinct.end());
      if (distinct.size() < 3)
        fail(pname + " has fewer than 3 distinct vertices (" + std::to_string(distinct.size()) +
             ")");
      const Index a = distinct[0], b = distinct[1];
      bool flat = true;
      for (std::size_t k = 2; k < distinct.size() && flat; ++k) flat = collinear(P[a], P[b], P[distinct[k]]);
      if (flat) fail(pname + " has zero area (its " + std::to_string(distinct.size()) +
                     " vertices are collinear)");
    }
  }
  // Distinct edges in order of first appearance.
  {
    std::vector<std::pair<std::uint64_t, std::size_t>> keyed(out.edges.size());
    for (std::size_t i = 0; i < out.edges.size(); ++i)
      keyed[i] = {edge_key(out.edges[i][0], out.edges[i][1]), i};
    std::sort(keyed.begin(), keyed.end());
    std::vector<char> keep(out.edges.size(), 1);
    for (std::size_t i = 1; i < keyed.size(); ++i)
      if (keyed[i].first == keyed[i - 1].first) keep[keyed[i].second] = 0;
    std::size_t w = 0;
    for (std::size_t i = 0; i < out.edges.size(); ++i)
      if (keep[i]) out.edges[w++] = out.edges[i];
    out.edges.resize(w);
  }
  if (!closed) return out;  // only points and segments: no face
  out.has_face = true;

  // Local vertex numbering.
  std::vector<Index> verts;
  for (const auto& poly : facet.polygons) verts.insert(verts.end(), poly.begin(), poly.end());
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  const auto local = [&](Index g) {
    return static_cast<int>(std::lower_bound(verts.begin(), verts.end(), g) - verts.begin());
  };

  // The plane: Newell normal of the largest polygon, through its centroid.
  Vec3 n0 = Vec3::Zero(), origin = Vec3::Zero();
  double best_norm = -1;
  for (const auto& poly : facet.polygons) {
    if (poly.size() < 3) continue;
    Vec3 n = Vec3::Zero(), c = Vec3::Zero();
    const Vec3& o = P[poly[0]];
    for (std::size_t k = 0; k < poly.size(); ++k) {
      n += (P[poly[k]] - o).cross(P[poly[(k + 1) % poly.size()]] - o);
      c += P[poly[k]];
    }
    if (best_norm < 0 || n.squaredNorm() > best_norm) {
      best_norm = n.squaredNorm();
      n0 = n;
      origin = c / double(poly.size());
    }
  }
  if (!(n0.squaredNorm() > 0)) {  // the products underflowed: take the exact plane axis
    for (const auto& poly : facet.polygons) {
      if (poly.size() < 3) continue;
      for (std::size_t k = 2; k < poly.size(); ++k) {
        const int ax = plane_axis(P[poly[0]], P[poly[1]], P[poly[k]]);
        if (ax >= 0) {
          n0 = Vec3::Unit(ax);
          break;
        }
      }
      if (n0.squaredNorm() > 0) break;
    }
  }
  const Vec3 nhat = n0.normalized();
  if (verts.size() > 3) {  // three points are always coplanar
    double worst = -1;
    Index worst_v = 0;
    for (Index g : verts) {
      const double dev = std::abs((P[g] - origin).dot(nhat));
      if (dev > worst) {
        worst = dev;
        worst_v = g;
      }
    }
    if (worst > planarity_tolerance)
      fail(vertex_name(in, worst_v) + " is " + fmt_double(std::ldexp(worst, -scale_exponent)) +
           " off the facet's plane (tolerance " +
           fmt_double(std::ldexp(planarity_tolerance, -scale_exponent)) + ")");
  }

  int axes[3] = {0, 1, 2};
  std::sort(axes, axes + 3, [&](int a, int b) { return std::abs(n0[a]) > std::abs(n0[b]); });
  const auto finish_frame = [&](int k) {
    Vec3 n = nhat;
    if (!(n[k] > 0)) n = n[k] < 0 ? Vec3(-n) : Vec3::Unit(k);
    out.normal = n;
    out.origin = origin;
    const auto& l0 = out.loops.front();
    Vec3 e = P[l0[1]] - P[l0[0]];
    e -= e.dot(n) * n;
    if (!(e.squaredNorm() > 0)) e = n.unitOrthogonal();
    out.u = e.normalized();
    out.v = n.cross(out.u);
  };

  // Fast path: a single triangle.
  if (facet.polygons.size() == 1 && facet.polygons[0].size() == 3 && facet.holes.empty()) {
    const auto& poly = facet.polygons[0];
    const Index a = poly[0], b = poly[1], c = poly[2];
    const int k = plane_axis(P[a], P[b], P[c]);
    const bool ccw = orient2d_drop(P[a], P[b], P[c], k) == Sign::positive;
    out.loops.push_back(ccw ? std::vector<Index>{a, b, c} : std::vector<Index>{a, c, b});
    out.triangles.push_back(ccw ? std::array<Index, 3>{a, b, c} : std::array<Index, 3>{a, c, b});
    out.boundary_edges = out.edges;
    out.vertices = verts;
    finish_frame(k);
    return out;
  }

  thread_local Cdt2 cdt;
  int k = -1;
  Cdt2::Result failure;
  for (int ax : axes) {
    cdt.reset();
    cdt.p.reserve(verts.size());
    for (Index g : verts) cdt.p.push_back({P[g][(ax + 1) % 3], P[g][(ax + 2) % 3]});
    const Cdt2::Result r = cdt.triangulate();
    if (r.status == Cdt2::Status::ok) {
      k = ax;
      break;
    }
    if (failure.status == Cdt2::Status::ok) failure = r;
  }
  if (k < 0) {
    if (failure.status == Cdt2::Status::duplicate)
      fail(vertex_name(in, verts[failure.a]) + " and " + vertex_name(in, verts[failure.b]) +
           " coincide in the facet's plane (the facet is too far from planar)");
    fail("has zero area (its vertices are collinear)");
  }
  for (const auto& e : out.edges) {
    const Cdt2::Result r = cdt.insert_constraint(local(e[0]), local(e[1]));
    const std::string ename = "edge " + fmt_vertex_pair(in, e[0], e[1]);
    if (r.status == Cdt2::Status::vertex_on_edge)
      fail(vertex_name(in, verts[r.a]) + " lies on " + ename + " without being its endpoint");
    if (r.status == Cdt2::Status::crossing)
      fail(ename + " crosses edge " + fmt_vertex_pair(in, verts[r.a], verts[r.b]) + " of the same facet");
  }

  // Regions of the arrangement: components of triangles across unconstrained edges. A
  // component with an unconstrained hull edge is (part of) the unbounded region.
  const int nt = static_cast<int>(cdt.t.size());
  std::vector<int> comp(nt, -1);
  std::vector<char> comp_out;
  {
    std::vector<int> stack;
    int nc = 0;
    for (int s = 0; s < nt; ++s) {
      if (comp[s] >= 0) continue;
      bool outside = false;
      comp[s] = nc;
      stack.push_back(s);
      while (!stack.empty()) {
        const int tt = stack.back();
        stack.pop_back();
        for (int i = 0; i < 3; ++i) {
          if (cdt.constrained(tt, i)) continue;
          const int nb = cdt.t[tt].n[i];
          if (nb < 0) {
            outside = true;
          } else if (comp[nb] < 0) {
            comp[nb] = nc;
            stack.push_back(nb);
          }
        }
      }
      comp_out.push_back(outside);
      ++nc;
    }
  }
  // The unbounded regions, before the holes remove any: a hole point in one of them lies
  // outside the facet, which TetGen ignores too, but it is most likely a mistake.
  const std::vector<char> unbounded = comp_out;
  for (std::size_t h = 0; h < facet.holes.size(); ++h) {
    const Vec3& hp = facet.holes[h];
    const Pt2 q{hp[(k + 1) % 3], hp[(k + 2) % 3]};
    const Vec3 hp_input(std::ldexp(hp.x(), -scale_exponent), std::ldexp(hp.y(), -scale_exponent),
                        std::ldexp(hp.z(), -scale_exponent));
    const std::string hname = "hole point " + std::to_string(h) + " " + fmt_point(hp_input);
    bool found = false;
    for (int tt = 0; tt < nt; ++tt) {
      const auto& tri = cdt.t[tt];
      int o[3], zeros = 0;
      bool inside = true;
      for (int i = 0; i < 3 && inside; ++i) {
        o[i] = to_int(orient2d(cdt.p[tri.v[(i + 1) % 3]].data(), cdt.p[tri.v[(i + 2) % 3]].data(),
                               q.data()));
        inside = o[i] >= 0;
        zeros += o[i] == 0;
      }
      if (!inside) continue;
      if (zeros >= 2) {
        for (int i = 0; i < 3; ++i)
          if (o[i] != 0) fail(hname + " coincides with " + vertex_name(in, verts[tri.v[i]]));
      }
      if (zeros == 1) {
        const int i = o[0] == 0 ? 0 : o[1] == 0 ? 1 : 2;
        if (cdt.constrained(tt, i))
          fail(hname + " lies on edge " +
               fmt_vertex_pair(in, verts[tri.v[(i + 1) % 3]], verts[tri.v[(i + 2) % 3]]));
      }
      found = !unbounded[comp[tt]];
      comp_out[comp[tt]] = 1;  // removed (a no-op when already outside)
      break;
    }
    if (!found) {
      const std::vector<int>* lines =
          index < in.facet_hole_lines.size() ? &in.facet_hole_lines[index] : nullptr;
      const int line = lines && h < lines->size() && (*lines)[h] > 0 ? (*lines)[h] : facet.line;
      logger()->warn("{}{}: {}: {} lies outside the facet (in no region its polygons bound), so "
                     "it removes nothing and is ignored",
                     in.source, line > 0 ? ":" + std::to_string(line) : std::string(), name,
                     hname);
    }
  }
  std::vector<char> kept(nt);
  bool any = false;
  for (int tt = 0; tt < nt; ++tt) any |= (kept[tt] = !comp_out[comp[tt]]) != 0;
  if (!any)
    fail(facet.holes.empty() ? "its polygons enclose no area"
                             : "encloses no area: every region of its polygons contains a "
                               "hole point");

  for (const auto& e : out.edges) {
    const auto [tt, i] = cdt.find_edge(local(e[0]), local(e[1]));
    const int nb = cdt.t[tt].n[i];
    const bool a = kept[tt], b = nb >= 0 && kept[nb];
    if (a && b)
      out.interior_edges.push_back(e);
    else if (a || b)
      out.boundary_edges.push_back(e);
  }

  // Boundary loops: half-edges with the region on their left, each followed by the next
  // one clockwise about its head through the region.
  {
    const auto is_boundary = [&](int tt, int i) {
      if (!kept[tt] || !cdt.constrained(tt, i)) return false;
      const int nb = cdt.t[tt].n[i];
      return nb < 0 || !kept[nb];
    };
    std::vector<char> visited(3 * std::size_t(nt), 0);
    for (int s = 0; s < nt; ++s) {
      for (int si = 0; si < 3; ++si) {
        if (visited[3 * s + si] || !is_boundary(s, si)) continue;
        std::vector<Index> loop;
        int tt = s, e = si;
        for (std::size_t guard = 0;; ++guard) {
          if (guard > 3 * std::size_t(nt) + 3) throw std::logic_error("facet loop tracing failed");
          visited[3 * tt + e] = 1;
          const int head = cdt.t[tt].v[(e + 2) % 3];
          loop.push_back(verts[head]);
          // Rotate clockwise about head from this edge to the next boundary half-edge.
          int cur = tt, kk = (e + 2) % 3;
          for (std::size_t g2 = 0;; ++g2) {
            if (g2 > std::size_t(nt)) throw std::logic_error("facet loop tracing failed");
            const int exit_edge = (kk + 2) % 3;
            if (is_boundary(cur, exit_edge)) {
              tt = cur;
              e = exit_edge;
              break;
            }
            cur = cdt.t[cur].n[exit_edge];
            kk = Cdt2::index_of(cdt.t[cur], head);
          }
          if (tt == s && e == si) break;
        }
        // loop lists heads; rotate so it starts at the tail of the first half-edge.
        std::rotate(loop.begin(), loop.end() - 1, loop.end());
        split_loop(loop, out.loops);
      }
    }
  }

  std::vector<char> in_face(verts.size(), 0), on_segment(verts.size(), 0);
  for (int tt = 0; tt < nt; ++tt) {
    if (!kept[tt]) continue;
    const auto& tri = cdt.t[tt];
    for (int i = 0; i < 3; ++i) in_face[tri.v[i]] = 1;
    out.triangles.push_back({verts[tri.v[0]], verts[tri.v[1]], verts[tri.v[2]]});
  }
  for (const auto* list : {&out.boundary_edges, &out.interior_edges})
    for (const auto& e : *list) on_segment[local(e[0])] = on_segment[local(e[1])] = 1;
  for (std::size_t i = 0; i < verts.size(); ++i) {
    if (!in_face[i]) continue;
    out.vertices.push_back(verts[i]);
    if (!on_segment[i]) out.isolated_points.push_back(verts[i]);
  }
  finish_frame(k);
  return out;
}

}  // namespace sharpmesh::detail
