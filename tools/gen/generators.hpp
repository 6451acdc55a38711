// Generators of the example inputs of Rand & Walkington (IMR 2008), Section 5: the
// square pyramid (Figs. 8-9), the wheel of rectangular spokes beside a disjoint base face
// (Figs. 10-12) and the complex of 100 wheels of Table 1 (Fig. 13).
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

}  // namespace sharpmesh::gen
