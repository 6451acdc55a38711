// Exact incidence tests between closed simplices (points, segments, triangles) of input
// points, decided by orient2d/orient3d only: the Plc validation's geometry. Every test is
// exact for all finite double coordinates. Triangles must be non-degenerate.
#pragma once

#include "sharpmesh/kernels/predicates.hpp"

#include <Eigen/Core>

namespace sharpmesh::detail {

using P3 = Eigen::Vector3d;

// orient2d of the projections that drop axis k, keeping (k+1)%3, (k+2)%3 in that order:
// the sign of the k-th component of (b-a) x (c-a), exactly.
Sign orient2d_drop(const P3& a, const P3& b, const P3& c, int k);
inline Sign orient3d(const P3& a, const P3& b, const P3& c, const P3& d) {
  return sharpmesh::orient3d(a.data(), b.data(), c.data(), d.data());
}

// True when a, b, c lie on one line (exactly).
bool collinear(const P3& a, const P3& b, const P3& c);
// An axis k such that dropping it keeps triangle abc non-degenerate, or -1 if a, b, c are
// collinear.
int plane_axis(const P3& a, const P3& b, const P3& c);

// p lies on the closed segment [a, b] (a != b).
bool point_on_segment(const P3& p, const P3& a, const P3& b);
// p lies in the closed triangle abc.
bool point_in_triangle(const P3& p, const P3& a, const P3& b, const P3& c);
// The closed segments [a, b] and [c, d] intersect.
bool segments_intersect(const P3& a, const P3& b, const P3& c, const P3& d);
// The closed segment [p, q] and the closed triangle abc intersect.
bool segment_triangle_intersect(const P3& p, const P3& q, const P3& a, const P3& b,
                                const P3& c);
// The closed triangles intersect.
bool triangles_intersect(const P3& a0, const P3& a1, const P3& a2, const P3& b0,
                         const P3& b1, const P3& b2);

// Segments [v, a] and [v, b] share more than v (they overlap along a ray).
bool segments_overlap_at(const P3& v, const P3& a, const P3& b);
// Segment [v, a] meets triangle (v, b1, b2) in more than v.
bool segment_enters_triangle_at(const P3& v, const P3& a, const P3& b1, const P3& b2);
// Triangles (v, a1, a2) and (v, b1, b2) meet in more than v.
bool triangles_intersect_at(const P3& v, const P3& a1, const P3& a2, const P3& b1,
                            const P3& b2);
// Triangles (u, w, a) and (u, w, b) meet in more than the edge [u, w] (they are coplanar
// and on the same side of it).
bool triangles_overlap_at_edge(const P3& u, const P3& w, const P3& a, const P3& b);

}  // namespace sharpmesh::detail
