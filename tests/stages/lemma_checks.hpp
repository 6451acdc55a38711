// Brute-force feature sizes and checks for the lemma tests of the segment stages
// (Rand & Walkington, Definitions 2 and 3, Lemmas 4 and 5), written independently of the
// code under test: they look at the Plc's points and segments and at the mesh's points,
// not at the store's witness tests.
//
// Distances are computed in double. That is fine for a bound check: the lemmas are
// inequalities between lengths, and every comparison is made with a relative slack
// kLemmaSlack (1e-9, far above the rounding of the constructed points, ~1e-16 relative,
// and far below any real violation).
#pragma once

#include "sharpmesh/modules/mesh_store.hpp"
#include "sharpmesh/modules/plc.hpp"
#include "tests/test_inputs.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace sharpmesh::test {

inline constexpr double kLemmaSlack = 1e-9;

// Input `name` (a generator name, or "real/<file>" of the corpus: tests/test_inputs.hpp).
inline Plc load_plc(const std::string& name, double box_margin = 0.1) {
  return test_plc(name, box_margin);
}

inline double point_segment_distance(const Vec3& x, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double l2 = d.squaredNorm();
  double t = l2 > 0 ? (x - a).dot(d) / l2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (x - (a + t * d)).norm();
}

// Minimum over t in [0, 1] of a convex function, by golden-section search (the
// endpoints are evaluated too).
template <class F>
double minimize_convex(F&& f) {
  const double g = (std::sqrt(5.0) - 1) / 2;
  double lo = 0, hi = 1;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  for (int i = 0; i < 90; ++i) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = f(x2);
    }
  }
  return std::min({f1, f2, f(0.0), f(1.0)});
}

// An input feature of dimension <= 1: a Plc vertex (a == b) or a Plc segment.
struct Feature {
  FeatureDim dim;
  Index id;
  Index va, vb;  // Plc vertex ids (va == vb == id for a vertex)
  Vec3 a, b;
};

inline std::vector<Feature> dim1_features(const Plc& plc) {
  std::vector<Feature> out;
  for (Index v = 0; v < plc.num_points(); ++v)
    out.push_back({FeatureDim::vertex, v, v, v, plc.point(v), plc.point(v)});
  for (Index s = 0; s < plc.num_segments(); ++s) {
    const PlcSegment& seg = plc.segment(s);
    out.push_back({FeatureDim::segment, s, seg.a, seg.b, plc.point(seg.a), plc.point(seg.b)});
  }
  return out;
}

// Disjointness from the Plc's geometry alone: input features meet only at shared vertices.
inline bool disjoint(const Feature& f, const Feature& g) {
  if (f.dim == g.dim && f.id == g.id) return false;
  for (Index x : {f.va, f.vb})
    for (Index y : {g.va, g.vb})
      if (x == y) return false;
  return true;
}

inline double distance_to(const Vec3& x, const Feature& f) {
  return f.dim == FeatureDim::vertex ? (x - f.a).norm() : point_segment_distance(x, f.a, f.b);
}

// dist(segment [p, q], feature f): the distance to f is convex along the segment.
inline double distance(const Vec3& p, const Vec3& q, const Feature& f) {
  return minimize_convex([&](double t) { return distance_to(p + t * (q - p), f); });
}

// 1-mesh feature size of the subsegment [p, q] of input segment `seg` that contains
// neither endpoint of `seg`: inf over x of the radius of the smallest ball about x that
// touches two input features of dimension <= 1. One of them may be the segment itself
// (radius 0), so it is the distance to the nearest other feature.
inline double mfs1(const std::vector<Feature>& features, Index seg, const Vec3& p, const Vec3& q) {
  // Every point of [p, q] is within |pq|/2 of its midpoint m, so dist([p, q], f) >=
  // dist(m, f) - |pq|/2: the exact distance is needed only where that bound is small.
  const Vec3 m = 0.5 * (p + q);
  const double half = 0.5 * (q - p).norm();
  double best = std::numeric_limits<double>::infinity();
  for (const Feature& f : features) {
    if (f.dim == FeatureDim::segment && f.id == seg) continue;
    if (distance_to(m, f) - half >= best) continue;
    best = std::min(best, distance(p, q, f));
  }
  return best;
}

// 1-local feature size of the subsegment [p, q] of input segment `seg`: inf over x of
// the radius of the smallest ball about x that touches two disjoint input features of
// dimension <= 1.
inline double lfs1(const std::vector<Feature>& features, Index seg, const Vec3& p, const Vec3& q) {
  const Feature* self = nullptr;
  for (const Feature& f : features)
    if (f.dim == FeatureDim::segment && f.id == seg) self = &f;
  double best = std::numeric_limits<double>::infinity();
  const Vec3 m = 0.5 * (p + q);
  const double half = 0.5 * (q - p).norm();
  std::vector<double> lower(features.size()), dist(features.size());
  for (std::size_t i = 0; i < features.size(); ++i)
    lower[i] = std::max(0.0, distance_to(m, features[i]) - half);  // <= dist([p, q], f)
  for (std::size_t i = 0; i < features.size(); ++i) {
    dist[i] = lower[i];
    if (!disjoint(*self, features[i]) || lower[i] >= best) continue;
    dist[i] = distance(p, q, features[i]);
    best = std::min(best, dist[i]);  // the pair (seg, f)
  }
  // dist[i] is exact where it could matter (lower[i] < best at the time) and a lower
  // bound elsewhere; refine those still below the final bound.
  for (std::size_t i = 0; i < features.size(); ++i)
    if (lower[i] < best && dist[i] == lower[i]) dist[i] = distance(p, q, features[i]);
  // Any other pair (f, g) costs at least max(dist f, dist g): only nearer features count.
  std::vector<std::size_t> near;
  for (std::size_t i = 0; i < features.size(); ++i)
    if (&features[i] != self && dist[i] < best) near.push_back(i);
  for (std::size_t x = 0; x < near.size(); ++x)
    for (std::size_t y = x + 1; y < near.size(); ++y) {
      const Feature &f = features[near[x]], &g = features[near[y]];
      if (!disjoint(f, g)) continue;
      best = std::min(best, minimize_convex([&](double t) {
                        const Vec3 xt = p + t * (q - p);
                        return std::max(distance_to(xt, f), distance_to(xt, g));
                      }));
    }
  return best;
}

// fs_1 of a subsegment (Definition 3): lfs_1 for an end segment, mfs_1 otherwise.
inline double fs1(const MeshStore& store, const std::vector<Feature>& features,
                  const Subsegment& s) {
  const Vec3 p = store.point(s.a), q = store.point(s.b);
  return store.is_end(s) ? lfs1(features, s.segment, p, q) : mfs1(features, s.segment, p, q);
}

// Every subsegment of the store, segment by segment.
inline std::vector<Subsegment> all_subsegments(const MeshStore& store) {
  std::vector<Subsegment> out, tmp;
  for (Index s = 0; s < store.plc().num_segments(); ++s) {
    store.subsegments(s, tmp);
    out.insert(out.end(), tmp.begin(), tmp.end());
  }
  return out;
}

// Definition 3, re-derived from the Plc's vertex ids: p lies on an input vertex or input
// segment disjoint from the subsegment s.
inline bool brute_fs1_witness(const MeshStore& store, Index p, const Subsegment& s) {
  const FeatureRef o = store.vertex(p).owner;
  auto plc_vertex_of = [&](Index v) {
    return store.vertex(v).owner.dim == FeatureDim::vertex ? store.vertex(v).owner.id : kNoIndex;
  };
  if (o.dim == FeatureDim::vertex) return p != s.a && p != s.b;
  if (o.dim != FeatureDim::segment || o.id == s.segment) return false;
  const PlcSegment& seg = store.plc().segment(o.id);
  for (Index e : {s.a, s.b}) {
    const Index pv = plc_vertex_of(e);
    if (pv != kNoIndex && (pv == seg.a || pv == seg.b)) return false;
  }
  return true;
}

// Step 1b's encroachment, re-derived: an endpoint q with a Delaunay neighbour p that is a
// 1-fs witness with |p - q| < |s|, or end segment balance.
inline bool brute_1b_encroached(const MeshStore& store, const Subsegment& s) {
  const double len = store.length(s);
  std::vector<Index> nb;
  for (Index q : {s.a, s.b}) {
    store.neighbors(q, nb);
    for (Index p : nb)
      if ((store.point(p) - store.point(q)).norm() < len && brute_fs1_witness(store, p, s))
        return true;
  }
  if (!store.is_end(s)) {
    const Index before = store.prev_on_segment(s.segment, s.a);
    const Index after = store.next_on_segment(s.segment, s.b);
    if (store.is_plc_vertex(before) && (store.point(s.a) - store.point(before)).norm() < len)
      return true;
    if (store.is_plc_vertex(after) && (store.point(after) - store.point(s.b)).norm() < len)
      return true;
  }
  return false;
}

// The lengths of the end segments at every Plc vertex (index: Plc vertex id).
inline std::vector<std::vector<double>> end_lengths(const MeshStore& store) {
  std::vector<std::vector<double>> out(store.plc().num_points());
  for (Index v = 0; v < store.plc().num_points(); ++v)
    for (Index s : store.plc().segments_at(v))
      out[v].push_back(store.length(store.end_subsegment(s, v)));
  return out;
}

// --- Local feature size (Definition 2), over input features of every dimension --------

// An input feature of any dimension <= 2: a Plc vertex, segment or face (as triangles),
// with its sorted Plc vertex ids (features meet only at shared vertices).
struct AnyFeature {
  FeatureRef ref;
  std::vector<Index> vertices;
  std::vector<std::array<Vec3, 3>> triangles;  // faces
  Vec3 a = Vec3::Zero(), b = Vec3::Zero();     // vertices (a == b) and segments
};

inline std::vector<AnyFeature> all_features(const Plc& plc) {
  std::vector<AnyFeature> out;
  for (Index v = 0; v < plc.num_points(); ++v)
    out.push_back({{FeatureDim::vertex, v}, {v}, {}, plc.point(v), plc.point(v)});
  for (Index s = 0; s < plc.num_segments(); ++s) {
    const PlcSegment& seg = plc.segment(s);
    out.push_back({{FeatureDim::segment, s}, {std::min(seg.a, seg.b), std::max(seg.a, seg.b)}, {},
                   plc.point(seg.a), plc.point(seg.b)});
  }
  for (Index f = 0; f < plc.num_faces(); ++f) {
    AnyFeature x{{FeatureDim::face, f}, plc.face(f).vertices, {}, Vec3::Zero(), Vec3::Zero()};
    std::sort(x.vertices.begin(), x.vertices.end());
    for (const auto& t : plc.face_triangles(f))
      x.triangles.push_back({plc.point(t[0]), plc.point(t[1]), plc.point(t[2])});
    out.push_back(std::move(x));
  }
  return out;
}

inline bool disjoint(const AnyFeature& f, const AnyFeature& g) {
  if (f.ref == g.ref) return false;
  std::size_t i = 0, j = 0;
  while (i < f.vertices.size() && j < g.vertices.size()) {
    if (f.vertices[i] == g.vertices[j]) return false;
    if (f.vertices[i] < g.vertices[j]) ++i; else ++j;
  }
  return true;
}

inline double point_triangle_distance(const Vec3& x, const std::array<Vec3, 3>& t) {
  const Vec3 n = (t[1] - t[0]).cross(t[2] - t[0]);
  const double nn = n.squaredNorm();
  if (nn > 0) {
    const Vec3 y = x - n * ((x - t[0]).dot(n) / nn);  // projection onto the plane
    bool inside = true;
    for (int i = 0; i < 3; ++i)
      if ((t[(i + 1) % 3] - t[i]).cross(y - t[i]).dot(n) < 0) inside = false;
    if (inside) return (x - y).norm();
  }
  return std::min({point_segment_distance(x, t[0], t[1]), point_segment_distance(x, t[1], t[2]),
                   point_segment_distance(x, t[2], t[0])});
}

inline double distance_to(const Vec3& x, const AnyFeature& f) {
  if (f.ref.dim != FeatureDim::face) return point_segment_distance(x, f.a, f.b);
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : f.triangles) best = std::min(best, point_triangle_distance(x, t));
  return best;
}

// Local feature size of the subsegment [p, q] of input segment `seg` (Definition 2): inf
// over x in [p, q] of the radius of the smallest ball about x touching two disjoint input
// features (of any dimension). Pairs with a feature containing [p, q] (the segment, its
// faces) cost dist([p, q], other); any other pair costs at least the larger distance.
inline double lfs(const Plc& plc, const std::vector<AnyFeature>& features, Index seg,
                  const Vec3& p, const Vec3& q) {
  const Vec3 m = 0.5 * (p + q);
  const double half = 0.5 * (q - p).norm();
  std::vector<const AnyFeature*> containing;
  for (const AnyFeature& f : features)
    if ((f.ref.dim == FeatureDim::segment && f.ref.id == seg) ||
        (f.ref.dim == FeatureDim::face && plc.face_has_segment(f.ref.id, seg)))
      containing.push_back(&f);
  std::vector<double> lower(features.size());
  for (std::size_t i = 0; i < features.size(); ++i)
    lower[i] = std::max(0.0, distance_to(m, features[i]) - half);
  auto exact = [&](const AnyFeature& f) {
    return minimize_convex([&](double t) { return distance_to(p + t * (q - p), f); });
  };
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < features.size(); ++i) {
    if (lower[i] >= best) continue;
    bool with_containing = false;
    for (const AnyFeature* c : containing) with_containing |= disjoint(*c, features[i]);
    if (with_containing) best = std::min(best, exact(features[i]));
  }
  std::vector<std::size_t> near;
  for (std::size_t i = 0; i < features.size(); ++i)
    if (lower[i] < best) near.push_back(i);
  for (std::size_t x = 0; x < near.size(); ++x)
    for (std::size_t y = x + 1; y < near.size(); ++y) {
      const AnyFeature &f = features[near[x]], &g = features[near[y]];
      if (std::max(lower[near[x]], lower[near[y]]) >= best || !disjoint(f, g)) continue;
      best = std::min(best, minimize_convex([&](double t) {
                        const Vec3 xt = p + t * (q - p);
                        return std::max(distance_to(xt, f), distance_to(xt, g));
                      }));
    }
  return best;
}

// Definition 3's local-feature-size witness, re-derived from Plc vertex ids: p lies on an
// input feature disjoint from s's segment or from a face containing it.
inline bool brute_lfs_witness(const MeshStore& store, const std::vector<AnyFeature>& features,
                              Index p, const Subsegment& s) {
  const Plc& plc = store.plc();
  const FeatureRef o = store.vertex(p).owner;
  if (o.dim == FeatureDim::volume) return false;
  auto index_of = [&](FeatureRef r) {
    switch (r.dim) {
      case FeatureDim::vertex: return std::size_t(r.id);
      case FeatureDim::segment: return std::size_t(plc.num_points()) + r.id;
      default: return std::size_t(plc.num_points()) + plc.num_segments() + r.id;
    }
  };
  const AnyFeature& po = features[index_of(o)];
  if (disjoint(po, features[index_of({FeatureDim::segment, s.segment})])) return true;
  for (Index f : plc.faces_of_segment(s.segment))
    if (disjoint(po, features[index_of({FeatureDim::face, f})])) return true;
  return false;
}

// Step 2b's segment encroachment, re-derived: 1b's rules with lfs witnesses as well.
inline bool brute_2b_encroached(const MeshStore& store, const std::vector<AnyFeature>& features,
                                const Subsegment& s) {
  if (brute_1b_encroached(store, s)) return true;
  const double len = store.length(s);
  std::vector<Index> nb;
  for (Index q : {s.a, s.b}) {
    store.neighbors(q, nb);
    for (Index p : nb)
      if ((store.point(p) - store.point(q)).norm() < len && brute_lfs_witness(store, features, p, s))
        return true;
  }
  return false;
}

}  // namespace sharpmesh::test
