// The smallest distance between two disjoint features of the input (vertices, segments,
// faces; the enclosing box left out). The local feature size lfs(x) (Rand & Walkington,
// Definition 2) is the radius of the smallest ball about x meeting two disjoint features,
// so lfs(x) >= gap / 2 everywhere: a lower bound of the feature size that Ruppert's
// refinement grades its points to on inputs without small angles. The lean strategy
// (stages/mesher.hpp) stops a Step-3-only attempt whose points come much closer together
// than that (a cascade at a small angle) and runs the paper's steps instead.
#pragma once

#include "sharpmesh/modules/plc.hpp"

namespace sharpmesh {

// The gap, computed in double precision (a rounded distance: it is a threshold, never
// decides combinatorics), with a bounding-volume hierarchy over the features. When no two
// input features are disjoint (a single face, a lone segment), the diagonal of the input's
// bounding box.
double feature_gap(const Plc& plc);

}  // namespace sharpmesh
