// Hole points for facet holes: a point strictly inside a hole loop, in the region of the
// facet's arrangement that the loop bounds on its inner side (used by the surface reader
// for merged coplanar regions and by the .poly writer). Decided by exact orient2d tests
// on the input coordinates, projected to a coordinate plane (dropping one coordinate is
// exact, and preserves orientation up to a known sign).
#pragma once

#include <Eigen/Core>

#include <array>
#include <optional>
#include <span>

namespace sharpmesh::detail {

using Vec2 = Eigen::Vector2d;
using Vec3d = Eigen::Vector3d;

// Exact 2D tests: the sign of orient2d as an int; q on the closed segment [a, b]; the
// closed segments [a, b] and [c, d] share a point.
int orient(const Vec2& a, const Vec2& b, const Vec2& c);
bool on_segment(const Vec2& a, const Vec2& b, const Vec2& q);
bool segments_meet(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d);

// The orientation of a simple polygon (+1 counterclockwise, -1 clockwise): the turn at
// its lexicographically smallest vertex; 0 when that turn is degenerate (not simple).
int polygon_orientation(std::span<const Vec2> polygon);

// A point strictly inside the bounded side of `loop` (a simple closed polygon, vertices
// in order, either orientation) and in the same cell of the arrangement as the points
// just inside its edges: no edge of `loop`, no edge of `other_edges` and no point of
// `other_points` is on it or separates it from the loop. Among a few candidates (one
// per long edge: a point pushed inwards from the edge's midpoint, each verified
// exactly), the one farthest from every edge is returned; nullopt when the loop is
// degenerate or no candidate could be verified.
std::optional<Vec2> point_inside_loop(std::span<const Vec2> loop,
                                      std::span<const std::array<Vec2, 2>> other_edges,
                                      std::span<const Vec2> other_points);

// The axis to drop when projecting a plane with (approximate) normal `normal` to a
// coordinate plane: the one of its largest component.
int projection_axis(const Vec3d& normal);

// p without coordinate `drop`: (p[drop+1], p[drop+2]) cyclically, so that the projection
// preserves orientation about +e_drop.
Vec2 project(const Vec3d& p, int drop);

// The point of the plane through `origin` with normal `normal` that projects to `q`.
Vec3d lift(const Vec2& q, int drop, const Vec3d& origin, const Vec3d& normal);

}  // namespace sharpmesh::detail
