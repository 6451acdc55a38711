// Plc::build's normalisation of the input's scale and its representability checks
// (implementation detail; docs/plc.md, "Scale").
//
// Why a power of two: multiplying a double by 2^k is exact as long as the result stays
// normal, and it commutes with every rounded +, -, *, / and sqrt (each result is the
// exact one scaled, rounded the same way). The exact predicates only need their
// expansions not to underflow or overflow, so a mesh computed on the input times 2^k is,
// bit for bit, the mesh of the input times 2^k. Translating would not be exact, so the
// input is never shifted.
#pragma once

#include "sharpmesh/modules/plc.hpp"
#include "sharpmesh/modules/plc_input.hpp"

namespace sharpmesh::detail {

// check_meshable (modules/plc.hpp): nonzero coordinates the mesher sees (after scaling)
// must be at least 2^kMinCoordinateExponent. The exact predicates multiply up to five
// coordinate differences; the lowest bit of a product of five numbers of magnitude
// 2^-150, 2^(5 (-150 - 52)) = 2^-1010, is still above the smallest double (2^-1074), so
// no partial product underflows.
inline constexpr int kMinCoordinateExponent = -150;

// check_meshable (modules/plc.hpp): segments, and the box's gap to the input, must be at
// least this many units in the last place of their coordinates. The stages split a
// subsegment into 4 and then 2 parts and place collar points at fractions of it, each of
// which must round to a distinct point (a 1e-15 segment at 0.4, 9 units, fails at its
// first split; one of 1e-14, 90 units, meshes).
inline constexpr double kMinSeparationUlps = 64;

// The exponent k of the scale Plc::build applies (Plc::scale_exponent()): 0 when the
// input's size -- the largest side of its bounding box, or its largest |coordinate| when
// all points coincide -- is within [2^-Plc::kScaleWindow, 2^Plc::kScaleWindow), else the
// k that brings that size into [1, 2). The points must be finite.
int normalising_exponent(const PlcInput& in);

// `in` with every coordinate (points, facet holes, volume holes, region points) times
// 2^k, and each region's volume constraint times 2^3k.
PlcInput scaled_input(const PlcInput& in, int k);

// Throws InputError naming the vertex and its line when a coordinate is nonzero but would
// become subnormal times 2^k (k < 0 only), so that the scaling would not be exact.
void check_scaling(const PlcInput& in, int k);

// The unit in the last place of doubles of magnitude |x| (the smallest subnormal for 0).
double ulp(double x);

}  // namespace sharpmesh::detail
