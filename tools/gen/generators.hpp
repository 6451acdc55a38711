// Generators of the example inputs of Rand & Walkington (IMR 2008), Section 5: the
// square pyramid (Figs. 8-9), the wheel of rectangular spokes beside a disjoint base face
// (Figs. 10-12) and the complex of 100 wheels of Table 1 (Fig. 13); and of the controls
// and hard sharp cases the tests and benchmarks mesh (cube, nested cubes, T-junction,
// needle, fan, comb, slit cube, cone, coplanar squares, L-shape with a hole). Every
// input the test suite meshes is made here, so a clone of the repository tests itself.
//
// Each returns a raw PlcInput (validate it with Plc::build). Facet markers are the 1-based
// facet numbers. Vertex order within a wheel: hub start, hub end, then per spoke its outer
// vertex at the hub start's height and at the hub end's height, then the base's 4 corners.
// Every generator is deterministic: for a given seed it returns bit-identical coordinates
// on a given platform (the random numbers are mapped from std::mt19937_64 by our own code,
// not by the standard library's distributions, whose output differs between libraries).
#pragma once

#include "sharpmesh/modules/plc_input.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace sharpmesh::gen {

// The seed the paper's inputs are generated with by default (the year of the paper).
inline constexpr std::uint64_t kDefaultSeed = 2008;

// Square pyramid: base [0,1]^2 at z = 0, apex (0.5, 0.5, 1). Every base-side dihedral
// angle is atan(2) = 63.43 degrees < 90, so the paper collars all four base edges.
// 5 vertices, 8 segments, 5 faces.
PlcInput pyramid();

struct WheelOptions {
  // Number of rectangular spokes (at least 1), evenly spaced 360/spokes degrees apart
  // about the hub segment (0,0,0)-(0,0,1). Each spoke is the 1x1 rectangle from the hub
  // to radius 1.
  int spokes = 20;
  // Add the disjoint square base face, 2.5 x 2.5, centred on the hub's axis, 0.01 below
  // the hub start (the paper's "additional disjoint face" very close to the wheel).
  bool base = true;
};

// A wheel: `spokes` faces meeting only at their common hub segment, plus (optionally) the
// base face. With spokes = K: 2K+2 (+4) vertices, 3K+1 (+4) segments, K (+1) faces; the
// smallest dihedral angle is 360/K degrees. The default is the paper's 20-spoke example.
PlcInput wheel(const WheelOptions& options);
inline PlcInput wheel() { return wheel(WheelOptions{}); }

struct MultiwheelOptions {
  std::uint64_t seed = kDefaultSeed;
  // Give every wheel a base face too (side 2.5R, 0.01R below its hub start, R the wheel's
  // spoke radius). The paper's Table 1 input has none.
  bool bases = false;
};

// The paper's Table 1 input: 100 pairwise disjoint wheels with 3 to 16 spokes each, of
// random spoke radius (0.5 to 0.9) and hub length (0.5 to 1.1 times the radius), random
// orientation and position in the cube [0,12]^3 (larger only if the wheels did not fit),
// their bounding spheres pairwise separated by a clearance. The spoke counts come from
// multiwheel_spoke_counts, so the input has exactly 1556 vertices, 2134 segments and 678
// faces (without bases; with bases 1956, 2534 and 778).
PlcInput multiwheel(const MultiwheelOptions& options);
inline PlcInput multiwheel() { return multiwheel(MultiwheelOptions{}); }

// Number of wheels and total number of spokes of the paper's multiwheel input: a wheel
// with k spokes has 2k+2 vertices, 3k+1 segments and k faces, so 100 wheels with 678
// spokes in all give 1556 vertices, 2134 segments and 678 faces.
inline constexpr int kMultiwheelWheels = 100;
inline constexpr int kMultiwheelSpokes = 678;
inline constexpr int kMultiwheelMinSpokes = 3;
inline constexpr int kMultiwheelMaxSpokes = 16;

// The spoke counts of multiwheel's wheels for a seed, in placement order: 100 counts in
// [3, 16] summing to 678, with 3 and 16 both present (so the smallest dihedral angle of
// the complex is 360/16 = 22.5 degrees), skewed towards few spokes.
std::vector<int> multiwheel_spoke_counts(std::uint64_t seed);

// ---- Controls and hard sharp cases -------------------------------------------------

// Unit cube [0,1]^3: 8 vertices, 12 segments, 6 faces, all angles 90 degrees.
PlcInput cube();

// Cube [0,2]^3 containing the disjoint cube [0.5,1.5]^3: 16, 24, 12.
PlcInput nested_cubes();

// Unit cube plus the 0.5 x 0.7 rectangle in the plane x = 0.5, y in [0.25, 0.75],
// z in [0.3, 1], hanging from the top face (its top edge is a segment inside the top
// face: a T-junction at 90 degrees): 12, 16, 7.
PlcInput tjunction();

// Tetrahedron A(0,0,0) B(1,0,0) C(0.5,1,0) D(0.5, cos a, sin a): the faces ABC and ABD
// meet at the dihedral angle a (degrees, default 1) along AB: 4, 6, 4.
PlcInput needle(double angle_degrees = 1.0);

// `count` triangles (apex, p_k, q_k) sharing only the apex (0,0,0): triangle k lies in the
// half-plane through the z axis at azimuth k*angle, with p_k at polar angle 60 degrees
// and q_k at 90 degrees, radius 1 (defaults: 10 triangles, 3 degrees apart).
PlcInput fan(int count = 10, double angle_degrees = 3.0);

// `plates` parallel rectangles (y in [0.25, 0.75], z in [0, 0.4]) in the planes
// x = 0.5 + (k - (plates-1)/2) * gap, standing on the unit square base at z = 0 whose
// facet holds their bottom edges as segments (defaults: 8 plates, gap 0.01).
PlcInput comb(int plates = 8, double gap = 0.01);

// Unit cube plus an internal 0.6 x 0.5 rectangle hinged on the segment x = 0.3,
// y in [0.2, 0.8] inside the bottom face, rising at `angle_degrees` (default 2) from it.
PlcInput cube_slit(double angle_degrees = 2.0);

// Circular cone of radius 0.5 and height 1 over the z = 0 plane: `sides` apex triangles
// and one `sides`-gon base (default 64).
PlcInput cone(int sides = 64);

// Two disjoint unit squares in parallel planes `gap` apart, the upper offset by
// (0.25, 0.25): 8, 8, 2.
PlcInput coplanar_squares(double gap);

// One L-shaped facet in z = 0 (the square [0,2]^2 without the notch [1,2]x[1,2]) with a
// square hole [0.25,0.75]^2 (and its hole point): 10 vertices, 10 segments, 1 face.
PlcInput lshape_hole();

// The unit square face in z = 0, with a vertex in the middle of its edge y = 0 and an
// isolated vertex (0.5, 0.6) inside it, and three standalone segments of length 0.4 rising
// at `angle_degrees` (default 3) from the face: from the corner (0,0) along the diagonal,
// from the edge vertex along +y, from the isolated vertex along +x. Encloses no volume:
// 9 vertices, 8 segments, 1 face.
PlcInput leaning_segments(double angle_degrees = 3.0);

// ---- By name ------------------------------------------------------------------------

// The named inputs, as `sharpmesh gen NAME` writes them: pyramid, cube, nested_cubes,
// tjunction, needle, fan, comb, cube_slit2deg, cone, coplanar_squares_1e-2,
// coplanar_squares_1e-3, lshape_hole, wheel12, wheel20, wheel20_nobase, multiwheel,
// multiwheel_base.
std::vector<std::string> example_names();

// The input called `name` (one of example_names()); std::invalid_argument otherwise.
PlcInput example(std::string_view name);

}  // namespace sharpmesh::gen
