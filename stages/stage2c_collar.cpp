#include "sharpmesh/stages/stage2c_collar.hpp"

#include "sharpmesh/kernels/constructions.hpp"
#include "sharpmesh/modules/collar.hpp"
#include "sharpmesh/modules/errors.hpp"
#include "sharpmesh/modules/log.hpp"
#include "sharpmesh/modules/segment_pass.hpp"
#include "sharpmesh/modules/detail/spatial_index.hpp"

#include <Eigen/Geometry>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <span>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>

namespace sharpmesh {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = 180.0 / kPi;
// Relative slack of the segment-face corner test (boundary directions count as inside), as
// in modules/plc_angles.cpp.
constexpr double kWedgeSlack = 1e-9;
// End lengths at an input vertex that differ by more than this (relative) are reported:
// after 1b/2b they are equal up to the rounding of the split points.
constexpr double kEndLengthSlack = 1e-9;
// An arc whose angle is within this (relative) of a multiple of 90 degrees counts as that
// multiple, so it gets one more point: every arc stays strictly below 90 degrees.
constexpr double kArcSlack = 1e-9;

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDeg;
}

Index other_end(const PlcSegment& s, Index v) { return s.a == v ? s.b : s.a; }

// --- 1. Halving ------------------------------------------------------------------------

// Every non-end subsegment (box segments too, as in Step 2a) at its midpoint.
class HalvingPass final : public SegmentPass {
 public:
  std::string_view name() const override { return "2c"; }

 protected:
  void points_for(const MeshStore& store, Index s, std::vector<PointRequest>& out) const override {
    Index cur = store.segment_start(s);
    for (Index nxt = store.next_on_segment(s, cur); nxt != kNoIndex;
         cur = nxt, nxt = store.next_on_segment(s, cur)) {
      if (store.is_plc_vertex(cur) || store.is_plc_vertex(nxt)) continue;
      const double t0 = store.parameter(s, cur), t1 = store.parameter(s, nxt);
      out.push_back(PointRequest::on_segment(s, 0.5 * (t0 + t1), VertexKind::steiner, cur));
    }
  }
};

// --- 4. Collar points, per face --------------------------------------------------------

// A chain entry: a store vertex, or a point the face plans (index into FacePlan::points).
struct ChainRef {
  Index id = kNoIndex;
  bool planned = false;
};

struct PlannedPiece {
  CollarPieceKind kind = CollarPieceKind::strip;
  Index base_a = kNoIndex, base_b = kNoIndex, segment = kNoIndex;
  double radius = 0;
  std::vector<ChainRef> chain;
  // Sectors: the circle's centre and in-plane frame (e2 = normal x e1), and the angle of
  // each chain vertex from e1, counterclockwise (increasing along the chain).
  Vec3 center = Vec3::Zero(), e1 = Vec3::Zero(), e2 = Vec3::Zero();
  std::vector<double> angles;
  // Sectors: whether the first (last) chain edge (q1, p(q1)) is the end side of a strip
  // (the bounding segment is collared). The arc of such an edge is never split: every
  // point of the circle between q1 and p(q1) lies inside the strip (the arc bulges past
  // the chord), see refine_sectors.
  bool strip_at_first = false, strip_at_last = false;
};

struct FacePlan {
  std::vector<PointRequest> points;
  std::vector<PlannedPiece> pieces;
  std::uint64_t rule1 = 0, rule2 = 0, arc = 0;
  std::string error;
};

class FacePlanner {
 public:
  // Per face, its segments with the sides the face lies on (bit 1: left of a -> b about the
  // face normal, bit 2: right), sorted: what collect_sides finds for each face.
  using SideTable = std::vector<std::vector<std::pair<Index, std::uint8_t>>>;
  static SideTable side_table(const Plc& plc) {
    SideTable out(plc.num_faces());
    for (Index f = 0; f < plc.num_faces(); ++f) {
      auto& v = out[f];
      for (const auto& t : plc.face_triangles(f))
        for (int i = 0; i < 3; ++i) {
          const Index a = t[i], b = t[(i + 1) % 3];
          const Index s = plc.find_segment(a, b);
          if (s != kNoIndex) v.emplace_back(s, plc.segment(s).a == a ? 1 : 2);
        }
      std::sort(v.begin(), v.end());
      std::vector<std::pair<Index, std::uint8_t>> merged;
      for (const auto& [s, bit] : v)
        if (!merged.empty() && merged.back().first == s)
          merged.back().second |= bit;
        else
          merged.emplace_back(s, bit);
      v = std::move(merged);
    }
    return out;
  }

  FacePlanner(const MeshStore& store, const CollarPlacement& placement,
              const std::vector<double>& radius, double height, double jitter,
              const SideTable& sides, Index f, FacePlan& plan)
      : store_(store),
        all_sides_(sides),
        height_(height),
        jitter_(jitter),
        plc_(store.plc()),
        placement_(placement),
        radius_(radius),
        f_(f),
        face_(store.plc().face(f)),
        plan_(plan) {}

  void run() {
    collect_sides();
    for (const auto& [s, mask] : sides_) {
      if (!placement_.segments[s]) continue;
      for (const int side : {+1, -1})
        if (mask & side_bit(side)) strips(s, side);
    }
    collect_corners();
    for (Index q0 : face_.vertices)
      if (placement_.vertices[q0] && !plc_.is_box_vertex(q0)) sectors(q0);
  }

 private:
  static std::uint8_t side_bit(int side) { return side > 0 ? 1 : 2; }

  std::string where() const {
    std::string s = "stage 2c: face " + std::to_string(f_);
    if (face_.line > 0) s += " (line " + std::to_string(face_.line) + ")";
    return s;
  }
  std::string vertex_name(Index v) const {
    const VertexRecord& r = store_.vertex(v);
    std::string s = "vertex " + std::to_string(v);
    if (r.owner.dim == FeatureDim::vertex) s += " (input point " + std::to_string(r.owner.id) + ")";
    if (r.owner.dim == FeatureDim::segment) s += " (on segment " + std::to_string(r.owner.id) + ")";
    return s;
  }

  // The sides of each segment of the face on which the face lies: bit 1 = left of a -> b
  // (about the face normal), bit 2 = right; read off the face's triangles (each lies to the
  // left of its counterclockwise edges), so exact and independent of rounding.
  void collect_sides() {
    for (Index s : face_.boundary_segments) sides_.emplace_back(s, 0);
    for (Index s : face_.interior_segments) sides_.emplace_back(s, 0);
    std::sort(sides_.begin(), sides_.end());
    sides_.erase(std::unique(sides_.begin(), sides_.end()), sides_.end());
    for (const auto& t : plc_.face_triangles(f_))
      for (int i = 0; i < 3; ++i) {
        const Index a = t[i], b = t[(i + 1) % 3];
        const Index s = plc_.find_segment(a, b);
        if (s == kNoIndex) continue;
        auto* e = find_side(s);
        if (e) e->second |= plc_.segment(s).a == a ? 1 : 2;
      }
  }
  std::pair<Index, std::uint8_t>* find_side(Index s) {
    auto it = std::lower_bound(sides_.begin(), sides_.end(), std::make_pair(s, std::uint8_t(0)));
    return it != sides_.end() && it->first == s ? &*it : nullptr;
  }
  // The segment of this face between Plc vertices a and b, or kNoIndex.
  Index face_segment(Index a, Index b) {
    const Index s = plc_.find_segment(a, b);
    return s != kNoIndex && find_side(s) ? s : kNoIndex;
  }

  // The unit normal of segment s in the face plane, on `side` (+1: left of a -> b).
  Vec3 side_normal(Index s, int side) const {
    const PlcSegment& seg = plc_.segment(s);
    return side * face_.normal.cross(plc_.point(seg.b) - plc_.point(seg.a)).normalized();
  }

  Index plan_point(const Vec3& p, Index near, const char* rule, const std::string& about) {
    if (!p.allFinite() || store_.face_meshes().position(f_, p) != FaceMeshes::FacePosition::inside)
      throw MeshingError(where() + ": the " + rule + " collar point of " + about +
                         " does not lie strictly inside the face (Lemma 6 should prevent it; "
                         "the input may be too sharp for double precision)");
    plan_.points.push_back(PointRequest::on_face(f_, p, VertexKind::collar, near));
    return static_cast<Index>(plan_.points.size() - 1);
  }

  // Rule 2: the point on the circle of radius r about q0 at distance h from the segment's
  // line (direction d from q0), on side n.
  Index rule2(Index q0v, Index q1v, const Vec3& d, double h, const Vec3& n, Index s) {
    const Index q0 = store_.vertex(q0v).owner.id;
    const double r = radius_[q0];
    if (!(h < r))
      throw MeshingError(where() + ": rule 2 at " + vertex_name(q1v) + " of segment " +
                         std::to_string(s) + ": half the non-end subsegment (" + std::to_string(h) +
                         ") is not below the end length " + std::to_string(r) + " at input point " +
                         std::to_string(q0));
    const Vec3 p = store_.point(q0v) + std::sqrt(r * r - h * h) * d + h * n;
    ++plan_.rule2;
    return plan_point(p, q1v, "rule-2", vertex_name(q1v) + " of segment " + std::to_string(s));
  }

  // Rules 1 and 2 along collared segment s on one side, and its strips.
  void strips(Index s, int side) {
    std::vector<Index> v;
    for (Index x = store_.segment_start(s); x != kNoIndex; x = store_.next_on_segment(s, x))
      v.push_back(x);
    const std::size_t m = v.size() - 1;  // subsegments; >= 3 (checked by the stage)
    const Vec3 A = store_.point(v[0]), B = store_.point(v[m]);
    const Vec3 d = (B - A).normalized();
    const Vec3 n = side_normal(s, side);
    auto len = [&](std::size_t i) { return (store_.point(v[i + 1]) - store_.point(v[i])).norm(); };
    // The height factor at chain vertex i: height_ + jitter_ x (+-1 alternating) x c, with
    // c in [-1, 1] distinct for each (face, side) at s (CollarOptions::height_jitter).
    const std::span<const Index> faces = plc_.faces_of_segment(s);
    const auto at = std::find(faces.begin(), faces.end(), f_);
    const std::size_t slots = 2 * faces.size();
    const std::size_t slot = 2 * static_cast<std::size_t>(at - faces.begin()) + (side > 0 ? 1 : 0);
    const double c = slots > 1 ? 2.0 * static_cast<double>(slot) / static_cast<double>(slots - 1) - 1 : 0;
    // Lemma 7's margins shrink with the wedge: scaled by (smallest angle between the faces
    // at s / 90 degrees)^2, at most 1 (measured: 2.5% broke Lemma 7 (iii) at 15 degrees).
    // The smallest angle between the directions into two faces at s (each face on the
    // sides it lies on: opposite spokes of a wheel are coplanar but 180 degrees apart).
    auto mask_of = [&](Index g) -> std::uint8_t {
      const auto& v = all_sides_[g];
      const auto it = std::lower_bound(v.begin(), v.end(), std::make_pair(s, std::uint8_t(0)));
      return it != v.end() && it->first == s ? it->second : 0;
    };
    double wedge = kPi;
    for (const Index g : faces)
      for (const Index h : faces) {
        if (g == h) continue;
        const std::uint8_t mg = mask_of(g), mh = mask_of(h);
        for (const int sg : {+1, -1})
          for (const int sh : {+1, -1}) {
            if (!(mg & side_bit(sg)) || !(mh & side_bit(sh))) continue;
            const Vec3 a = sg * plc_.face(g).normal.cross(B - A).normalized();
            const Vec3 b = sh * plc_.face(h).normal.cross(B - A).normalized();
            wedge = std::min(wedge, std::acos(std::clamp(a.dot(b), -1.0, 1.0)));
          }
      }
    const double scale = std::min(1.0, std::pow(wedge / (kPi / 2), 2));
    // Alternating along the chain, but the rule-2 points take their neighbour's sign, so
    // the strip's first and last collar segments keep the direction they have without
    // jitter (where they meet the sectors at a right angle or more, Lemma 7 (i)).
    auto factor = [&](std::size_t i) {
      const std::size_t k = std::clamp<std::size_t>(i, 2, m >= 4 ? m - 2 : 2);
      return height_ + jitter_ * scale * c * (k % 2 == 0 ? 1.0 : -1.0);
    };
    std::vector<Index> idx(m + 1, kNoIndex);
    idx[1] = rule2(v[0], v[1], d, factor(1) * len(1), n, s);
    for (std::size_t i = 2; i + 1 < m; ++i) {
      const Vec3 p = store_.point(v[i]) + factor(i) * std::max(len(i - 1), len(i)) * n;
      ++plan_.rule1;
      idx[i] =
          plan_point(p, v[i], "rule-1", vertex_name(v[i]) + " of segment " + std::to_string(s));
    }
    idx[m - 1] = rule2(v[m], v[m - 1], -d, factor(m - 1) * len(m - 2), n, s);
    const PlcSegment& seg = plc_.segment(s);
    ends_[{s, side, seg.a}] = idx[1];
    ends_[{s, side, seg.b}] = idx[m - 1];
    for (std::size_t i = 1; i + 1 < m; ++i) {
      PlannedPiece piece;
      piece.kind = CollarPieceKind::strip;
      piece.base_a = v[i];
      piece.base_b = v[i + 1];
      piece.segment = s;
      piece.chain = {{idx[i], true}, {idx[i + 1], true}};
      plan_.pieces.push_back(std::move(piece));
    }
  }

  // Corners of the face's triangles, (q0, b, c) counterclockwise, sorted by q0.
  void collect_corners() {
    for (const auto& t : plc_.face_triangles(f_))
      for (int i = 0; i < 3; ++i) corners_.push_back({t[i], t[(i + 1) % 3], t[(i + 2) % 3]});
    std::sort(corners_.begin(), corners_.end());
  }
  double corner_angle(Index q0, Index b, Index c) const {
    return angle_deg(plc_.point(b) - plc_.point(q0), plc_.point(c) - plc_.point(q0)) / kDeg;
  }

  // Rule 3 around collared input vertex q0: one sector per wedge of the face at q0.
  void sectors(Index q0) {
    const auto lo =
        std::lower_bound(corners_.begin(), corners_.end(), std::array<Index, 3>{q0, 0, 0});
    auto hi = lo;
    while (hi != corners_.end() && (*hi)[0] == q0) ++hi;
    const double r = radius_[q0];
    const Index q0v = store_.mesh_vertex(q0);
    bool any_segment = false;
    for (auto it = lo; it != hi; ++it) {
      const Index s1 = face_segment(q0, (*it)[1]);
      if (s1 == kNoIndex) continue;
      any_segment = true;
      // Walk the fan counterclockwise to the next segment of the face at q0.
      double theta = corner_angle(q0, (*it)[1], (*it)[2]);
      Index cur = (*it)[2];
      std::size_t steps = 0;
      while (face_segment(q0, cur) == kNoIndex) {
        auto nx = std::find_if(lo, hi, [&](const auto& c) { return c[1] == cur; });
        if (nx == hi || ++steps > static_cast<std::size_t>(hi - lo))
          throw MeshingError(where() + ": the face's triangles around input point " +
                             std::to_string(q0) + " do not close between two of its segments");
        theta += corner_angle(q0, cur, (*nx)[2]);
        cur = (*nx)[2];
      }
      wedge(q0, q0v, r, s1, (*it)[1], face_segment(q0, cur), theta);
    }
    if (!any_segment && r > 0) full_circle(q0, q0v, r);
  }

  Vec3 circle_point(const Vec3& c, double r, const Vec3& e1, const Vec3& e2, double a) const {
    return c + r * (std::cos(a) * e1 + std::sin(a) * e2);
  }
  static std::size_t arcs_for(double span) {
    return static_cast<std::size_t>(std::floor(span / (kPi / 2) * (1 + kArcSlack))) + 1;
  }

  // The sector in the wedge from segment s1 (towards Plc vertex b1) counterclockwise to s2
  // (s1 == s2 for a lone segment ending inside the face: a 360 degree wedge).
  void wedge(Index q0, Index q0v, double r, Index s1, Index b1, Index s2, double theta) {
    const Vec3& N = face_.normal;
    const Vec3 c = store_.point(q0v);
    Vec3 e1 = plc_.point(b1) - plc_.point(q0);
    e1 = (e1 - e1.dot(N) * N).normalized();
    const Vec3 e2 = N.cross(e1);
    auto angle_of = [&](const Vec3& p) {
      const double a = std::atan2((p - c).dot(e2), (p - c).dot(e1));
      return a < 0 ? a + 2 * kPi : a;
    };
    const PlcSegment &g1 = plc_.segment(s1), &g2 = plc_.segment(s2);
    // The wedge lies counterclockwise of s1 and clockwise of s2 (seen from q0).
    const int side1 = g1.a == q0 ? +1 : -1, side2 = g2.a == q0 ? -1 : +1;
    const Subsegment e_1 = store_.end_subsegment(s1, q0), e_2 = store_.end_subsegment(s2, q0);
    const Index q1 = e_1.a == q0v ? e_1.b : e_1.a, q1b = e_2.a == q0v ? e_2.b : e_2.a;

    PlannedPiece piece;
    piece.kind = CollarPieceKind::sector;
    piece.base_a = q0v;
    piece.radius = r;
    piece.center = c;
    piece.e1 = e1;
    piece.e2 = e2;
    piece.chain.push_back({q1, false});
    piece.angles.push_back(0);
    double a0 = 0, a1 = theta;
    Index p1 = kNoIndex, p2 = kNoIndex;
    if (placement_.segments[s1]) {
      p1 = ends_.at({s1, side1, q0});
      a0 = angle_of(plan_.points[p1].point);
      piece.chain.push_back({p1, true});
      piece.angles.push_back(a0);
    }
    if (placement_.segments[s2]) {
      p2 = ends_.at({s2, side2, q0});
      a1 = angle_of(plan_.points[p2].point);
    }
    piece.strip_at_first = p1 != kNoIndex;
    piece.strip_at_last = p2 != kNoIndex;
    const double span = a1 - a0;
    if (!(span > 0))
      throw MeshingError(where() + ": around input point " + std::to_string(q0) +
                         ", the rule-2 points of segments " + std::to_string(s1) + " and " +
                         std::to_string(s2) + " cross (wedge of " + std::to_string(theta * kDeg) +
                         " degrees, end length " + std::to_string(r) + ")");
    const std::size_t k = arcs_for(span);
    for (std::size_t j = 1; j < k; ++j) {
      const double a = a0 + span * static_cast<double>(j) / static_cast<double>(k);
      ++plan_.arc;
      piece.chain.push_back({plan_point(circle_point(c, r, e1, e2, a), q0v, "arc",
                                        "input point " + std::to_string(q0)),
                             true});
      piece.angles.push_back(a);
    }
    if (p2 != kNoIndex) {
      piece.chain.push_back({p2, true});
      piece.angles.push_back(a1);
    }
    piece.chain.push_back({q1b, false});
    piece.angles.push_back(std::max(theta, a1));
    plan_.pieces.push_back(std::move(piece));
  }

  // An input vertex inside the face on none of its segments (an isolated point of the face
  // where a segment of another feature ends): a closed circle, every arc below 90 degrees.
  void full_circle(Index q0, Index q0v, double r) {
    const Vec3 c = store_.point(q0v);
    const std::size_t k = arcs_for(2 * kPi);
    PlannedPiece piece;
    piece.kind = CollarPieceKind::sector;
    piece.base_a = q0v;
    piece.radius = r;
    piece.center = c;
    piece.e1 = face_.u;
    piece.e2 = face_.normal.cross(face_.u);
    for (std::size_t j = 0; j < k; ++j) {
      const double a = 2 * kPi * static_cast<double>(j) / static_cast<double>(k);
      ++plan_.arc;
      piece.chain.push_back({plan_point(circle_point(c, r, piece.e1, piece.e2, a), q0v, "arc",
                                        "input point " + std::to_string(q0)),
                             true});
      piece.angles.push_back(a);
    }
    piece.chain.push_back(piece.chain.front());
    piece.angles.push_back(2 * kPi);
    plan_.pieces.push_back(std::move(piece));
  }

  const MeshStore& store_;
  const SideTable& all_sides_;
  // Rules 1 and 2 put the collar at height_ times the subsegment length from the segment
  // (the paper: one half; CollarOptions::height_factor), give or take jitter_ times it
  // (CollarOptions::height_jitter).
  double height_;
  double jitter_;
  const Plc& plc_;
  const CollarPlacement& placement_;
  const std::vector<double>& radius_;
  Index f_;
  const PlcFace& face_;
  FacePlan& plan_;
  std::vector<std::pair<Index, std::uint8_t>> sides_;  // sorted by segment
  std::vector<std::array<Index, 3>> corners_;  // sorted
  // Rule-2 point of (segment, side, Plc endpoint) in plan_.points.
  std::map<std::tuple<Index, int, Index>, Index> ends_;
};

bool face_needs_collar(const Plc& plc, const CollarPlacement& placement, Index f) {
  const PlcFace& face = plc.face(f);
  if (face.box) return false;
  for (Index v : face.vertices)
    if (placement.vertices[v]) return true;
  return false;
}

// Whether store vertex v must stay out of the sectors' collar triangles' circumballs: every
// vertex but the face and volume points of Step 2b (kept when rebuild is false; Step 3's
// collar level splits the collar segments they encroach).
bool obstacle(const MeshStore& store, Index v) {
  const VertexRecord& r = store.vertex(v);
  return !((r.owner.dim == FeatureDim::face || r.owner.dim == FeatureDim::volume) &&
           r.kind == VertexKind::steiner);
}

// A point counts as inside a ball when it is inside by more than this (relative to the
// radius): below the slack of the Lemma 7 check (modules/collar_check.hpp), so whatever the
// check would flag is split here, and exactly cocircular points are left alone.
constexpr double kBallMargin = 1e-10;
constexpr int kMaxSectorRounds = 60;
constexpr double kMinArc = 1e-9;  // radians

Aabb ball_box(const Vec3& c, double r) { return {c - Vec3::Constant(r), c + Vec3::Constant(r)}; }

// What refine_sectors did: points added (of them `mirrored` placed as mirrors), rounds that
// split something, end arcs next to a strip left with a vertex in their ball (final round).
struct SectorRefinement {
  std::uint64_t added = 0, mirrored = 0, rounds = 0, blocked = 0;
};

// Relative tolerance of "Y lies on the circle about q0" (the collar points are rounded
// constructions, the end lengths at q0 are equal up to rounding: kEndLengthSlack).
constexpr double kCircleSlack = 1e-9;

// Where a point of the halving's obstacle set comes from: a collar point planned in a face,
// or a store vertex on a segment (q1 on a segment of several faces); kNoIndex otherwise.
struct ObstacleOwner {
  Index face = kNoIndex;
  Index segment = kNoIndex;
};

// The mirror of Y into sector `piece` of face f, inside its arc (lo, hi) (angles of the
// piece's frame), as an angle; false when Y is not a point of the sector's circle on a face
// g != f sharing a segment at q0 with f, or its mirror is not strictly inside the arc.
bool mirror_angle(const Plc& plc, Index f, Index q0, const PlannedPiece& piece,
                  const ObstacleOwner& owner, const Vec3& Y, double lo, double hi, double& out) {
  const Vec3& c = piece.center;
  const double r = piece.radius;
  if (!(std::abs((Y - c).norm() - r) <= kCircleSlack * r)) return false;
  std::span<const Index> faces;
  Index single[1];
  if (owner.face != kNoIndex) {
    single[0] = owner.face;
    faces = std::span<const Index>(single, 1);
  } else if (owner.segment != kNoIndex) {
    faces = plc.faces_of_segment(owner.segment);
  } else {
    return false;
  }
  const Vec3& N = plc.face(f).normal;
  const double mid = 0.5 * (lo + hi);
  const Vec3 towards = std::cos(mid) * piece.e1 + std::sin(mid) * piece.e2;
  const double margin = std::max(kMinArc, 1e-6 * (hi - lo));
  for (Index g : faces) {
    if (g == f) continue;
    for (Index s : plc.segments_at(q0)) {
      if (!plc.face_has_segment(f, s) || !plc.face_has_segment(g, s)) continue;
      const Vec3 d = (plc.point(other_end(plc.segment(s), q0)) - plc.point(q0)).normalized();
      Vec3 n = N.cross(d).normalized();
      if (n.dot(towards) < 0) n = -n;  // the arc's side of A in f
      const double a = (Y - c).dot(d);
      const Vec3 w = (Y - c) - a * d;
      if (!(w.dot(n) > 0)) continue;  // Y's half-plane is more than 90 degrees away
      const Vec3 x = a * d + w.norm() * n;
      double ang = std::atan2(x.dot(piece.e2), x.dot(piece.e1));
      if (ang < 0) ang += 2 * kPi;
      if (ang < lo && ang + 2 * kPi < hi) ang += 2 * kPi;
      if (ang > lo + margin && ang < hi - margin) {
        out = ang;
        return true;
      }
    }
  }
  return false;
}

// Rule 3 keeps every arc below 90 degrees, which makes the sector's collar triangles
// (q0, c_i, c_i+1) empty within the face; Lemma 7 (iii) needs their circumballs empty in 3D,
// and where features of other faces pass near q0 (the sphere of triangle (q0, c, c') reaches
// r / cos(half the arc) from q0) a vertex on them can lie inside. Such an arc is split,
// round after round until no sector triangle's ball holds a vertex (collar points planned
// in every face included):
//  - at the MIRROR of each circle point Y of another face g inside the ball, when f and g
//    share a segment A at q0: the rotation about A's line that takes Y's half-plane of g
//    to the sector's half-plane of f (the point of f's circle at Y's angle from A). Two
//    sectors that share A thus get matching points, and matching points stay out of each
//    other's balls for every dihedral angle (docs/collar.md, "Sectors that share a
//    segment": a point X of f's plane outside or on the circle of f's arc, rotated about
//    A by any angle, is outside the arc's ball when the ball's centre lies on X's side of
//    A);
//  - otherwise at the arc's midpoint (a point of the same circle).
// The arc (q1, p(q1)) next to a strip is never split: the circle between q1 and p(q1)
// bulges past the chord, into the strip, so a point there would leave the strip without
// collar triangles and meet its collar segment at 90 - theta + (arc)/2 degrees (theta the
// angle of p(q1) from the segment: 76 degrees on cube_slit2deg before this rule). A vertex in
// such an arc's ball is counted in `blocked` and logged, not split.
SectorRefinement refine_sectors(const MeshStore& store, std::vector<FacePlan>& plans) {
  const Plc& plc = store.plc();
  const Index nf = static_cast<Index>(plans.size());
  SectorRefinement res;
  bool sectors = false;
  for (const FacePlan& p : plans)
    for (const PlannedPiece& piece : p.pieces) sectors |= piece.kind == CollarPieceKind::sector;
  if (!sectors) return res;
  struct Split {
    std::size_t piece, edge;
    std::vector<double> angles;  // increasing, strictly inside the arc
    bool mirror;
  };
  struct Blocked {
    std::size_t piece, edge;
    std::size_t obstacle;
  };
  for (;;) {
    std::vector<Vec3> pts;
    std::vector<ObstacleOwner> owners;
    for (Index v = 0; v < store.num_vertices(); ++v) {
      if (!obstacle(store, v)) continue;
      pts.push_back(store.point(v));
      const FeatureRef o = store.vertex(v).owner;
      owners.push_back({kNoIndex, o.dim == FeatureDim::segment ? o.id : kNoIndex});
    }
    for (Index f = 0; f < nf; ++f)
      for (const PointRequest& r : plans[f].points) {
        pts.push_back(r.point);
        owners.push_back({f, kNoIndex});
      }
    std::vector<Aabb> boxes(pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) boxes[i] = Aabb::of_point(pts[i]);
    const AabbTree tree(boxes);

    std::vector<std::vector<Split>> splits(nf);
    std::vector<std::vector<Blocked>> blocked(nf);
    tbb::parallel_for(
        tbb::blocked_range<Index>(0, nf), [&](const tbb::blocked_range<Index>& range) {
          for (Index f = range.begin(); f != range.end(); ++f) {
            const FacePlan& plan = plans[f];
            auto pos = [&](const ChainRef& c) {
              return c.planned ? plan.points[c.id].point : store.point(c.id);
            };
            for (std::size_t pi = 0; pi < plan.pieces.size(); ++pi) {
              const PlannedPiece& piece = plan.pieces[pi];
              if (piece.kind != CollarPieceKind::sector) continue;
              const Vec3 q0 = store.point(piece.base_a);
              const Index q0p = store.vertex(piece.base_a).owner.id;
              const std::size_t last = piece.chain.size() - 2;
              for (std::size_t e = 0; e + 1 < piece.chain.size(); ++e) {
                const Vec3 a = pos(piece.chain[e]), b = pos(piece.chain[e + 1]);
                const Vec3 o = circumcenter(q0, a, b);
                if (!o.allFinite()) continue;
                const double R = std::max({(q0 - o).norm(), (a - o).norm(), (b - o).norm()});
                const double lo = piece.angles[e], hi = piece.angles[e + 1];
                std::vector<std::size_t> hits;
                tree.query(ball_box(o, R), [&](std::size_t i) {
                  const Vec3& x = pts[i];
                  if (x == q0 || x == a || x == b) return;
                  if ((x - o).norm() < R * (1 - kBallMargin)) hits.push_back(i);
                });
                if (hits.empty()) continue;
                std::sort(hits.begin(), hits.end());  // the tree's order is not the ids'
                if ((e == 0 && piece.strip_at_first) || (e == last && piece.strip_at_last)) {
                  blocked[f].push_back({pi, e, hits.front()});
                  continue;
                }
                Split sp{pi, e, {}, true};
                for (std::size_t i : hits) {
                  double ang = 0;
                  if (mirror_angle(plc, f, q0p, piece, owners[i], pts[i], lo, hi, ang))
                    sp.angles.push_back(ang);
                }
                std::sort(sp.angles.begin(), sp.angles.end());
                // Mirrors closer than the minimum arc to each other are one point.
                std::vector<double> kept;
                for (double x : sp.angles)
                  if (kept.empty() || x - kept.back() > kMinArc) kept.push_back(x);
                sp.angles = std::move(kept);
                if (sp.angles.empty()) {
                  sp.mirror = false;
                  sp.angles.push_back(0.5 * (lo + hi));
                }
                splits[f].push_back(std::move(sp));
              }
            }
          }
        });
    bool any = false;
    for (const auto& s : splits) any |= !s.empty();
    if (!any) {
      for (Index f = 0; f < nf; ++f)
        for (const Blocked& b : blocked[f]) {
          ++res.blocked;
          logger()->warn(
              "stage 2c: face {}, around input point {}: the circumball of the collar triangle "
              "at the end of the sector next to a strip holds a point ({}, {}, {}); its arc is "
              "not split (the split point would lie inside the strip): Lemma 7 (iii) fails there",
              f, store.vertex(plans[f].pieces[b.piece].base_a).owner.id, pts[b.obstacle].x(),
              pts[b.obstacle].y(), pts[b.obstacle].z());
        }
      return res;
    }
    ++res.rounds;
    for (Index f = 0; f < nf; ++f) {
      for (auto it = splits[f].rbegin(); it != splits[f].rend(); ++it) {
        PlannedPiece& piece = plans[f].pieces[it->piece];
        const std::size_t e = it->edge;
        const Index q0 = store.vertex(piece.base_a).owner.id;
        const double arc = piece.angles[e + 1] - piece.angles[e];
        if (res.rounds > kMaxSectorRounds || !(arc > 2 * kMinArc))
          throw MeshingError(
              "stage 2c: face " + std::to_string(f) + ", around input point " + std::to_string(q0) +
              ": a collar triangle's circumball still holds "
              "a vertex after splitting its arc to " +
              std::to_string(arc * kDeg) + " degrees (" + std::to_string(res.rounds) + " rounds)");
        std::size_t at = e + 1;
        for (const double a : it->angles) {
          const Vec3 p =
              piece.center + piece.radius * (std::cos(a) * piece.e1 + std::sin(a) * piece.e2);
          if (store.face_meshes().position(f, p) != FaceMeshes::FacePosition::inside)
            throw MeshingError("stage 2c: face " + std::to_string(f) +
                               ": an arc point around input "
                               "point " +
                               std::to_string(q0) + " does not lie strictly inside the face");
          plans[f].points.push_back(PointRequest::on_face(f, p, VertexKind::collar, piece.base_a));
          piece.chain.insert(piece.chain.begin() + static_cast<std::ptrdiff_t>(at),
                             ChainRef{static_cast<Index>(plans[f].points.size() - 1), true});
          piece.angles.insert(piece.angles.begin() + static_cast<std::ptrdiff_t>(at), a);
          ++at;
          ++plans[f].arc;
          ++res.added;
          if (it->mirror) ++res.mirrored;
        }
      }
    }
  }
}

}  // namespace

// --- Placement ---------------------------------------------------------------------------

std::vector<SegmentAngles> segment_angles(const Plc& plc, std::vector<SegmentAngles>* at_vertex) {
  const Index nv = plc.num_points(), ns = plc.num_segments(), nf = plc.num_faces();
  std::vector<SegmentAngles> out(ns);
  std::vector<SegmentAngles> vertex_scratch;
  std::vector<SegmentAngles>& at = at_vertex ? *at_vertex : vertex_scratch;
  at.assign(nv, SegmentAngles{});
  const auto lower = [](double& x, double a) { x = std::min(x, a); };

  // Segment-segment, at each input vertex.
  for (Index v = 0; v < nv; ++v) {
    if (plc.is_box_vertex(v)) continue;
    const auto segs = plc.segments_at(v);
    for (std::size_t i = 0; i < segs.size(); ++i) {
      const Vec3 di = plc.point(other_end(plc.segment(segs[i]), v)) - plc.point(v);
      for (std::size_t j = i + 1; j < segs.size(); ++j) {
        const Vec3 dj = plc.point(other_end(plc.segment(segs[j]), v)) - plc.point(v);
        const double a = angle_deg(di, dj);
        lower(out[segs[i]].segment_segment, a);
        lower(out[segs[j]].segment_segment, a);
        lower(at[v].segment_segment, a);
      }
    }
  }

  // Face-face: the half-planes of the faces at each segment, one per face triangle on it
  // (direction normal x (b - a) for its counterclockwise edge a -> b: into the triangle).
  std::vector<std::vector<std::pair<Index, Vec3>>> half(ns);
  // Corners of face triangles at each vertex, for segment-face: (face, b, c).
  std::vector<std::vector<std::array<Index, 3>>> corners(nv);
  for (Index f = 0; f < nf; ++f) {
    const PlcFace& face = plc.face(f);
    if (face.box) continue;
    for (const auto& t : plc.face_triangles(f))
      for (int i = 0; i < 3; ++i) {
        const Index a = t[i], b = t[(i + 1) % 3], c = t[(i + 2) % 3];
        corners[a].push_back({f, b, c});
        const Index s = plc.find_segment(a, b);
        if (s != kNoIndex)
          half[s].emplace_back(f, face.normal.cross(plc.point(b) - plc.point(a)).normalized());
      }
  }
  for (Index s = 0; s < ns; ++s)
    for (std::size_t i = 0; i < half[s].size(); ++i)
      for (std::size_t j = i + 1; j < half[s].size(); ++j)
        if (half[s][i].first != half[s][j].first)
          lower(out[s].face_face, angle_deg(half[s][i].second, half[s][j].second));

  // Segment-face: the angle between segment s at v and the plane of a face f at v not
  // containing s, where s's projection onto the plane lies in a corner at v of one of f's
  // triangles (elsewhere the closest direction of f runs along a segment of f at v: a
  // segment-segment angle).
  for (Index v = 0; v < nv; ++v) {
    if (plc.is_box_vertex(v)) continue;
    const Vec3& pv = plc.point(v);
    for (Index s : plc.segments_at(v)) {
      const Vec3 d = (plc.point(other_end(plc.segment(s), v)) - pv).normalized();
      for (const auto& [f, b, c] : corners[v]) {
        if (plc.face_has_segment(f, s)) continue;
        const Vec3& n = plc.face(f).normal;
        const Vec3 eb = plc.point(b) - pv, ec = plc.point(c) - pv;
        const double h = d.dot(n);
        const Vec3 p = d - h * n;
        const double pn = p.norm();
        double a = 90;
        if (pn > 1e-12) {
          const double c1 = eb.cross(p).dot(n), c2 = p.cross(ec).dot(n);
          if (c1 < -kWedgeSlack * eb.norm() * pn || c2 < -kWedgeSlack * ec.norm() * pn) continue;
          a = std::atan2(std::abs(h), pn) * kDeg;
        }
        lower(out[s].segment_face, a);
        lower(at[v].segment_face, a);
      }
    }
  }
  for (Index s = 0; s < ns; ++s)
    if (plc.segment(s).box) out[s] = SegmentAngles{};
  return out;
}

std::size_t CollarPlacement::num_segments() const {
  return static_cast<std::size_t>(std::count(segments.begin(), segments.end(), 1));
}
std::size_t CollarPlacement::num_vertices() const {
  return static_cast<std::size_t>(std::count(vertices.begin(), vertices.end(), 1));
}

CollarPlacement collar_placement(const Plc& plc, const CollarOptions& options) {
  CollarPlacement p;
  p.segments.assign(plc.num_segments(), 0);
  p.vertices.assign(plc.num_points(), 0);
  switch (options.policy) {
    case CollarPolicy::none:
      return p;
    case CollarPolicy::everywhere:
      for (Index s = 0; s < plc.num_segments(); ++s) p.segments[s] = plc.segment(s).box ? 0 : 1;
      break;
    case CollarPolicy::where_needed: {
      // A small dihedral angle runs along its whole segment: the segment is collared. A
      // small angle between a segment and another segment or a face sits at their shared
      // vertex: that vertex's sectors protect it (the end subsegments there bound them and
      // are never split), so only the vertex is collared -- as the paper does for the
      // wheel, whose spokes' edges meet at 18 degrees at the hub's ends but only the hub
      // gets a collar.
      std::vector<SegmentAngles> at_vertex;
      const std::vector<SegmentAngles> angles = segment_angles(plc, &at_vertex);
      for (Index s = 0; s < plc.num_segments(); ++s) {
        if (plc.segment(s).box) continue;
        p.segments[s] = angles[s].face_face < options.face_face_threshold;
      }
      for (Index v = 0; v < plc.num_points(); ++v) {
        if (plc.is_box_vertex(v) || plc.segments_at(v).empty()) continue;
        p.vertices[v] = at_vertex[v].segment_segment < options.segment_segment_threshold ||
                        at_vertex[v].segment_face < options.segment_face_threshold;
      }
      break;
    }
  }
  for (Index s = 0; s < plc.num_segments(); ++s)
    if (p.segments[s]) p.vertices[plc.segment(s).a] = p.vertices[plc.segment(s).b] = 1;
  return p;
}

// --- The stage ---------------------------------------------------------------------------

Stage2cCollar::Stage2cCollar(CollarOptions options) : options_(options) {}

StageReport Stage2cCollar::run(MeshStore& store, const RunContext& context) {
  if (!store.collar().empty())
    throw std::logic_error("stage 2c: the store already has collar pieces");
  const Plc& plc = store.plc();
  const CollarPlacement placement = collar_placement(plc, options_);
  for (Index s = 0; s < plc.num_segments(); ++s)
    if (placement.segments[s] && store.num_interior_vertices(s) < 2)
      throw MeshingError("stage 2c: segment " + std::to_string(s) + " (input points " +
                         std::to_string(plc.segment(s).a) + ", " +
                         std::to_string(plc.segment(s).b) + ") has " +
                         std::to_string(store.num_interior_vertices(s) + 1) +
                         " subsegments; the collar needs a non-end subsegment (Step 1a "
                         "gives every segment at least 3)");

  // 2. The blank copy (before the halving: cheaper, and the same point set).
  std::uint64_t discarded = 0;
  if (options_.rebuild) {
    const std::size_t before = store.num_vertices();
    store.discard_face_and_volume_vertices();
    discarded = before - store.num_vertices();
  }

  // 1. Halving.
  HalvingPass halving;
  const StageReport halved = halving.run(store, context);

  // 3. Placement.
  store.set_collar_placement(placement.segments, placement.vertices);

  // The circle radius at each collared vertex: the common end length (the minimum, and
  // a warning, if the end lengths differ beyond rounding).
  std::vector<double> radius(plc.num_points(), 0.0);
  std::uint64_t unequal = 0;
  for (Index v = 0; v < plc.num_points(); ++v) {
    if (!placement.vertices[v] || plc.segments_at(v).empty()) continue;
    double lo = std::numeric_limits<double>::infinity(), hi = 0;
    for (Index s : plc.segments_at(v)) {
      const double l = store.length(store.end_subsegment(s, v));
      lo = std::min(lo, l);
      hi = std::max(hi, l);
    }
    radius[v] = lo;
    if (hi - lo > kEndLengthSlack * hi) {
      ++unequal;
      logger()->warn(
          "stage 2c: the end lengths at input point {} differ ({} to {}); the "
          "collar circle takes the smallest",
          v, lo, hi);
    }
  }

  // 4. Collar points, per face in parallel (read-only store), one batch in face order.
  const Index nf = plc.num_faces();
  std::vector<FacePlan> plans(nf);
  const MeshStore& view = store;
  const FacePlanner::SideTable sides = FacePlanner::side_table(plc);
  tbb::parallel_for(tbb::blocked_range<Index>(0, nf), [&](const tbb::blocked_range<Index>& range) {
    for (Index f = range.begin(); f != range.end(); ++f) {
      if (!face_needs_collar(plc, placement, f)) continue;
      try {
        FacePlanner(view, placement, radius, options_.height_factor, options_.height_jitter,
                    sides, f, plans[f]).run();
      } catch (const MeshingError& e) {
        plans[f].error = e.what();
      }
    }
  });
  for (const FacePlan& p : plans)
    if (!p.error.empty()) throw MeshingError(p.error);  // the first face's, whatever the threads
  const SectorRefinement refined = refine_sectors(store, plans);

  std::vector<PointRequest> batch;
  std::vector<std::size_t> offset(nf + 1, 0);
  std::uint64_t rule1 = 0, rule2 = 0, arc = 0, faces_with_collar = 0;
  for (Index f = 0; f < nf; ++f) {
    offset[f + 1] = offset[f] + plans[f].points.size();
    batch.insert(batch.end(), plans[f].points.begin(), plans[f].points.end());
    rule1 += plans[f].rule1;
    rule2 += plans[f].rule2;
    arc += plans[f].arc;
    faces_with_collar += plans[f].pieces.empty() ? 0 : 1;
  }
  context.progress(store, batch.size());
  const std::vector<Index> ids = store.insert_batch(batch);

  // 5. Pieces, in face order.
  std::uint64_t strips = 0, sectors = 0, collar_segments = 0;
  for (Index f = 0; f < nf; ++f) {
    for (PlannedPiece& pp : plans[f].pieces) {
      CollarPiece piece;
      piece.kind = pp.kind;
      piece.face = f;
      piece.base_a = pp.base_a;
      piece.base_b = pp.base_b;
      piece.segment = pp.segment;
      piece.radius = pp.radius;
      piece.chain.reserve(pp.chain.size());
      for (const ChainRef& c : pp.chain)
        piece.chain.push_back(c.planned ? ids[offset[f] + c.id] : c.id);
      (pp.kind == CollarPieceKind::strip ? strips : sectors) += 1;
      collar_segments += piece.chain.size() - 1;
      store.add_collar_piece(std::move(piece));
    }
    context.progress(store, nf - f);
  }

  StageReport rep;
  rep.inserted = halved.inserted + batch.size();
  rep.add_counter("2b points discarded", discarded);
  rep.add_counter("halving points on input segments", halved.counter("points on input segments"));
  rep.add_counter("halving points on box segments", halved.counter("points on box segments"));
  rep.add_counter("collared segments", placement.num_segments());
  rep.add_counter("collared vertices", placement.num_vertices());
  rep.add_counter("faces with a collar", faces_with_collar);
  rep.add_counter("collar points", batch.size());
  rep.add_counter("rule 1 points", rule1);
  rep.add_counter("rule 2 points", rule2);
  rep.add_counter("arc points", arc);
  rep.add_counter("arc points for empty circumballs", refined.added);
  rep.add_counter("arc points mirrored across a shared segment", refined.mirrored);
  rep.add_counter("arc refinement rounds", refined.rounds);
  rep.add_counter("sector end arcs left with a vertex in their ball", refined.blocked);
  rep.add_counter("strips", strips);
  rep.add_counter("sectors", sectors);
  rep.add_counter("collar segments", collar_segments);
  rep.add_counter("vertices with unequal end lengths", unequal);
  return rep;
}

std::unique_ptr<Stage> make_stage2c(const CollarOptions& options) {
  return std::make_unique<Stage2cCollar>(options);
}

}  // namespace sharpmesh
