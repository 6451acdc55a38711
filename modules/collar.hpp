// Collar records of the mesh-hierarchy store (Rand & Walkington, Step 2c and Step 3;
// docs/architecture.md, "The mesh-hierarchy store"; docs/collar.md).
//
// The collar of a face is made of PIECES, each fixed when Step 2c creates it (the paper:
// "the collar region never changes", only its simplices do):
//  - a STRIP along one subsegment (base_a, base_b) of a collared input segment, on one side
//    of it in the face: the region between the subsegment and its collar segment, whose
//    ends are the collar points of base_a and base_b (rules 1 and 2 of Step 2c);
//  - a SECTOR around an input vertex q0 (`base_a`) in the face, of radius `radius` (the
//    common end length at q0): the region between q0 and a chain of chords of the circle of
//    that radius about q0 (rule 3), from the circle point on one segment of the face at q0
//    to the circle point on the next segment (counterclockwise about the face normal).
// The piece's collar polyline is `chain` (store vertex ids): for a strip, the collar points
// of base_a then base_b (then more as Step 3 splits it, in order); for a sector, the circle
// points in angular order. Consecutive chain vertices are the piece's COLLAR SEGMENTS
// (chain edge i = (chain[i], chain[i+1])). Each is an interior constraint of the face mesh
// (so the strip/sector stays a union of face triangles), and has a PROTECTING DISK in the
// face plane (Lemma 8): the diametral disk initially; when a collar segment is split, each
// child gets the smallest disk containing it and contained in the parent's disk (for a
// strip: the child's diametral disk; for a sector, whose split point is the arc midpoint,
// the disk tangent to the parent's at the child's old endpoint: the paper's Figure 7).
//
// COLLAR SIMPLICES (the paper's Step 2c): the subsegments of collared segments, and the
// triangles between a subsegment or input vertex and its collar segments, i.e. the face
// triangles inside the collar region. Here: a triangle is a collar simplex of a piece when
// its three vertices are vertices of the piece (base_a, base_b and the chain) -- the strip
// is convex and the sector star-shaped about q0, with no vertex inside (Lemma 7), so those
// are the triangles tiling the piece -- or when it lies across the common side of two
// adjacent strips, which is no constraint and which the face mesh may flip
// (collar_triangle_piece; docs/collar.md, "Triangles across two pieces").
//
// Collared segments and vertices (where a collar is placed at all) are chosen by Step 2c's
// collar policy and recorded here, so Step 3 knows which subsegments are protected.
#pragma once

#include "sharpmesh/modules/plc.hpp"

#include <array>
#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

namespace sharpmesh {

class MeshStore;
struct Subsegment;

// Tag of a collar segment's constraint in its face mesh: this bit set, the piece id in the
// low bits (segment constraints carry their Plc segment id, always below it).
inline constexpr std::uint32_t kCollarConstraintTag = 0x80000000u;

// A disk in a face's plane: centre (a 3D point on the plane) and radius.
struct CollarDisk {
  Vec3 center = Vec3::Zero();
  double radius = 0;
};

enum class CollarPieceKind : std::uint8_t { strip, sector };

struct CollarPiece {
  CollarPieceKind kind = CollarPieceKind::strip;
  Index face = kNoIndex;
  // strip: the subsegment (base_a before base_b along `segment`); sector: base_a is the
  // store vertex of the input point q0 and base_b is kNoIndex, `segment` kNoIndex.
  Index base_a = kNoIndex, base_b = kNoIndex;
  Index segment = kNoIndex;
  // sector: the circle's radius (|q - q0| for every chain vertex q, up to rounding);
  // strip: 0.
  double radius = 0;
  // The collar polyline (see above), at least 2 vertices.
  std::vector<Index> chain;
  // disks[i] protects chain edge i (chain.size() - 1 entries).
  std::vector<CollarDisk> disks;
};

// A collar segment: chain edge `edge` of piece `piece`.
struct CollarSegmentRef {
  Index piece = kNoIndex;
  Index edge = kNoIndex;
  friend bool operator==(const CollarSegmentRef&, const CollarSegmentRef&) = default;
};

class CollarRecords {
 public:
  bool empty() const { return pieces_.empty(); }
  std::span<const CollarPiece> pieces() const { return pieces_; }
  const CollarPiece& piece(Index p) const { return pieces_[p]; }
  Index num_pieces() const { return static_cast<Index>(pieces_.size()); }
  std::size_t num_collar_segments() const;

  // Where a collar is placed (Step 2c's policy). Sized by the store (Plc segments /
  // vertices); false everywhere until Step 2c sets them.
  bool segment_collared(Index plc_segment) const {
    return plc_segment < collared_segments_.size() && collared_segments_[plc_segment];
  }
  bool vertex_collared(Index plc_vertex) const {
    return plc_vertex < collared_vertices_.size() && collared_vertices_[plc_vertex];
  }
  std::span<const std::uint8_t> collared_segments() const { return collared_segments_; }
  std::span<const std::uint8_t> collared_vertices() const { return collared_vertices_; }

  // The pieces having store vertex v as a vertex (base or chain), sorted; empty for
  // vertices of no piece.
  std::span<const Index> pieces_of_vertex(Index v) const;

  // The piece of which triangle (a, b, c) of a face mesh is a collar simplex, or kNoIndex.
  // A collar simplex is a face triangle inside the collar region of its face (the union of
  // the face's pieces, docs/collar.md "Triangles across two pieces"):
  //  - its three vertices are vertices of one piece (the piece is convex, a sector
  //    star-shaped about q0, and no vertex lies inside it, so the triangle tiles it); or
  //  - its vertices are vertices of two ADJACENT strips (consecutive subsegments of one
  //    segment, on the same side in the same face: they share a base vertex q and the collar
  //    point p(q), and their common side (q, p(q)) is no face-mesh constraint, so the face
  //    mesh may flip it), and the triangle lies on the piece's side of each of its edges
  //    that is a collar segment (exact orient2d on the face-mesh frame coordinates); the
  //    piece returned is then the one owning such an edge, or the earlier strip.
  // Needs the store for the face frames and points. O(pieces of a).
  Index collar_triangle_piece(const MeshStore& store, Index a, Index b, Index c) const;
  // The strip after (before) strip p along its segment on the same side of the same face
  // (sharing base_b and chain.back() with p: its base_a and chain.front()), or kNoIndex.
  Index next_strip(Index p) const { return adjacent_strip(p, true); }
  Index previous_strip(Index p) const { return adjacent_strip(p, false); }
  // Whether subsegment s is protected by the collar (a collar simplex): a subsegment of a
  // collared segment that lies in a face (the collar strips of its faces run beside it),
  // or an end subsegment at a collared vertex (it bounds that vertex's sectors even when
  // its segment is not collared). The inner subsegments of a collared segment in no face
  // are not: no strip protects them, so Step 3 refines them by Ruppert's rule as those of
  // an uncollared segment (docs/collar.md, "Segments in no face"). Step 3 splits only the
  // subsegments that are not collar simplices.
  bool is_collar_subsegment(const MeshStore& store, const Subsegment& s) const;
  // The same for mesh edge (a, b): false when it is no subsegment. Needs the store's chains.
  bool is_collar_subsegment(const MeshStore& store, Index a, Index b) const;

  // The collar segments of the piece that have store vertex v as an endpoint (appended,
  // by increasing edge index). O(1) expected.
  void segments_at(Index piece, Index v, std::vector<CollarSegmentRef>& out) const;
  // The index of v in the piece's chain (its first occurrence: a closed circle around an
  // isolated point repeats its first vertex at the end), or kNoIndex. O(1) expected.
  Index chain_position(Index piece, Index v) const;
  // Endpoints of a collar segment.
  std::array<Index, 2> endpoints(const CollarSegmentRef& s) const {
    const CollarPiece& p = pieces_[s.piece];
    return {p.chain[s.edge], p.chain[s.edge + 1]};
  }
  const CollarDisk& disk(const CollarSegmentRef& s) const {
    return pieces_[s.piece].disks[s.edge];
  }

 private:
  friend class MeshStore;
  std::vector<CollarPiece> pieces_;
  std::vector<std::uint8_t> collared_segments_, collared_vertices_;
  // CSR-free incremental index: per store vertex, its pieces (sorted).
  std::vector<std::vector<Index>> vertex_pieces_;
  // Per piece: chain vertex -> its first index in the chain.
  std::vector<std::unordered_map<Index, Index>> positions_;
  void index_vertex(Index v, Index piece);
  Index adjacent_strip(Index p, bool after) const;
  // The piece having a, b and c as vertices, or kNoIndex.
  Index common_piece(Index a, Index b, Index c) const;
  // Whether triangle t (vertices of strips p and q, adjacent) lies in their union.
  bool inside_adjacent_strips(const MeshStore& store, Index p, Index q,
                              const std::array<Index, 3>& t, Index* owner) const;
  // Re-records the chain positions of piece p from index `from` on (after an insertion).
  void index_chain(Index p, std::size_t from);
};

// Geometry shared by Step 2c, Step 3 and the checks (modules/collar.cpp).
//
// Whether p lies strictly inside disk d, measured in the plane (p is projected onto it):
// |p' - c|^2 < r^2 in double precision. The disks are constructions (rounded centres), so
// this is not an exact predicate; Step 3 uses it only to choose which collar segment to
// split (never for a combinatorial decision the mesh depends on for validity).
bool in_disk(const CollarDisk& d, const Vec3& normal, const Vec3& p);
// The diametral disk of segment (a, b) (a and b on the face plane).
CollarDisk diametral_disk(const Vec3& a, const Vec3& b);
// The child protecting disk of a split: the smallest disk containing segment (x, y),
// tangent internally to `parent` at x (x on the parent's boundary, y inside it). Falls back
// to the diametral disk of (x, y) when that is contained in the parent.
CollarDisk child_disk(const CollarDisk& parent, const Vec3& x, const Vec3& y);
// The store ids of the piece's polygon: [base_a, base_b, chain reversed] for a strip,
// [q0, chain] for a sector (a closed circle's chain repeats its first vertex).
void piece_polygon(const CollarPiece& piece, std::vector<Index>& out);
// Whether point p of the piece's face lies strictly inside the piece's region: the polygon
// [base_a, base_b, chain reversed] of a strip (convex), [q0, chain] of a sector (star-shaped
// about q0; a closed circle's chain repeats its first vertex). Exact: orient2d on the frame
// coordinates of the face mesh (FaceTriangulation::to_local, the coordinates it stores; p
// is projected the same way), over the fan of the polygon from its first vertex: strictly
// inside a fan triangle, or on a fan diagonal between two of them; a point on the polygon's
// boundary is not inside. Only the projection of p is rounded.
bool in_piece_region(const MeshStore& store, const CollarPiece& piece, const Vec3& p);
// Whether p lies strictly inside the circumball (smallest enclosing sphere through the
// three vertices: centre the circumcentre, in the triangle's plane) of triangle (a, b, c):
// |p - o|^2 < R^2 with o rounded (docs/collar.md).
bool in_triangle_circumball(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& p);

}  // namespace sharpmesh
