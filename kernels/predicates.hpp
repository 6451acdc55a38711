// Exact geometric predicates for double-precision input.
//
// Every function returns the exact sign of its determinant for all finite double inputs:
// a floating-point filter with a proven error bound decides almost every call, and an
// exact fallback by floating-point expansion arithmetic (Priest; Shewchuk, "Adaptive
// Precision Floating-Point Arithmetic and Fast Robust Geometric Predicates", 1997)
// decides the rest. The kernels are compiled with -ffp-contract=off so the bounds hold.
// (The filters below are inline; their bounds also hold if a translation unit that
// includes this header lets the compiler contract a*b+c into fused multiply-adds, see
// docs/predicates.md. They do not hold under -ffast-math or x87 excess precision.)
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
// Equivalently: incircle is the sign of det[(p_x, p_y, |p|^2, 1)] over the rows
// p = a, b, c, d and insphere the sign of det[(p_x, p_y, p_z, |p|^2, 1)] over the rows
// p = a, b, c, d, e; orient2d / orient3d are the same determinants without the |p|^2
// column. All of them are antisymmetric under exchanging two arguments.
//
// Points are passed as pointers to 2 (orient2d, incircle) or 3 consecutive doubles.
// The functions are thread-safe and never allocate.
#pragma once

#include <cfloat>
#include <cmath>
#include <cstdint>

namespace sharpmesh {

enum class Sign : signed char { negative = -1, zero = 0, positive = 1 };

inline constexpr Sign operator-(Sign s) { return static_cast<Sign>(-static_cast<int>(s)); }
inline constexpr int to_int(Sign s) { return static_cast<int>(s); }

inline Sign orient2d(const double* a, const double* b, const double* c);
inline Sign orient3d(const double* a, const double* b, const double* c, const double* d);
inline Sign incircle(const double* a, const double* b, const double* c, const double* d);
inline Sign insphere(const double* a, const double* b, const double* c, const double* d,
                     const double* e);

// Symbolically perturbed insphere: never zero for five distinct points with
// orient3d(a,b,c,d) != 0. Points are perturbed by lifting each point p to
// |p|^2 + eps^(rank(p)), rank being p's position in the lexicographic order of the
// coordinates, so the result depends only on the points, not on their ids or the order
// of a..d among themselves up to the orientation convention above.
//
// Precisely: eps > 0 is infinitesimal and ranks are counted downwards, so that the
// lexicographically LARGEST point (compare x, then y, then z) carries the LARGEST
// perturbation: for points p >lex q, eps^rank(p) dominates every multiple of
// eps^rank(q). The perturbed determinant is linear in the lifts:
//   D_eps = D + sum_p eps^rank(p) * C_p,  C_p = cofactor of |p|^2 = +-orient3d(other four),
// so when D = insphere(...) = 0 the sign is that of C_p for the largest p (in the order
// above) with C_p != 0. This is the Delaunay triangulation of the points with
// infinitesimal weights, so it is consistent: the perturbed result is antisymmetric
// under exchanging two arguments, like insphere, and equals insphere whenever insphere
// is not zero. Coincident points are not distinct: for them the result is
// deterministic but has no geometric meaning. Zero is returned only if all five points
// are coplanar (then every C_p vanishes).
Sign insphere_perturbed(const double* a, const double* b, const double* c, const double* d,
                        const double* e);

// Symbolically perturbed incircle in the same sense (for the 2D face triangulations):
// lifts |p|^2 + eps^rank(p), lexicographic order on (x, y), largest point perturbed most,
// cofactors +-orient2d(other three). Zero only if all four points are collinear.
Sign incircle_perturbed(const double* a, const double* b, const double* c, const double* d);

// How often each exact path ran (cheap relaxed atomic counters, summed over threads).
struct PredicateCounters {
  std::uint64_t orient2d_exact = 0;
  std::uint64_t orient3d_exact = 0;
  std::uint64_t incircle_exact = 0;
  std::uint64_t insphere_exact = 0;
  // insphere_exact calls that its cheap compensated stage left to the exact stages
  // (expansion arithmetic, or the short translated formula): (near-)exact zeros.
  std::uint64_t insphere_expansion = 0;
  std::uint64_t perturbed_ties = 0;  // calls decided by the symbolic perturbation
};
PredicateCounters predicate_counters();
void reset_predicate_counters();

// ---------------------------------------------------------------------------------------
// Implementation: inline floating-point filters, out-of-line exact fallbacks.
namespace detail {

// The filters assume IEEE double arithmetic evaluated in double (not x87 extended).
static_assert(FLT_EVAL_METHOD == 0, "sharpmesh predicates need FLT_EVAL_METHOD == 0");

// Exact fallbacks (kernels/predicates.cpp). They count themselves in the counters.
Sign orient2d_exact(const double* a, const double* b, const double* c);
Sign orient3d_exact(const double* a, const double* b, const double* c, const double* d);
Sign incircle_exact(const double* a, const double* b, const double* c, const double* d);
Sign insphere_exact(const double* a, const double* b, const double* c, const double* d,
                    const double* e);

// Filter coefficient for an evaluation tree of rounding depth k (docs/predicates.md):
// c_k = k u (1 + 2^-40), u = 2^-53, which exceeds k u / ((1 - 2 k u)(1 - u)^2).
constexpr double filter_coefficient(int k) { return (k + k * 0x1p-40) * 0x1p-53; }
inline constexpr double kOrient2dBound = filter_coefficient(4);
inline constexpr double kOrient3dBound = filter_coefficient(8);
inline constexpr double kIncircleBound = filter_coefficient(11);
inline constexpr double kInsphereBound = filter_coefficient(16);
// Covers the absolute errors of underflowing products (each at most 2^-1075, times the
// cofactor magnitude H of that product): the bound adds kUnderflowGuard * (H + 1).
inline constexpr double kUnderflowGuard = DBL_MIN;  // 2^-1022

// +1 / -1 if |det| > bound decides the sign, 0 if undecided. Branch-free, so that the
// caller's only branch (decided or not) is almost always predicted right. NaN or
// infinite bounds (overflow) make both comparisons false.
inline int filter_result(double det, double bound) {
  return static_cast<int>(det > bound) - static_cast<int>(-det > bound);
}

}  // namespace detail

inline Sign orient2d(const double* a, const double* b, const double* c) {
  const double acx = a[0] - c[0], bcx = b[0] - c[0];
  const double acy = a[1] - c[1], bcy = b[1] - c[1];
  const double l = acx * bcy, r = acy * bcx;
  const double det = l - r;
  const double perm = std::fabs(l) + std::fabs(r);
  const double bound = detail::kOrient2dBound * perm + detail::kUnderflowGuard;
  const int s = detail::filter_result(det, bound);
  if (s != 0) [[likely]] return static_cast<Sign>(s);
  return detail::orient2d_exact(a, b, c);
}

inline Sign orient3d(const double* a, const double* b, const double* c, const double* d) {
  const double adx = a[0] - d[0], bdx = b[0] - d[0], cdx = c[0] - d[0];
  const double ady = a[1] - d[1], bdy = b[1] - d[1], cdy = c[1] - d[1];
  const double adz = a[2] - d[2], bdz = b[2] - d[2], cdz = c[2] - d[2];
  const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
  const double cdxady = cdx * ady, adxcdy = adx * cdy;
  const double adxbdy = adx * bdy, bdxady = bdx * ady;
  const double det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) +
                     cdz * (adxbdy - bdxady);
  const double az = std::fabs(adz), bz = std::fabs(bdz), cz = std::fabs(cdz);
  const double perm = (std::fabs(bdxcdy) + std::fabs(cdxbdy)) * az +
                      (std::fabs(cdxady) + std::fabs(adxcdy)) * bz +
                      (std::fabs(adxbdy) + std::fabs(bdxady)) * cz;
  const double bound = detail::kOrient3dBound * perm +
                       detail::kUnderflowGuard * (az + bz + cz + 1.0);
  const int s = detail::filter_result(det, bound);
  if (s != 0) [[likely]] return static_cast<Sign>(s);
  return detail::orient3d_exact(a, b, c, d);
}

inline Sign incircle(const double* a, const double* b, const double* c, const double* d) {
  const double adx = a[0] - d[0], bdx = b[0] - d[0], cdx = c[0] - d[0];
  const double ady = a[1] - d[1], bdy = b[1] - d[1], cdy = c[1] - d[1];
  const double bdxcdy = bdx * cdy, cdxbdy = cdx * bdy;
  const double alift = adx * adx + ady * ady;
  const double cdxady = cdx * ady, adxcdy = adx * cdy;
  const double blift = bdx * bdx + bdy * bdy;
  const double adxbdy = adx * bdy, bdxady = bdx * ady;
  const double clift = cdx * cdx + cdy * cdy;
  const double det = alift * (bdxcdy - cdxbdy) + blift * (cdxady - adxcdy) +
                     clift * (adxbdy - bdxady);
  const double perm = (std::fabs(bdxcdy) + std::fabs(cdxbdy)) * alift +
                      (std::fabs(cdxady) + std::fabs(adxcdy)) * blift +
                      (std::fabs(adxbdy) + std::fabs(bdxady)) * clift;
  const double bound = detail::kIncircleBound * perm +
                       detail::kUnderflowGuard * (alift + blift + clift + 1.0);
  const int s = detail::filter_result(det, bound);
  if (s != 0) [[likely]] return static_cast<Sign>(s);
  return detail::incircle_exact(a, b, c, d);
}

inline Sign insphere(const double* a, const double* b, const double* c, const double* d,
                     const double* e) {
  const double aex = a[0] - e[0], bex = b[0] - e[0], cex = c[0] - e[0], dex = d[0] - e[0];
  const double aey = a[1] - e[1], bey = b[1] - e[1], cey = c[1] - e[1], dey = d[1] - e[1];
  const double aez = a[2] - e[2], bez = b[2] - e[2], cez = c[2] - e[2], dez = d[2] - e[2];
  const double aexbey = aex * bey, bexaey = bex * aey;
  const double bexcey = bex * cey, cexbey = cex * bey;
  const double cexdey = cex * dey, dexcey = dex * cey;
  const double dexaey = dex * aey, aexdey = aex * dey;
  const double aexcey = aex * cey, cexaey = cex * aey;
  const double bexdey = bex * dey, dexbey = dex * bey;
  const double ab = aexbey - bexaey, bc = bexcey - cexbey, cd = cexdey - dexcey;
  const double da = dexaey - aexdey, ac = aexcey - cexaey, bd = bexdey - dexbey;
  const double abc = aez * bc - bez * ac + cez * ab;
  const double bcd = bez * cd - cez * bd + dez * bc;
  const double cda = cez * da + dez * ac + aez * cd;
  const double dab = dez * ab + aez * bd + bez * da;
  const double alift = aex * aex + aey * aey + aez * aez;
  const double blift = bex * bex + bey * bey + bez * bez;
  const double clift = cex * cex + cey * cey + cez * cez;
  const double dlift = dex * dex + dey * dey + dez * dez;
  const double det = (dlift * abc - clift * dab) + (blift * cda - alift * bcd);

  const double az = std::fabs(aez), bz = std::fabs(bez), cz = std::fabs(cez),
               dz = std::fabs(dez);
  const double p_ab = std::fabs(aexbey) + std::fabs(bexaey);
  const double p_bc = std::fabs(bexcey) + std::fabs(cexbey);
  const double p_cd = std::fabs(cexdey) + std::fabs(dexcey);
  const double p_da = std::fabs(dexaey) + std::fabs(aexdey);
  const double p_ac = std::fabs(aexcey) + std::fabs(cexaey);
  const double p_bd = std::fabs(bexdey) + std::fabs(dexbey);
  const double perm = (p_cd * bz + p_bd * cz + p_bc * dz) * alift +
                      (p_da * cz + p_ac * dz + p_cd * az) * blift +
                      (p_ab * dz + p_bd * az + p_da * bz) * clift +
                      (p_bc * az + p_ac * bz + p_ab * cz) * dlift;
  const double lifts = alift + blift + clift + dlift;
  const double bound = detail::kInsphereBound * perm +
                       detail::kUnderflowGuard * ((az + bz + cz + dz + 1.0) * lifts + 1.0);
  const int s = detail::filter_result(det, bound);
  if (s != 0) [[likely]] return static_cast<Sign>(s);
  return detail::insphere_exact(a, b, c, d, e);
}

}  // namespace sharpmesh
