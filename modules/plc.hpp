// The piecewise linear complex (PLC): sharpmesh's input model.
//
// Points, segments (the edges of face polygons plus standalone edges, deduplicated) and
// planar faces (outer loops, hole loops, interior segments, isolated points), with their
// incidence, an O(1) disjointness query (the paper's 1-feature-size and lfs witnesses are
// decided by it), the enclosing box as part of the complex, and the angles between
// adjacent features (where a collar is needed). Built from a PlcInput by Plc::build, which
// validates first (docs/architecture.md, "Bad input") and throws InputError.
#pragma once

#include "sharpmesh/modules/plc_input.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace sharpmesh {

using Vec3 = Eigen::Vector3d;
using Index = std::uint32_t;
inline constexpr Index kNoIndex = ~Index(0);

enum class FeatureDim : std::uint8_t { vertex = 0, segment = 1, face = 2, volume = 3 };

// One input feature: a vertex, a segment or a face of the Plc (or the volume).
struct FeatureRef {
  FeatureDim dim = FeatureDim::volume;
  Index id = kNoIndex;
  friend bool operator==(const FeatureRef&, const FeatureRef&) = default;
};

struct PlcSegment {
  Index a = kNoIndex, b = kNoIndex;  // endpoint vertex ids, a < b
  bool box = false;                   // one of the 12 box edges
  int marker = 0;                     // boundary marker from the file (0 if none)
  int line = 0;                       // source line (0 if none or generated)
};

// A planar face. Its frame is orthonormal: x = origin + s*u + t*v, normal = u x v.
struct PlcFace {
  Vec3 origin = Vec3::Zero(), u = Vec3::UnitX(), v = Vec3::UnitY(), normal = Vec3::UnitZ();
  // Closed boundary loops, each a cyclic list of vertex ids. Outer loops run
  // counterclockwise about `normal`, hole loops clockwise; the face is the region they
  // bound (a face may have several outer loops when a facet has disjoint parts).
  std::vector<std::vector<Index>> loops;
  std::vector<Index> boundary_segments;  // segment ids along the loops
  std::vector<Index> interior_segments;  // segment ids inside the face, face on both sides
  std::vector<Index> isolated_points;    // vertex ids inside the face, on no segment of it
  std::vector<Index> vertices;           // every vertex of the face, sorted
  int marker = 0;                        // facet boundary marker from the file
  Index facet = kNoIndex;                // index of the source facet in the PlcInput
  int line = 0;                          // source line of the facet (0 if none)
  bool box = false;                      // one of the 6 box faces
};

// Angles between adjacent input features, in degrees (180/none where a feature has no
// adjacent pair of that kind). Definitions (docs/plc.md):
//  - segment-segment: the angle between two segments at a shared endpoint, in (0, 180].
//  - segment-face: for a segment s with an endpoint v on a face f that does not contain s,
//    the angle between s and f's plane, counted when the orthogonal projection of s onto
//    the plane points into f at v (the closed wedge of f at v). When it points outside,
//    the direction of f closest to s runs along a segment of f at v, and that angle is
//    already a segment-segment angle. So min over both kinds = the smallest angle between
//    s and any direction into f from v.
//  - face-face: the dihedral angle between the half-planes of two faces at a shared
//    segment, in (0, 180] (two coplanar faces on opposite sides of it: 180). Faces that
//    share only a vertex contribute no face-face angle.
// The overall minima cover input features only (the box is disjoint from the input, its
// angles are all 90); the per-feature arrays cover every feature, box included.
struct PlcAngles {
  double min_segment_segment = 180;  // two segments at a shared vertex
  double min_segment_face = 180;     // a segment and a face at a shared vertex, segment not in face
  double min_face_face = 180;        // dihedral angle of two faces at a shared segment
  double min_overall() const;
  // Per feature: the smallest angle between that feature and any feature adjacent to it.
  std::vector<double> per_vertex;   // smallest angle of any pair of features at the vertex
  std::vector<double> per_segment;  // smallest angle involving the segment
  std::vector<double> per_face;     // smallest angle involving the face
};

class Plc {
 public:
  struct Options {
    // The enclosing box is the bounding box of the input enlarged on every side by
    // box_margin times the length of its longest side (a positive number, at most
    // kMaxBoxMargin; the box must stay farther from the input than double precision
    // resolves).
    double box_margin = 0.1;
    // The largest box_margin accepted: a larger box only adds vertices far from the input
    // (the mesh grades out to the box), and the tool stalls on margins of 10^15.
    static constexpr double kMaxBoxMargin = 1e6;
    // Relative planarity tolerance: a facet vertex may be off the facet's plane (Newell
    // normal of its largest polygon, through that polygon's centroid) by at most
    // planarity_tolerance * (diagonal of the input bounding box). Real models carry
    // rounding from their generators (pittest1.poly: quads 1.4e-6 x diagonal off planar),
    // so the default admits 1e-5. The face's geometry is its triangulation
    // (face_triangles), which validation tests exactly.
    double planarity_tolerance = 1e-5;
    bool add_box = true;
  };

  // Validates and builds. Throws InputError naming the file, line or feature ids and the
  // measured quantity for every problem listed in docs/architecture.md, "Bad input".
  static Plc build(const PlcInput& input, const Options& options);
  static Plc build(const PlcInput& input) { return build(input, Options{}); }

  const std::string& source() const { return source_; }

  // The scale of every coordinate the Plc holds (points, box, face origins, region and
  // hole points): the input's coordinates times 2^scale_exponent(). Plc::build normalises
  // an input whose size (the largest side of its bounding box) is outside
  // [2^-kScaleWindow, 2^kScaleWindow) to a size in [1, 2), so that the exact predicates
  // and the constructions never underflow or overflow (docs/plc.md, "Scale"); every other
  // input keeps its coordinates (exponent 0). A power of two is exact in both directions,
  // so a mesh built on the Plc is the input's mesh scaled by 2^scale_exponent(): its
  // writers divide it back out (to_input).
  int scale_exponent() const { return scale_exponent_; }
  static constexpr int kScaleWindow = 64;
  // A point or length of the Plc (or of a mesh built on it) in the input's coordinates.
  Vec3 to_input(const Vec3& p) const;
  double to_input(double length) const;

  // How messages name input vertex v (v < num_input_points()): the file's own id
  // (PlcInput::point_ids, index_base) and its source line (0: unknown).
  std::int64_t file_id(Index v) const;
  int point_line(Index v) const;

  // Vertices: input points first (ids 0..num_input_points()-1, in file order), then the
  // 8 box corners (when the box was added).
  std::span<const Vec3> points() const { return points_; }
  const Vec3& point(Index v) const { return points_[v]; }
  Index num_points() const { return static_cast<Index>(points_.size()); }
  Index num_input_points() const { return num_input_points_; }
  bool is_box_vertex(Index v) const { return v >= num_input_points_; }

  std::span<const PlcSegment> segments() const { return segments_; }
  const PlcSegment& segment(Index s) const { return segments_[s]; }
  Index num_segments() const { return static_cast<Index>(segments_.size()); }

  std::span<const PlcFace> faces() const { return faces_; }
  const PlcFace& face(Index f) const { return faces_[f]; }
  Index num_faces() const { return static_cast<Index>(faces_.size()); }

  // The enclosing box [lo, hi] (when added; else the bounding box of the input).
  const Vec3& box_lo() const { return box_lo_; }
  const Vec3& box_hi() const { return box_hi_; }
  // Bounding box of the input points alone.
  const Vec3& input_lo() const { return input_lo_; }
  const Vec3& input_hi() const { return input_hi_; }

  // Incidence.
  std::span<const Index> segments_at(Index v) const;        // segments with endpoint v
  std::span<const Index> faces_at(Index v) const;           // faces having v as a vertex
  std::span<const Index> faces_of_segment(Index s) const;   // faces containing segment s
  Index find_segment(Index a, Index b) const;               // kNoIndex if none
  bool face_has_vertex(Index f, Index v) const;             // v is a vertex of face f; O(1)
  bool face_has_segment(Index f, Index s) const;            // s is a segment of face f

  // A triangulation of face f in its plane, constrained by its loops and interior segments,
  // with its isolated points as vertices; triangles run counterclockwise about the face
  // normal. This is the face's geometry for validation and angles (exact even when the
  // face is non-planar within the tolerance). Vertex ids are Plc vertex ids.
  std::span<const std::array<Index, 3>> face_triangles(Index f) const;

  // True when the two features share no point (after validation features meet only in
  // shared vertices and segments, so this is "share no vertex"). The volume touches
  // everything (disjoint(volume, x) is false), and a feature is never disjoint from
  // itself. Expected O(1) (face-face pairs meeting only at a vertex with more than
  // kHubDegree faces cost O(number of such vertices of the smaller face)).
  bool disjoint(FeatureRef a, FeatureRef b) const;
  static constexpr Index kHubDegree = 32;

  const PlcAngles& angles() const { return angles_; }

  // Region and hole points carried over from the input (for region ids by flood fill).
  std::span<const PlcInput::Region> regions() const { return regions_; }
  std::span<const Vec3> volume_holes() const { return volume_holes_; }
  // Their source lines, for messages (0: unknown).
  int region_line(std::size_t k) const { return k < region_lines_.size() ? region_lines_[k] : 0; }
  int volume_hole_line(std::size_t k) const {
    return k < volume_hole_lines_.size() ? volume_hole_lines_[k] : 0;
  }
  // True when p lies outside the input's bounding box (so in the exterior region).
  bool outside_input_box(const Vec3& p) const {
    return (p.array() < input_lo_.array()).any() || (p.array() > input_hi_.array()).any();
  }

 private:
  friend class PlcBuilder;
  std::string source_;
  int scale_exponent_ = 0;
  std::vector<Vec3> points_;
  std::vector<int> point_lines_;
  std::vector<std::int64_t> point_ids_;
  int index_base_ = 0;
  Index num_input_points_ = 0;
  std::vector<PlcSegment> segments_;
  std::vector<PlcFace> faces_;
  Vec3 box_lo_ = Vec3::Zero(), box_hi_ = Vec3::Zero();
  Vec3 input_lo_ = Vec3::Zero(), input_hi_ = Vec3::Zero();
  // CSR incidence arrays.
  std::vector<Index> seg_at_offset_, seg_at_;
  std::vector<Index> face_at_offset_, face_at_;
  std::vector<Index> face_of_seg_offset_, face_of_seg_;
  std::vector<Index> face_tri_offset_;
  std::vector<std::array<Index, 3>> face_tris_;
  // Open-addressing hash set/map of packed 64-bit keys (implementation in plc.cpp).
  struct PairTable {
    std::vector<std::uint64_t> keys;  // kEmpty marks a free slot
    std::vector<Index> values;
    static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);
    void build(std::span<const std::uint64_t> keys, std::span<const Index> values);
    Index find(std::uint64_t key) const;  // kNoIndex if absent
    bool contains(std::uint64_t key) const { return find(key) != kNoIndex; }
  };
  PairTable segment_table_;      // (a, b) -> segment id
  PairTable vertex_face_table_;  // (v, f) -> 0 for every vertex v of face f
  PairTable face_pair_table_;    // (f, g), f < g, faces sharing a vertex of <= kHubDegree faces
  std::vector<Index> face_hub_offset_, face_hub_;  // per face: its vertices with > kHubDegree faces
  PlcAngles angles_;
  std::vector<PlcInput::Region> regions_;
  std::vector<Vec3> volume_holes_;
  std::vector<int> region_lines_, volume_hole_lines_;
};

// Throws InputError naming the features when `plc` has features closer than double
// precision can separate, which no refinement can mesh (docs/plc.md, "Scale"): a
// coordinate that is not 0 but below 2^-150 (once normalised, Plc::scale_exponent), a
// segment shorter than 64 units in the last place of its coordinates, or an enclosing box
// that close to the input. Every Pipeline checks its Plc so (modules/pipeline.hpp);
// Plc::build does not, since such a PLC is still a valid one.
void check_meshable(const Plc& plc);

}  // namespace sharpmesh
