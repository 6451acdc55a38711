// Geometric constructions in double precision: circumcenters and circumradii, tetrahedron
// quality measures, distances, plane frames.
//
// Unlike the predicates these are rounded computations. Every formula works with
// differences relative to one vertex (Shewchuk, "Lecture Notes on Geometric Robustness",
// 2013), so the error scales with the simplex's own size, not with its distance from the
// origin. Decisions are never taken on these values alone: combinatorial questions go
// to kernels/predicates.hpp.
//
// Degenerate input (collinear triangle, flat tetrahedron, zero normal) has no defined
// circumcenter, normal or frame; those functions then return non-finite values (inf or
// NaN) rather than arbitrary finite ones, so callers can check std::isfinite; the
// circumradii and radius_edge_ratio return +inf.
#pragma once

#include <Eigen/Core>

#include <array>

namespace sharpmesh {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;

// Center of the circle through a, b, c (in their plane).
Vec3 circumcenter(const Vec3& a, const Vec3& b, const Vec3& c);
double circumradius(const Vec3& a, const Vec3& b, const Vec3& c);

// Center of the sphere through a, b, c, d.
Vec3 circumcenter(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);
double circumradius(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

// Length of the shortest of the six edges.
double shortest_edge(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);
// Circumradius / shortest edge (sqrt(6)/4 ~ 0.612 for the regular tetrahedron, the
// minimum; infinite for a flat one). The quality measure of Step 3 (kappa).
double radius_edge_ratio(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

// The six dihedral angles in radians, at the edges ab, ac, ad, bc, bd, cd (angle between
// the two faces sharing the edge, measured inside the tetrahedron; 0 or pi when flat).
std::array<double, 6> dihedral_angles(const Vec3& a, const Vec3& b, const Vec3& c,
                                      const Vec3& d);

// The cosine of the smallest of the six dihedral angles, from the outward unit face
// normals (cos = -n_i . n_j at the edge of faces i and j): no arc tangent, for comparing
// tets by their smallest angle (a larger cosine is a smaller angle). 1 for a flat or
// degenerate tetrahedron.
double smallest_dihedral_cosine(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d);

// Closest point of segment ab to p, and its distance (a == b is allowed).
Vec3 closest_point_on_segment(const Vec3& p, const Vec3& a, const Vec3& b);
double distance_point_segment(const Vec3& p, const Vec3& a, const Vec3& b);

// Signed distance of p from the plane through `origin` with unit normal `normal`
// (positive on the side the normal points to).
double signed_distance_point_plane(const Vec3& p, const Vec3& origin, const Vec3& normal);

// Closest point of triangle abc (the filled triangle) to p, and its distance. A
// degenerate triangle is treated as the union of its edges.
Vec3 closest_point_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);
double distance_point_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c);

// Unit normal of triangle abc, right-handed (counterclockwise seen from the normal's tip).
Vec3 triangle_normal(const Vec3& a, const Vec3& b, const Vec3& c);

// An orthonormal right-handed frame (u, v, normal) of a plane: u x v = normal. Built
// with the branch-free construction of Duff et al., "Building an Orthonormal Basis,
// Revisited" (JCGT 6(1), 2017): no cancellation and no near-zero division for any unit
// normal (unlike "cross with a fixed axis"); u and v depend continuously on the normal
// except where normal.z changes sign.
struct PlaneFrame {
  Vec3 origin = Vec3::Zero();
  Vec3 u = Vec3::UnitX();
  Vec3 v = Vec3::UnitY();
  Vec3 normal = Vec3::UnitZ();

  // In-plane coordinates of p's orthogonal projection, relative to the origin.
  Vec2 to_local(const Vec3& p) const;
  // The point origin + q.x u + q.y v.
  Vec3 to_world(const Vec2& q) const;
  // Signed distance of p from the plane.
  double height(const Vec3& p) const;
};
// Frame with the given normal (normalised here; need not be unit) and origin.
PlaneFrame plane_frame(const Vec3& normal, const Vec3& origin = Vec3::Zero());

}  // namespace sharpmesh
