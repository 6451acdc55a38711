// The quality of the 3D mesh and Rand & Walkington's Theorem 4: after Step 3, every
// tetrahedron with radius-edge ratio > kappa has its circumcenter in the circumball of a
// collar simplex ("near the collar"). quality_report finds the collar simplices near each
// tetrahedron completely (a bounding-volume hierarchy over all their circumballs), so
// near_collar == bad is a real check of the theorem, not of Step 3's own candidate sets.
#pragma once

#include "sharpmesh/modules/mesh_store.hpp"

#include <array>
#include <cstddef>
#include <span>
#include <string>

namespace sharpmesh {

struct QualityReport {
  double kappa = 0;
  std::size_t tets = 0;             // finite tetrahedra
  std::size_t collar_triangles = 0;    // collar simplices: triangles of collar pieces
  // ... and collar subsegments: those of collared segments and the end subsegments of
  // other segments at collared vertices (modules/collar_check.hpp's definition)
  std::size_t collar_subsegments = 0;
  double worst_ratio = 0;           // largest radius-edge ratio (0 without tets)
  std::size_t bad = 0;              // tetrahedra with ratio > kappa
  // Tetrahedra with ratio > kappa whose circumcenter lies strictly inside the circumball
  // of a collar simplex (collar triangle: the rounded test of in_triangle_circumball;
  // collared subsegment: the exact diametral-sphere test).
  std::size_t near_collar = 0;
  // Largest ratio over the tetrahedra whose circumcenter is not near the collar (0 if
  // none): <= kappa when Theorem 4 holds.
  double worst_ratio_not_near_collar = 0;
  // Extreme dihedral angles over all tetrahedra, degrees (0 and 0 without tets).
  double min_dihedral = 0, max_dihedral = 0;
  // Smallest dihedral angle over the tetrahedra whose circumcenter is not near the collar
  // (180 if there are none): what a finite-element code meets away from the sharp features.
  double min_dihedral_not_near_collar = 180;
  // Tetrahedra with a dihedral angle below kSmallDihedral[i] degrees, counted by where
  // their circumcenter is: near the collar (as near_collar) or not. A tet below 1 degree
  // also counts below 5 and 10.
  static constexpr std::array<double, 3> kSmallDihedral{1, 5, 10};
  std::array<std::size_t, 3> small_dihedral_near_collar{};
  std::array<std::size_t, 3> small_dihedral_not_near_collar{};

  // Theorem 4: every bad tetrahedron is near the collar.
  bool theorem4_holds() const { return near_collar == bad; }
  // One JSON object with the fields above (and "theorem4": theorem4_holds()).
  std::string to_json() const;
};

// The radius-edge ratio of live finite tetrahedron t, computed from its vertices in sorted
// id order (so the rounded value does not depend on the order the tetrahedron stores them).
double tet_radius_edge_ratio(const MeshStore& store, Delaunay3::TetId t);
// The circumcenter of live finite tetrahedron t as Step 3 inserts it and the report tests
// it: computed from the sorted vertices and accepted when the exact insphere predicate puts
// it strictly inside t's circumsphere; for a nearly flat tetrahedron whose rounded
// circumcenter fails that (or is not finite), the first face circumcenter that passes it
// (largest face first: for four nearly cocircular points it is near the centre of their
// circle, inside every sphere through them); NaN when none does.
Vec3 tet_circumcenter(const MeshStore& store, Delaunay3::TetId t);

// Measures the store's 3D mesh (sequentially over tetrahedra in tet-slot order; the
// result does not depend on the order). kappa: the radius-edge bound (finite, > 0).
// `excluded`, when not empty, has one flag per tet slot: flagged tets are left out (the
// exterior and holes that --drop-exterior drops and Step 3 does not refine).
QualityReport quality_report(const MeshStore& store, double kappa,
                             std::span<const char> excluded = {});

}  // namespace sharpmesh
