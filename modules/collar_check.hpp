// Brute-force checks of the collar's properties (Rand & Walkington, Lemma 7 after Step 2c
// and Lemma 8 during Step 3; docs/collar.md, "Step 2c"), for tests and debug runs on small
// inputs. They read the store's collar records, face meshes and vertices and re-derive
// everything else (the collar simplices, their balls, the disjoint features) themselves.
//
// Lemma 7 (after Step 2c):
//  (i)   adjacent collar segments meet at non-acute angles;
//  (ii)  in each face, the diametral disk of each collar segment contains no vertex of the
//        face's mesh strictly inside;
//  (iii) the circumball of every collar simplex contains no mesh vertex strictly inside;
//  (iv)  the circumball of every collar simplex meets no input feature (vertex, segment,
//        face; the box excluded) disjoint from the simplex's features.
// Lemma 8 (whenever Step 3's collar queue is empty): (iii), (i), and (ii) with the
// PROTECTING disks the store records instead of the diametral disks.
//
// Definitions used here:
//  - collar simplices: the collar subsegments (every subsegment of a collared segment, and
//    the end subsegments of other segments at a collared vertex -- they bound its sectors;
//    ball: the diametral sphere), and the collar triangles (the triangles inside a face of
//    the face's mesh whose three corners are vertices of one piece of that face; ball: the
//    smallest sphere through the corners, centred in their plane);
//  - adjacent collar segments: consecutive chain edges of a piece, and chain edges of two
//    different pieces of a face meeting at a collar point, except the chain edges that are
//    the end side of another piece (a sector's first chord (q1, p(q1)) is the end of the
//    strip next to it: it lies inside the collar, not on its boundary, and meets the
//    strip's collar segment at slightly less than 90 degrees by construction);
//  - the simplex's features: the owners of its vertices; a feature counts for (iv) when it
//    is disjoint (Plc::disjoint) from every one of them.
//
// Tolerances: the collar points are rounded constructions, and several configurations are
// exactly cocircular or right-angled in exact arithmetic (a uniform strip's four vertices
// lie on one circle; the chords of a 90 degree arc meet at 90 degrees). So every test but
// the diametral-sphere test of subsegments (exact: in_diametral_sphere) is made with a
// relative slack: a violation is a point inside by more than `slack` times the radius, an
// angle whose cosine exceeds `slack`. The default 1e-9 is far above the rounding of the
// constructions (~1e-15 relative) and far below any real violation.
#pragma once

#include "sharpmesh/modules/mesh_store.hpp"

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace sharpmesh {

struct CollarViolation {
  // 1..4: Lemma 7's (i)..(iv) ((ii) with protecting disks in Lemma 8); 0: piece tiling.
  int property = 0;
  // The vertex inside a disk or ball, when there is one (kNoIndex otherwise).
  Index vertex = kNoIndex;
  std::string what;  // which property, which piece/simplex/vertex, by how much
};

struct CollarCheckOptions {
  double slack = 1e-9;
  // Stop collecting after this many violations of one property (0: no limit).
  std::size_t max_violations = 20;
};

// A collar simplex and its ball (in 3D).
struct CollarSimplex {
  int dim = 1;  // 1: collar subsegment, 2: collar triangle
  std::array<Index, 3> vertices{kNoIndex, kNoIndex, kNoIndex};  // store ids (dim + 1 used)
  Index face = kNoIndex;  // triangles: their face
  Index piece = kNoIndex;  // triangles: their piece; subsegments: kNoIndex
  Index segment = kNoIndex;  // subsegments: their segment
  Vec3 center = Vec3::Zero();
  double radius = 0;
};

// Every collar simplex of the store (subsegments by segment, then triangles by face).
std::vector<CollarSimplex> collar_simplices(const MeshStore& store);

// (i)
std::vector<CollarViolation> check_collar_angles(const MeshStore& store,
                                                 const CollarCheckOptions& options = {});
// (ii) with diametral disks (protecting = false) or the recorded protecting disks.
std::vector<CollarViolation> check_collar_disks(const MeshStore& store, bool protecting,
                                                const CollarCheckOptions& options = {});
// (iii)
std::vector<CollarViolation> check_collar_circumballs(const MeshStore& store,
                                                      const CollarCheckOptions& options = {});
// (iv)
std::vector<CollarViolation> check_collar_disjoint_features(const MeshStore& store,
                                                            const CollarCheckOptions& options = {});
// Every piece is a union of face triangles with no vertex inside: its collar triangles
// cover its polygon (base, ends, chain), area for area, and every piece has some.
std::vector<CollarViolation> check_collar_pieces(const MeshStore& store,
                                                 const CollarCheckOptions& options = {});

// Lemma 7: (i) + (ii, diametral) + (iii) + (iv).
std::vector<CollarViolation> check_lemma7(const MeshStore& store,
                                          const CollarCheckOptions& options = {});
// Lemma 8: (iii) + (i) + (ii, protecting).
std::vector<CollarViolation> check_lemma8(const MeshStore& store,
                                          const CollarCheckOptions& options = {});

// The violations, one per line (for test output).
std::string to_string(const std::vector<CollarViolation>& violations);

}  // namespace sharpmesh
