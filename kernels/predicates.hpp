// Exact geometric predicates for double-precision input.
//
// Every function returns the exact sign of its determinant for all finite double inputs:
// a floating-point filter with a proven error bound decides almost every call, and an
// exact fallback by floating-point expansion arithmetic (Priest; Shewchuk, "Adaptive
// Precision Floating-Point Arithmetic and Fast Robust Geometric Predicates", 1997)
// decides the rest. The kernels are compiled with -ffp-contract=off so the bounds hold.
//
// Sign conventions (Shewchuk's):
//  orient2d(a,b,c)   > 0  iff a, b, c are in counterclockwise order.
//  orient3d(a,b,c,d) > 0  iff d lies below the plane through a, b, c, "below" being the
//                         side from which a, b, c appear clockwise; i.e. the sign of
//                         det[a-d; b-d; c-d].
//  incircle(a,b,c,d) > 0  iff d lies inside the circle through a, b, c, given
//                         orient2d(a,b,c) > 0.
//  insphere(a,b,c,d,e) > 0 iff e lies inside the sphere through a, b, c, d, given
//                         orient3d(a,b,c,d) > 0.
#pragma once

#include <cstdint>

namespace sharpmesh {

enum class Sign : signed char { negative = -1, zero = 0, positive = 1 };

inline constexpr Sign operator-(Sign s) { return static_cast<Sign>(-static_cast<int>(s)); }
inline constexpr int to_int(Sign s) { return static_cast<int>(s); }

Sign orient2d(const double* a, const double* b, const double* c);
Sign orient3d(const double* a, const double* b, const double* c, const double* d);
Sign incircle(const double* a, const double* b, const double* c, const double* d);
Sign insphere(const double* a, const double* b, const double* c, const double* d,
              const double* e);

// Symbolically perturbed insphere: never zero for five distinct points with
// orient3d(a,b,c,d) != 0. Points are perturbed by lifting each point p to
// |p|^2 + eps^(rank(p)), rank being p's position in the lexicographic order of the
// coordinates, so the result depends only on the points, not on their ids or the order
// of a..d among themselves up to the orientation convention above.
Sign insphere_perturbed(const double* a, const double* b, const double* c, const double* d,
                        const double* e);

// Symbolically perturbed incircle in the same sense (for the 2D face triangulations).
Sign incircle_perturbed(const double* a, const double* b, const double* c, const double* d);

// How often each exact path ran (cheap relaxed atomic counters, summed over threads).
struct PredicateCounters {
  std::uint64_t orient2d_exact = 0;
  std::uint64_t orient3d_exact = 0;
  std::uint64_t incircle_exact = 0;
  std::uint64_t insphere_exact = 0;
  std::uint64_t perturbed_ties = 0;  // calls decided by the symbolic perturbation
};
PredicateCounters predicate_counters();
void reset_predicate_counters();

}  // namespace sharpmesh
