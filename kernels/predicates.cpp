// Exact fallbacks of the predicates, the symbolic perturbations and the counters.
//
// An exact fallback runs when the inline filter (predicates.hpp) cannot decide. It tries,
// in order (docs/predicates.md has the proofs):
//  0. insphere only: compensated, the filter's tree with error-free transformations
//     and a first-order correction, with a compile-time O(u^2) error bound; decides
//     everything but (near-)exact zeros without expansion arithmetic (and replaces
//     stage 2 for insphere);
//  1. translated, when every difference p_i - p_last is exact in double (integer, grid,
//     clustered points): the plain floating-point formula if the differences span so
//     few bits that it is exact, else the translated determinant in expansions;
//  2. adaptive (orient2d, orient3d, incircle), for inexact differences: the exact determinant of the rounded
//     differences plus a floating-point first-order tail correction, with a proven
//     O(u^2) error bound; decides everything but (near-)exact zeros;
//  3. raw: the determinant of the raw coordinates with expansion arithmetic (all xy 2x2
//     minors, orient2d of the projections as sums of minors, orient3d as z-weighted
//     sums of those, incircle / insphere along the |p|^2 column). Always exact.
// Expansion arithmetic (kernels/detail/expansion.hpp) is exact only without overflow and
// without bits lost to underflow in products, so each stage checks the bit range of its
// leaves first: if a uniform scaling by a power of two (exact, and sign-preserving
// since the determinants are homogeneous) brings them into the range where a degree-d
// evaluation can neither overflow nor underflow, it works in double; otherwise
// (coordinates spanning more than ~400..1000 binary orders, depending on d) the raw
// determinant is evaluated in long double, whose 15-bit exponent holds every degree-5
// product of doubles exactly.
#include "sharpmesh/kernels/predicates.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <climits>
#include <cstdint>
#include <limits>

#include "sharpmesh/kernels/detail/expansion.hpp"

namespace sharpmesh {

namespace {

// ----------------------------------------------------------------------- counters
struct alignas(64) Counter {
  std::atomic<std::uint64_t> value{0};
  void bump() { value.fetch_add(1, std::memory_order_relaxed); }
  std::uint64_t get() const { return value.load(std::memory_order_relaxed); }
  void reset() { value.store(0, std::memory_order_relaxed); }
};
Counter g_orient2d_exact, g_orient3d_exact, g_incircle_exact, g_insphere_exact,
    g_insphere_expansion, g_perturbed_ties;

// ----------------------------------------------------------------------- bit ranges
// top: exponent of the highest set bit; low: exponent of the lowest set bit, over all
// nonzero coordinates (x = m 2^low with m odd).
struct BitRange {
  int top = INT_MIN;
  int low = INT_MAX;
  int min_top = INT_MAX;  // exponent of the highest set bit of the smallest one
  bool empty() const { return top == INT_MIN; }
};

inline void include(BitRange& r, double x) {
  if (x == 0) return;
  const auto bits = std::bit_cast<std::uint64_t>(x);
  const int biased = static_cast<int>((bits >> 52) & 0x7ff);
  std::uint64_t mant = bits & ((std::uint64_t{1} << 52) - 1);
  int e0 = -1074;  // exponent of the mantissa's unit bit
  if (biased != 0) {
    mant |= std::uint64_t{1} << 52;
    e0 = biased - 1075;
  }
  const int low = e0 + std::countr_zero(mant);
  const int top = e0 + static_cast<int>(std::bit_width(mant)) - 1;
  r.top = std::max(r.top, top);
  r.low = std::min(r.low, low);
  r.min_top = std::min(r.min_top, top);
}

// Safe ranges for evaluating a degree-d determinant in double (docs/predicates.md):
// with all coordinates below 2^(kTop+1), every intermediate magnitude is below
// 2^(d (kTop+1) + 16) <= 2^995, so neither sums nor Dekker's splitting (a * (2^27+1))
// overflow; with all lowest set bits at or above 2^kLow, every product of expansion
// components has lowest bit >= 2^(d kLow) >= 2^-1074, so no product loses bits.
struct DoubleRange {
  int top;
  int low;
};
constexpr DoubleRange kRange2{488, -537};
constexpr DoubleRange kRange3{325, -358};
constexpr DoubleRange kRange4{243, -268};
constexpr DoubleRange kRange5{194, -214};
static_assert(2 * (kRange2.top + 1) + 16 <= 995 && 2 * kRange2.low >= -1074);
static_assert(3 * (kRange3.top + 1) + 16 <= 995 && 3 * kRange3.low >= -1074);
static_assert(4 * (kRange4.top + 1) + 16 <= 995 && 4 * kRange4.low >= -1074);
static_assert(5 * (kRange5.top + 1) + 16 <= 995 && 5 * kRange5.low >= -1074);

// Long double must hold every degree-5 product of doubles: lowest bits down to
// 2^(5 * -1074), magnitudes up to 2^(5 * 1025 + 16) (and the splitter's headroom).
using Wide = long double;
static_assert(std::numeric_limits<Wide>::digits >= 53 &&
                  std::numeric_limits<Wide>::max_exponent >= 5 * 1025 + 16 + 40 &&
                  std::numeric_limits<Wide>::min_exponent - std::numeric_limits<Wide>::digits <=
                      -5 * 1074,
              "the exact predicates need an extended-range long double (x87 or binary128)");

// Scaling exponent k that brings the range into `ok`, or false if none exists.
inline bool scaling_for(const BitRange& r, DoubleRange ok, int& k) {
  k = 0;
  if (r.top > ok.top) {
    k = ok.top - r.top;
  } else if (r.low < ok.low) {
    k = ok.low - r.low;
  }
  return r.top + k <= ok.top && r.low + k >= ok.low;
}

// ----------------------------------------------------------------------- raw formulas
using detail::Exp;

// x + y = a - b exactly, x = fl(a - b) (Knuth).
inline void two_diff(double a, double b, double& x, double& y) {
  x = a - b;
  const double bv = a - x;
  const double av = x + bv;
  const double br = bv - b;
  const double ar = a - av;
  y = ar + br;
}

// m = p_x q_y - p_y q_x (at most 4 components).
template <class T>
inline void minor2(const T* p, const T* q, Exp<T, 4>& m) {
  Exp<T, 2> l, r;
  detail::product(p[0], q[1], l);
  detail::product(-p[1], q[0], r);
  detail::sum(l, r, m);
}

// orient2d of the xy projections of p_i, p_j, p_k from the minors:
// m(i,j) + m(j,k) + m(k,i), with m(k,i) = -m(i,k) (at most 12 components).
template <class T>
inline void orient2_from_minors(const Exp<T, 4>& mij, const Exp<T, 4>& mjk,
                                const Exp<T, 4>& mik, Exp<T, 12>& o) {
  Exp<T, 8> s;
  Exp<T, 4> mki;
  detail::sum(mij, mjk, s);
  detail::negate(mik, mki);
  detail::sum(s, mki, o);
}

// All xy minors and projected orientations of up to five points (indices i < j < k).
template <class T, int P>
struct Minors {
  Exp<T, 4> m[P][P];
  Exp<T, 12> o[P][P][P];
  explicit Minors(const T* const* p) {
    for (int i = 0; i < P; ++i)
      for (int j = i + 1; j < P; ++j) minor2(p[i], p[j], m[i][j]);
    for (int i = 0; i < P; ++i)
      for (int j = i + 1; j < P; ++j)
        for (int k = j + 1; k < P; ++k) {
          orient2_from_minors(m[i][j], m[j][k], m[i][k], o[i][j][k]);
          detail::compress(o[i][j][k]);
        }
  }
};

// orient3d(p_i, p_j, p_k, p_l) = det of rows (p, 1) =
//   + z_i O(j,k,l) - z_j O(i,k,l) + z_k O(i,j,l) - z_l O(i,j,k)  (at most 96 components).
template <class T, int P>
inline void orient3_from(const Minors<T, P>& mn, const T* const* p, int i, int j, int k, int l,
                         Exp<T, 96>& out) {
  Exp<T, 24> t0, t1, t2, t3;
  detail::scale(mn.o[j][k][l], p[i][2], t0);
  detail::scale(mn.o[i][k][l], -p[j][2], t1);
  detail::scale(mn.o[i][j][l], p[k][2], t2);
  detail::scale(mn.o[i][j][k], -p[l][2], t3);
  Exp<T, 48> s01, s23;
  detail::sum(t0, t1, s01);
  detail::sum(t2, t3, s23);
  detail::sum(s01, s23, out);
}

template <class T>
inline int orient2d_raw(const T* a, const T* b, const T* c) {
  Exp<T, 4> mab, mbc, mac;
  minor2(a, b, mab);
  minor2(b, c, mbc);
  minor2(a, c, mac);
  Exp<T, 12> o;
  orient2_from_minors(mab, mbc, mac, o);
  return detail::sign_of(o);
}

template <class T>
inline int orient3d_raw(const T* a, const T* b, const T* c, const T* d) {
  const T* p[4] = {a, b, c, d};
  const Minors<T, 4> mn(p);
  Exp<T, 96> o;
  orient3_from(mn, p, 0, 1, 2, 3, o);
  return detail::sign_of(o);
}

// s * (x^2 + y^2 [+ z^2]) * e, summed coordinate by coordinate: (e * (s x)) * x + ...
template <class T, int N, int D, int K>
inline void lift_times(const Exp<T, N>& e, const T* p, T s, Exp<T, K>& out) {
  static_assert(K >= D * 4 * N);
  Exp<T, 2 * N> once;
  Exp<T, 4 * N> twice[D];
  for (int i = 0; i < D; ++i) {
    detail::scale(e, s * p[i], once);
    detail::scale(once, p[i], twice[i]);
  }
  if constexpr (D == 2) {
    detail::sum(twice[0], twice[1], out);
  } else {
    Exp<T, 8 * N> xy;
    detail::sum(twice[0], twice[1], xy);
    detail::sum(xy, twice[2], out);
  }
}

// incircle = det rows (x, y, |p|^2, 1), expanded along the |p|^2 column:
//   + L_a O(b,c,d) - L_b O(a,c,d) + L_c O(a,b,d) - L_d O(a,b,c)  (at most 384 components).
template <class T>
inline int incircle_raw(const T* a, const T* b, const T* c, const T* d) {
  const T* p[4] = {a, b, c, d};
  const Minors<T, 4> mn(p);
  Exp<T, 96> t0, t1, t2, t3;
  lift_times<T, 12, 2>(mn.o[1][2][3], a, T(1), t0);
  lift_times<T, 12, 2>(mn.o[0][2][3], b, T(-1), t1);
  lift_times<T, 12, 2>(mn.o[0][1][3], c, T(1), t2);
  lift_times<T, 12, 2>(mn.o[0][1][2], d, T(-1), t3);
  Exp<T, 192> s01, s23;
  detail::sum(t0, t1, s01);
  detail::sum(t2, t3, s23);
  Exp<T, 384> det;
  detail::sum(s01, s23, det);
  return detail::sign_of(det);
}

// insphere = det rows (x, y, z, |p|^2, 1), expanded along the |p|^2 column:
//   - L_a O3(b,c,d,e) + L_b O3(a,c,d,e) - L_c O3(a,b,d,e) + L_d O3(a,b,c,e) - L_e O3(a,b,c,d)
// (each term at most 1152 components, the sum at most 5760).
template <class T>
inline int insphere_raw(const T* a, const T* b, const T* c, const T* d, const T* e) {
  const T* p[5] = {a, b, c, d, e};
  const Minors<T, 5> mn(p);
  constexpr int kMax = 5 * 1152;
  Exp<T, kMax> buf0, buf1;
  Exp<T, kMax>* acc = &buf0;
  Exp<T, kMax>* next = &buf1;
  Exp<T, 96> o3;
  Exp<T, 1152> term;
  for (int skip = 0; skip < 5; ++skip) {
    int idx[4], m = 0;
    for (int i = 0; i < 5; ++i)
      if (i != skip) idx[m++] = i;
    orient3_from(mn, p, idx[0], idx[1], idx[2], idx[3], o3);
    detail::compress(o3);
    const T s = (skip % 2 == 0) ? T(-1) : T(1);  // (-1)^((skip+1)+4)
    lift_times<T, 96, 3>(o3, p[skip], s, term);
    detail::compress(term);
    // acc holds at most skip * 1152 components, so the sum fits in kMax.
    next->n = detail::expansion_sum(acc->v, acc->n, term.v, term.n, next->v);
    detail::compress(*next);
    std::swap(acc, next);
  }
  return detail::sign_of(*acc);
}

// ----------------------------------------------------------------------- translated
// When every difference p_i - p_last is exact in double (two-diff has no tail: integer
// and grid points, clustered points by Sterbenz's lemma), the determinants are
// evaluated from the differences, which needs far fewer components than the raw form:
// first, if the differences span few bits, by the plain floating-point formula, which
// is then exact; otherwise by expansions of the translated formula.

// Differences of the first P-1 points minus the last, their bit range, and whether
// all of them are exact.
template <int P, int Dim>
struct Differences {
  double v[P - 1][3] = {};
  BitRange range;
  bool exact = true;
  explicit Differences(const double* const* pts) {
    for (int i = 0; i < P - 1; ++i)
      for (int j = 0; j < Dim; ++j) {
        double x, tail;
        two_diff(pts[i][j], pts[P - 1][j], x, tail);
        exact = exact && tail == 0;
        v[i][j] = x;
        include(range, x);
      }
  }
  void scale(int k) {
    if (k == 0) return;
    for (auto& p : v)
      for (int j = 0; j < Dim; ++j) p[j] = std::ldexp(p[j], k);
  }
};

// The floating-point formulas are exact when the differences are integer multiples of
// 2^low below 2^(top+1), span = top + 1 - low bits, and every node of the evaluation is
// then an integer multiple of 2^(j low) (j its degree) of magnitude below
// N 2^(j span) (N its number of monomials): exactly representable if N 2^(d span) <=
// 2^53 at the root (degree d), the worst node. N = 2, 6, 12, 72 for orient2d, orient3d,
// incircle, insphere; the ranges kRange* rule out underflow and overflow.
constexpr int kExactSpan2 = 26;  // 2 * 26 + 1 <= 53
constexpr int kExactSpan3 = 16;  // 3 * 16 + 3 <= 53 (6 < 2^3)
constexpr int kExactSpan4 = 12;  // 4 * 12 + 4 <= 53 (12 < 2^4)
constexpr int kExactSpan5 = 9;   // 5 * 9 + 7 <= 53 (72 < 2^7)

inline int span(const BitRange& r) { return r.top + 1 - r.low; }
inline int sign_double(double x) { return (x > 0) - (x < 0); }

inline int orient2d_fp(const double (*v)[3]) {
  return sign_double(v[0][0] * v[1][1] - v[0][1] * v[1][0]);
}
inline int orient3d_fp(const double (*v)[3]) {
  const double *a = v[0], *b = v[1], *c = v[2];
  return sign_double(a[2] * (b[0] * c[1] - c[0] * b[1]) + b[2] * (c[0] * a[1] - a[0] * c[1]) +
                     c[2] * (a[0] * b[1] - b[0] * a[1]));
}
inline int incircle_fp(const double (*v)[3]) {
  const double *a = v[0], *b = v[1], *c = v[2];
  const double al = a[0] * a[0] + a[1] * a[1], bl = b[0] * b[0] + b[1] * b[1],
               cl = c[0] * c[0] + c[1] * c[1];
  return sign_double(al * (b[0] * c[1] - c[0] * b[1]) + bl * (c[0] * a[1] - a[0] * c[1]) +
                     cl * (a[0] * b[1] - b[0] * a[1]));
}
// det3(p, q, r) of rows p, q, r (translated), expanded along z with xy minors m.
inline double det3_fp(const double* p, const double* q, const double* r) {
  return p[2] * (q[0] * r[1] - q[1] * r[0]) - q[2] * (p[0] * r[1] - p[1] * r[0]) +
         r[2] * (p[0] * q[1] - p[1] * q[0]);
}
inline int insphere_fp(const double (*v)[3]) {
  double lift[4];
  for (int i = 0; i < 4; ++i) lift[i] = v[i][0] * v[i][0] + v[i][1] * v[i][1] + v[i][2] * v[i][2];
  return sign_double(-lift[0] * det3_fp(v[1], v[2], v[3]) + lift[1] * det3_fp(v[0], v[2], v[3]) -
                     lift[2] * det3_fp(v[0], v[1], v[3]) + lift[3] * det3_fp(v[0], v[1], v[2]));
}

// Exact translated formulas on exact differences v_i = p_i - p_last.
// det3 of rows v_i, v_j, v_k = z_i m(j,k) - z_j m(i,k) + z_k m(i,j) (at most 24 components).
inline void det3_exp(const Exp<double, 4> (&m)[4][4], const double (*v)[3], int i, int j, int k,
                     Exp<double, 24>& out) {
  Exp<double, 8> t0, t1, t2;
  detail::scale(m[j][k], v[i][2], t0);
  detail::scale(m[i][k], -v[j][2], t1);
  detail::scale(m[i][j], v[k][2], t2);
  Exp<double, 16> s;
  detail::sum(t0, t1, s);
  detail::sum(s, t2, out);
}

template <int D>
inline void lift_exp(const double* p, Exp<double, 2 * D>& out) {
  Exp<double, 2> sq[3];
  for (int i = 0; i < D; ++i) detail::product(p[i], p[i], sq[i]);
  if constexpr (D == 2) {
    detail::sum(sq[0], sq[1], out);
  } else {
    Exp<double, 4> xy;
    detail::sum(sq[0], sq[1], xy);
    detail::sum(xy, sq[2], out);
  }
}

inline void orient2d_tr_exp(const double (*v)[3], Exp<double, 4>& m) { minor2(v[0], v[1], m); }
inline int orient2d_tr(const double (*v)[3]) {
  Exp<double, 4> m;
  orient2d_tr_exp(v, m);
  return detail::sign_of(m);
}

inline void orient3d_tr_exp(const double (*v)[3], Exp<double, 24>& d) {
  Exp<double, 4> m[4][4];
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) minor2(v[i], v[j], m[i][j]);
  det3_exp(m, v, 0, 1, 2, d);
}
inline int orient3d_tr(const double (*v)[3]) {
  Exp<double, 24> d;
  orient3d_tr_exp(v, d);
  return detail::sign_of(d);
}

// det rows (v_i.x, v_i.y, L_i), i = 0..2, along the lift column:
//   + L_0 m(1,2) - L_1 m(0,2) + L_2 m(0,1)  (at most 96 components).
inline void incircle_tr_exp(const double (*v)[3], Exp<double, 96>& det) {
  Exp<double, 4> m01, m02, m12, l0, l1, l2, nl1;
  minor2(v[0], v[1], m01);
  minor2(v[0], v[2], m02);
  minor2(v[1], v[2], m12);
  lift_exp<2>(v[0], l0);
  lift_exp<2>(v[1], l1);
  lift_exp<2>(v[2], l2);
  detail::negate(l1, nl1);
  Exp<double, 32> t0, t1, t2;
  detail::multiply(m12, l0, t0);
  detail::multiply(m02, nl1, t1);
  detail::multiply(m01, l2, t2);
  Exp<double, 64> s;
  detail::sum(t0, t1, s);
  detail::sum(s, t2, det);
}
inline int incircle_tr(const double (*v)[3]) {
  Exp<double, 96> det;
  incircle_tr_exp(v, det);
  return detail::sign_of(det);
}

// det rows (v_i, L_i), i = 0..3, along the lift column:
//   - L_0 det3(1,2,3) + L_1 det3(0,2,3) - L_2 det3(0,1,3) + L_3 det3(0,1,2)
// (each term at most 288 components, the sum at most 1152).
inline void insphere_tr_exp(const double (*v)[3], Exp<double, 1152>& det) {
  Exp<double, 4> m[4][4];
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) minor2(v[i], v[j], m[i][j]);
  Exp<double, 288> t[4];
  for (int skip = 0; skip < 4; ++skip) {
    int idx[3], n = 0;
    for (int i = 0; i < 4; ++i)
      if (i != skip) idx[n++] = i;
    Exp<double, 24> d, nd;
    det3_exp(m, v, idx[0], idx[1], idx[2], d);
    detail::compress(d);
    Exp<double, 6> l;
    lift_exp<3>(v[skip], l);
    detail::compress(l);
    if (skip % 2 == 0) {  // sign (-1)^((skip+1)+4)
      detail::negate(d, nd);
      detail::multiply(nd, l, t[skip]);
    } else {
      detail::multiply(d, l, t[skip]);
    }
    detail::compress(t[skip]);
  }
  Exp<double, 576> s01, s23;
  detail::sum(t[0], t[1], s01);
  detail::sum(t[2], t[3], s23);
  detail::sum(s01, s23, det);
}
inline int insphere_tr(const double (*v)[3]) {
  Exp<double, 1152> det;
  insphere_tr_exp(v, det);
  return detail::sign_of(det);
}


// ----------------------------------------------------------------------- adaptive
// Inexact differences (generic coordinates). With the rounded differences v = fl(p - q)
// and their exact tails t = (p - q) - v, |t| <= u |v| entrywise (u = 2^-53), the
// determinant F (homogeneous of degree d) splits as
//   F(v + t) = B + C1 + R,  B = F(v) exactly (translated expansions), C1 = grad F(v) . t,
// and |R| <= ((1 + u)^d - 1 - d u) P <= (d(d-1)/2 + O(u)) u^2 P with P the permanent
// of F at v (the sum of the absolute values of its expanded monomials). C1 is evaluated
// in floating point by a tree of rounding depth k (the leaves v, t are exact); its own
// permanent is at most d u P, so its error is at most gamma_k d u P. Altogether
//   |F - (B + fl(C1))| <= (d(d-1)/2 + d k + 1/2) u^2 P~,
// P~ the computed permanent (which is within (1 - gamma_5..7) of P), and the stage
// decides whenever B + fl(C1) (summed exactly) is farther than E = c P~ from zero,
// c = (d(d-1)/2 + d k + 1) u^2. It runs only when every nonzero |v| and |t| lies in a
// window [2^lo, 2^(hi+1)) that keeps the expansions of B exact (kRange*) and the
// floating-point products of C1, P~ and E far from underflow and overflow. It fails
// only when |F| is within ~100 u^2 P of zero: exact zeros, or worse than near-degenerate.
struct Window {
  int lo, hi;
};
constexpr Window kWindow2{-400, 400};
constexpr Window kWindow3{-280, 300};
constexpr Window kWindow4{-200, 220};
constexpr Window kWindow5{-150, 180};
constexpr double adaptive_coefficient(int d, int k) {
  return (d * (d - 1) / 2 + d * k + 1) * 0x1p-106;
}

template <int P, int Dim>
struct Split {
  double v[P - 1][3] = {};
  double t[P - 1][3] = {};
  BitRange range;
  explicit Split(const double (*q)[3]) {
    for (int i = 0; i < P - 1; ++i)
      for (int j = 0; j < Dim; ++j) {
        two_diff(q[i][j], q[P - 1][j], v[i][j], t[i][j]);
        include(range, v[i][j]);
        include(range, t[i][j]);
      }
  }
  // Scales v and t by a power of two (exactly: all stay normal) into the window, if the
  // range allows; the determinant's sign is invariant under the scaling.
  bool fit(Window w) {
    if (range.empty()) return true;
    int k = 0;
    if (range.top > w.hi) k = w.hi - range.top;
    else if (range.min_top < w.lo) k = w.lo - range.min_top;
    if (range.top + k > w.hi || range.min_top + k < w.lo) return false;
    if (k != 0)
      for (int i = 0; i < P - 1; ++i)
        for (int j = 0; j < Dim; ++j) {
          v[i][j] = std::ldexp(v[i][j], k);
          t[i][j] = std::ldexp(t[i][j], k);
        }
    return true;
  }
};

// sign(B + c1 + err) for every |err| <= e, or 0 if that is not determined.
template <int N>
inline int decide(const Exp<double, N>& b, double c1, double e) {
  Exp<double, N + 1> s;
  detail::grow(b, c1, s);
  Exp<double, N + 2> lo, hi;
  detail::grow(s, -e, lo);
  if (detail::sign_of(lo) > 0) return 1;
  detail::grow(s, e, hi);
  if (detail::sign_of(hi) < 0) return -1;
  return 0;
}

// orient2d: F = ax by - ay bx (a = v0, b = v1). C1 depth 3, d = 2.
inline int orient2d_adaptive(const double (*q)[3]) {
  Split<3, 2> s(q);
  if (!s.fit(kWindow2)) return 0;
  const double *a = s.v[0], *b = s.v[1], *ta = s.t[0], *tb = s.t[1];
  const double c1 = (ta[0] * b[1] + a[0] * tb[1]) - (ta[1] * b[0] + a[1] * tb[0]);
  const double perm = std::fabs(a[0] * b[1]) + std::fabs(a[1] * b[0]);
  Exp<double, 4> bexp;
  orient2d_tr_exp(s.v, bexp);
  return decide(bexp, c1, adaptive_coefficient(2, 3) * perm);
}

// orient3d: F = az Ma + bz Mb + cz Mc, Ma = bx cy - cx by, Mb = cx ay - ax cy,
// Mc = ax by - bx ay. C1 = (taz Ma + tbz Mb + tcz Mc) + (az dMa + bz dMb + cz dMc), depth 7.
inline int orient3d_adaptive(const double (*q)[3]) {
  Split<4, 3> s(q);
  if (!s.fit(kWindow3)) return 0;
  const double *a = s.v[0], *b = s.v[1], *c = s.v[2];
  const double *ta = s.t[0], *tb = s.t[1], *tc = s.t[2];
  const double ma = b[0] * c[1] - c[0] * b[1];
  const double mb = c[0] * a[1] - a[0] * c[1];
  const double mc = a[0] * b[1] - b[0] * a[1];
  const double dma = (tb[0] * c[1] + b[0] * tc[1]) - (tc[0] * b[1] + c[0] * tb[1]);
  const double dmb = (tc[0] * a[1] + c[0] * ta[1]) - (ta[0] * c[1] + a[0] * tc[1]);
  const double dmc = (ta[0] * b[1] + a[0] * tb[1]) - (tb[0] * a[1] + b[0] * ta[1]);
  const double c1 = ((ta[2] * ma + tb[2] * mb) + tc[2] * mc) + ((a[2] * dma + b[2] * dmb) + c[2] * dmc);
  const double perm = (std::fabs(b[0] * c[1]) + std::fabs(c[0] * b[1])) * std::fabs(a[2]) +
                      (std::fabs(c[0] * a[1]) + std::fabs(a[0] * c[1])) * std::fabs(b[2]) +
                      (std::fabs(a[0] * b[1]) + std::fabs(b[0] * a[1])) * std::fabs(c[2]);
  Exp<double, 24> bexp;
  orient3d_tr_exp(s.v, bexp);
  return decide(bexp, c1, adaptive_coefficient(3, 7) * perm);
}

// incircle: F = La Ma + Lb Mb + Lc Mc (2D minors as in orient3d, L = x^2 + y^2).
// C1 = sum (dL M + L dM), dL = 2 (x tx + y ty); depth 9.
inline int incircle_adaptive(const double (*q)[3]) {
  Split<4, 2> s(q);
  if (!s.fit(kWindow4)) return 0;
  const double *a = s.v[0], *b = s.v[1], *c = s.v[2];
  const double *ta = s.t[0], *tb = s.t[1], *tc = s.t[2];
  const double ma = b[0] * c[1] - c[0] * b[1];
  const double mb = c[0] * a[1] - a[0] * c[1];
  const double mc = a[0] * b[1] - b[0] * a[1];
  const double dma = (tb[0] * c[1] + b[0] * tc[1]) - (tc[0] * b[1] + c[0] * tb[1]);
  const double dmb = (tc[0] * a[1] + c[0] * ta[1]) - (ta[0] * c[1] + a[0] * tc[1]);
  const double dmc = (ta[0] * b[1] + a[0] * tb[1]) - (tb[0] * a[1] + b[0] * ta[1]);
  const double la = a[0] * a[0] + a[1] * a[1], lb = b[0] * b[0] + b[1] * b[1],
               lc = c[0] * c[0] + c[1] * c[1];
  const double dla = 2 * (a[0] * ta[0] + a[1] * ta[1]), dlb = 2 * (b[0] * tb[0] + b[1] * tb[1]),
               dlc = 2 * (c[0] * tc[0] + c[1] * tc[1]);
  const double c1 = ((dla * ma + la * dma) + (dlb * mb + lb * dmb)) + (dlc * mc + lc * dmc);
  const double perm = (std::fabs(b[0] * c[1]) + std::fabs(c[0] * b[1])) * la +
                      (std::fabs(c[0] * a[1]) + std::fabs(a[0] * c[1])) * lb +
                      (std::fabs(a[0] * b[1]) + std::fabs(b[0] * a[1])) * lc;
  Exp<double, 96> bexp;
  incircle_tr_exp(s.v, bexp);
  return decide(bexp, c1, adaptive_coefficient(4, 9) * perm);
}

// ----------------------------------------------------------------------- compensated
// insphere's cheap second stage (docs/predicates.md, "Compensated"): the filter's
// floating-point tree evaluated once more, now with every operation an error-free
// transformation (two-sum, two-product) whose exact error e is carried, together with
// the children's corrections, in a floating-point first-order correction c:
//   leaf v = fl(p - q):  c = t = (p - q) - v (exact, two-diff);
//   z = x +- y:          (z, e) = two_sum(x, +-y),   c_z = fl(fl(e + c_x) +- c_y);
//   z = x * y:           (z, e) = two_product(x, y), c_z = fl(fl(e + fl(x c_y)) + fl(y c_x)).
// With X the exact value of a node, x its computed value and d = X - x, sums give
// d_z = e + d_x +- d_y exactly and products d_z = e + x d_y + y d_x + d_x d_y, so c_z
// misses only the second-order d_x d_y and the roundings of c. Bounding, per node,
// |d| <= g P and |d - c| <= b P (P the node's permanent: leaves |p - q|, sums add,
// products multiply) gives the recurrences of Bound below (leaves: g = u, b = 0):
//   sum:     g_z = G + u (1 + G),  b_z = B + gamma_2 (u (1 + G) + G + B)
//            (G, B the larger of the children's g, b; |e| <= u |x +- y|);
//   product: g_z = (1 + u)(1 + g_x)(1 + g_y) - 1,
//            b_z = (1 + g_x) b_y + (1 + g_y) b_x + g_x g_y
//                  + gamma_3 (u (1 + g_x)(1 + g_y) + (1 + g_x)(g_y + b_y) + (1 + g_y)(g_x + b_x)).
// (|d_z| <= |e| + |X_x d_y| + |y d_x| for products; the rounding of c is gamma_2 resp.
// gamma_3 times the sum of its terms' magnitudes.) The same tree, instantiated with
// Bound, computes the root's g = 16 u and b = 242 u^2 at compile time. Then
// F = z + c + err with |err| <= b P, and the stage decides if z + c (summed exactly) is
// farther than E = fl(K P~) from zero, P~ the permanent computed in floating point at
// |v| and K = b (1 + 2^-20) + 2^-300: the factor covers P <= P~ / (1 - u)^13 (five
// leaves |p - q| <= |v| / (1 - u) per monomial, eight roundings in P~), the rounding of
// E and of the compile-time recurrence; the 2^-300 covers the absolute errors of
// underflowing correction products, each at most 2^-1075 times its cofactor
// <= 2 P_root / P_node <= 2^752 P_root, since all nonzero |v|, |t| are at least 2^-150
// (the window kWindow5) and P_node = 0 means the node and its correction are exactly 0.
// The main values' two-products are exact in that window (every degree-j value is a
// multiple of 2^(-202 j) >= 2^-1074, magnitudes stay below 2^920). The stage fails
// only within ~250 u^2 P of zero: exact zeros, and nothing much else.
struct Compensated {
  double x, c;  // computed value and first-order correction
};
inline Compensated operator+(Compensated a, Compensated b) {
  Compensated z;
  double e;
  detail::two_sum(a.x, b.x, z.x, e);
  z.c = (e + a.c) + b.c;
  return z;
}
inline Compensated operator-(Compensated a, Compensated b) {
  Compensated z;
  double e;
  detail::two_sum(a.x, -b.x, z.x, e);
  z.c = (e + a.c) - b.c;
  return z;
}
inline Compensated operator*(Compensated a, Compensated b) {
  Compensated z;
  double e;
  detail::two_product(a.x, b.x, z.x, e);
  z.c = (e + a.x * b.c) + b.x * a.c;
  return z;
}

// The error recurrences, evaluated at compile time. gamma_k is rounded up
// (k u (1 + 2^-40) > k u / (1 - k u)). Products (1 + a) b are expanded to b + a b: in
// double, 1 + u would round to 1. All terms are positive, so the compile-time roundings
// lose at most ~100 u relatively, which the factor 1 + 2^-20 below covers.
struct Bound {
  double g, b;
};
constexpr double kU = 0x1p-53;
constexpr double kGamma2 = detail::filter_coefficient(2);
constexpr double kGamma3 = detail::filter_coefficient(3);
constexpr double one_plus_times(double a, double b) { return b + a * b; }  // (1 + a) b
constexpr Bound operator+(Bound x, Bound y) {
  const double G = x.g > y.g ? x.g : y.g, B = x.b > y.b ? x.b : y.b;
  const double e = kU + kU * G;  // u (1 + G) bounds |e| / P
  return {G + e, B + kGamma2 * (e + G + B)};
}
constexpr Bound operator-(Bound x, Bound y) { return x + y; }
constexpr Bound operator*(Bound x, Bound y) {
  const double gg = x.g * y.g;
  const double prod = x.g + y.g + gg;           // (1 + g_x)(1 + g_y) - 1
  const double e = kU + kU * prod;              // u (1 + g_x)(1 + g_y) bounds |e| / P
  const double cy = one_plus_times(x.g, y.g + y.b);  // bounds |x c_y| / P
  const double cx = one_plus_times(y.g, x.g + x.b);  // bounds |y c_x| / P
  return {prod + e,
          one_plus_times(x.g, y.b) + one_plus_times(y.g, x.b) + gg + kGamma3 * (e + cy + cx)};
}

// The permanent: the same tree on |v| with subtractions as additions.
struct Permanent {
  double p;
};
constexpr Permanent operator+(Permanent x, Permanent y) { return {x.p + y.p}; }
constexpr Permanent operator-(Permanent x, Permanent y) { return {x.p + y.p}; }
constexpr Permanent operator*(Permanent x, Permanent y) { return {x.p * y.p}; }

// insphere's determinant of the differences v_i = p_i - p_4 (the filter's tree):
//   (L_3 abc - L_2 dab) + (L_1 cda - L_0 bcd), L_i = (x_i^2 + y_i^2) + z_i^2.
template <class N>
constexpr N insphere_tree(const N (&v)[4][3]) {
  auto minor = [&](int i, int j) { return v[i][0] * v[j][1] - v[j][0] * v[i][1]; };
  const N ab = minor(0, 1), bc = minor(1, 2), cd = minor(2, 3);
  const N da = minor(3, 0), ac = minor(0, 2), bd = minor(1, 3);
  const N abc = (v[0][2] * bc - v[1][2] * ac) + v[2][2] * ab;
  const N bcd = (v[1][2] * cd - v[2][2] * bd) + v[3][2] * bc;
  const N cda = (v[2][2] * da + v[3][2] * ac) + v[0][2] * cd;
  const N dab = (v[3][2] * ab + v[0][2] * bd) + v[1][2] * da;
  auto lift = [&](int i) { return (v[i][0] * v[i][0] + v[i][1] * v[i][1]) + v[i][2] * v[i][2]; };
  return (lift(3) * abc - lift(2) * dab) + (lift(1) * cda - lift(0) * bcd);
}

constexpr Bound insphere_root_bound() {
  const Bound leaf{kU, 0};
  const Bound v[4][3] = {{leaf, leaf, leaf}, {leaf, leaf, leaf}, {leaf, leaf, leaf},
                         {leaf, leaf, leaf}};
  return insphere_tree(v);
}
constexpr double kInsphereCompensated = insphere_root_bound().b * (1 + 0x1p-20) + 0x1p-300;
static_assert(kInsphereCompensated > 242 * kU * kU && kInsphereCompensated < 243 * kU * kU);

// Largest magnitude and smallest nonzero magnitude of n doubles (inf if all are zero).
inline void magnitudes(const double* x, int n, double& largest, double& smallest) {
  largest = 0;
  smallest = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n; ++i) {
    const double a = std::fabs(x[i]);
    largest = std::max(largest, a);
    smallest = a != 0 ? std::min(smallest, a) : smallest;
  }
}

// +1 / -1 if decided, 0 if not (or if the coordinates do not fit the window).
inline int insphere_compensated(const double* const* pts) {
  // The raw coordinates, scaled into kRange5 like the other stages' (no scaling if every
  // nonzero magnitude lies in [2^-162, 2^195): then top <= 194 and low >= -162 - 52).
  double q[5][3];
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 3; ++j) q[i][j] = pts[i][j];
  double largest, smallest;
  magnitudes(&q[0][0], 15, largest, smallest);
  if (largest == 0) return 0;
  if (!(largest < 0x1p195 && smallest >= 0x1p-162)) {
    BitRange r;
    for (int i = 0; i < 5; ++i)
      for (int j = 0; j < 3; ++j) include(r, q[i][j]);
    int k = 0;
    if (!scaling_for(r, kRange5, k)) return 0;
    for (auto& p : q)
      for (double& x : p) x = std::ldexp(x, k);
  }
  // Differences and tails, fitted into the window kWindow5 (no scaling if every nonzero
  // |v|, |t| lies in [2^-150, 2^181)).
  double v[2][4][3];  // v[0] rounded differences, v[1] tails
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) two_diff(q[i][j], q[4][j], v[0][i][j], v[1][i][j]);
  magnitudes(&v[0][0][0], 24, largest, smallest);
  if (!(largest < 0x1p181 && smallest >= 0x1p-150)) {
    if (largest == 0) return 0;
    Split<5, 3> s(q);
    if (!s.fit(kWindow5)) return 0;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 3; ++j) {
        v[0][i][j] = s.v[i][j];
        v[1][i][j] = s.t[i][j];
      }
  }
  Compensated w[4][3];
  Permanent a[4][3];
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j) {
      w[i][j] = {v[0][i][j], v[1][i][j]};
      a[i][j] = {std::fabs(v[0][i][j])};
    }
  const Compensated f = insphere_tree(w);
  const double e = kInsphereCompensated * insphere_tree(a).p;
  Exp<double, 1> z;
  z.n = 0;
  if (f.x != 0) z.v[z.n++] = f.x;
  return decide(z, f.c, e);
}

// The translated stages: returns false (and leaves s alone) if some difference is
// inexact or the differences' range admits no safe scaling.
template <int P, int Dim, class Fp, class Tr>
inline bool try_translated(const double* const* pts, DoubleRange ok, int exact_span, Fp&& fp,
                           Tr&& tr, int& s) {
  Differences<P, Dim> df(pts);
  if (!df.exact) return false;
  if (df.range.empty()) {
    s = 0;
    return true;
  }
  int k = 0;
  if (!scaling_for(df.range, ok, k)) return false;
  df.scale(k);
  s = span(df.range) <= exact_span ? fp(df.v) : tr(df.v);
  return true;
}

inline Sign to_sign(int s) { return s > 0 ? Sign::positive : s < 0 ? Sign::negative : Sign::zero; }

// Evaluates raw<T>(points) exactly: in double after an exact power-of-two scaling when
// the coordinates' bit range allows it, otherwise in long double.
template <int P, int Dim, class Adaptive, class Double, class Wider>
inline Sign evaluate(const double* const* pts, DoubleRange ok, Adaptive&& adaptive,
                     Double&& in_double, Wider&& in_wide) {
  BitRange r;
  for (int i = 0; i < P; ++i)
    for (int j = 0; j < Dim; ++j) include(r, pts[i][j]);
  if (r.empty()) return Sign::zero;  // all points at the origin
  int k = 0;
  if (scaling_for(r, ok, k)) {
    double q[P][3] = {};
    for (int i = 0; i < P; ++i)
      for (int j = 0; j < Dim; ++j) q[i][j] = k == 0 ? pts[i][j] : std::ldexp(pts[i][j], k);
    const int s = adaptive(q);
    if (s != 0) return to_sign(s);
    return to_sign(in_double(q));
  }
  Wide w[P][3] = {};
  for (int i = 0; i < P; ++i)
    for (int j = 0; j < Dim; ++j) w[i][j] = static_cast<Wide>(pts[i][j]);
  return to_sign(in_wide(w));
}

// Lexicographic "p > q" on the first Dim coordinates.
template <int Dim>
inline bool lex_greater(const double* p, const double* q) {
  for (int i = 0; i < Dim; ++i) {
    if (p[i] > q[i]) return true;
    if (p[i] < q[i]) return false;
  }
  return false;
}

// Indices 0..P-1 sorted by decreasing lexicographic order, ties by index (a stable
// insertion sort: no allocation, unlike std::stable_sort).
template <int P, int Dim>
inline void rank_order(const double* const* pts, int* order) {
  for (int i = 0; i < P; ++i) {
    int j = i;
    while (j > 0 && lex_greater<Dim>(pts[i], pts[order[j - 1]])) {
      order[j] = order[j - 1];
      --j;
    }
    order[j] = i;
  }
}

}  // namespace

// ----------------------------------------------------------------------- exact paths
namespace detail {

Sign orient2d_exact(const double* a, const double* b, const double* c) {
  g_orient2d_exact.bump();
  const double* pts[3] = {a, b, c};
  int t = 0;
  if (try_translated<3, 2>(
          pts, kRange2, kExactSpan2, [](const double(*v)[3]) { return orient2d_fp(v); },
          [](const double(*v)[3]) { return orient2d_tr(v); }, t))
    return to_sign(t);
  return evaluate<3, 2>(
      pts, kRange2, [](const double(*q)[3]) { return orient2d_adaptive(q); },
      [](auto& q) { return orient2d_raw<double>(q[0], q[1], q[2]); },
      [](auto& w) { return orient2d_raw<Wide>(w[0], w[1], w[2]); });
}

Sign orient3d_exact(const double* a, const double* b, const double* c, const double* d) {
  g_orient3d_exact.bump();
  const double* pts[4] = {a, b, c, d};
  int t = 0;
  if (try_translated<4, 3>(
          pts, kRange3, kExactSpan3, [](const double(*v)[3]) { return orient3d_fp(v); },
          [](const double(*v)[3]) { return orient3d_tr(v); }, t))
    return to_sign(t);
  return evaluate<4, 3>(
      pts, kRange3, [](const double(*q)[3]) { return orient3d_adaptive(q); },
      [](auto& q) { return orient3d_raw<double>(q[0], q[1], q[2], q[3]); },
      [](auto& w) { return orient3d_raw<Wide>(w[0], w[1], w[2], w[3]); });
}

Sign incircle_exact(const double* a, const double* b, const double* c, const double* d) {
  g_incircle_exact.bump();
  const double* pts[4] = {a, b, c, d};
  int t = 0;
  if (try_translated<4, 2>(
          pts, kRange4, kExactSpan4, [](const double(*v)[3]) { return incircle_fp(v); },
          [](const double(*v)[3]) { return incircle_tr(v); }, t))
    return to_sign(t);
  return evaluate<4, 2>(
      pts, kRange4, [](const double(*q)[3]) { return incircle_adaptive(q); },
      [](auto& q) { return incircle_raw<double>(q[0], q[1], q[2], q[3]); },
      [](auto& w) { return incircle_raw<Wide>(w[0], w[1], w[2], w[3]); });
}

Sign insphere_exact(const double* a, const double* b, const double* c, const double* d,
                    const double* e) {
  g_insphere_exact.bump();
  const double* pts[5] = {a, b, c, d, e};
  int t = insphere_compensated(pts);
  if (t != 0) return to_sign(t);
  g_insphere_expansion.bump();
  if (try_translated<5, 3>(
          pts, kRange5, kExactSpan5, [](const double(*v)[3]) { return insphere_fp(v); },
          [](const double(*v)[3]) { return insphere_tr(v); }, t))
    return to_sign(t);
  // No adaptive stage: it would decide only |F| between its ~110 u^2 P and the
  // compensated stage's 242 u^2 P, and cost an exact F(v) on every exact zero.
  return evaluate<5, 3>(
      pts, kRange5, [](const double(*)[3]) { return 0; },
      [](auto& q) { return insphere_raw<double>(q[0], q[1], q[2], q[3], q[4]); },
      [](auto& w) { return insphere_raw<Wide>(w[0], w[1], w[2], w[3], w[4]); });
}

}  // namespace detail

// ----------------------------------------------------------------------- perturbation
// insphere_perturbed. Lift p to |p|^2 + delta_p with infinitesimals delta_p > 0, delta_p
// dominating delta_q whenever p >lex q. The 5x5 determinant D_eps of the rows
// (x, y, z, |p|^2 + delta_p, 1) is linear in its fourth column, so
//   D_eps = D + sum_i delta_{p_i} C_i,  C_i = (-1)^(i+4) det(rows != i; columns x, y, z, 1)
// (rows numbered i = 1..5 for a..e), and det(rows (q, 1)) over four points q in order is
// orient3d of those points. Hence
//   C_a = -orient3d(b,c,d,e), C_b = +orient3d(a,c,d,e), C_c = -orient3d(a,b,d,e),
//   C_d = +orient3d(a,b,c,e), C_e = -orient3d(a,b,c,d).
// D is exactly insphere's determinant (subtracting row e and clearing the linear terms
// of |p|^2 - |e|^2 by column operations gives Shewchuk's 4x4 form; as a function of e it
// is -orient3d(a,b,c,d) |e|^2 + affine, so it is positive inside the sphere exactly when
// orient3d(a,b,c,d) > 0, which is the header's convention). If D != 0 it decides. Else
// the dominant nonzero term decides: the C_i of the lexicographically largest point with
// C_i != 0. C_e != 0 when orient3d(a,b,c,d) != 0, so the result is then never zero.
Sign insphere_perturbed(const double* a, const double* b, const double* c, const double* d,
                        const double* e) {
  const Sign s = insphere(a, b, c, d, e);
  if (s != Sign::zero) return s;
  g_perturbed_ties.bump();
  const double* pts[5] = {a, b, c, d, e};
  int order[5];
  rank_order<5, 3>(pts, order);
  for (int i : order) {
    const double* q[4];
    int m = 0;
    for (int j = 0; j < 5; ++j)
      if (j != i) q[m++] = pts[j];
    const Sign o = orient3d(q[0], q[1], q[2], q[3]);
    if (o != Sign::zero) return (i % 2 == 0) ? -o : o;  // sign (-1)^((i+1)+4)
  }
  return Sign::zero;
}

// incircle_perturbed: the same with the 4x4 rows (x, y, |p|^2 + delta_p, 1); the cofactor
// of the lift in row i = 1..4 is (-1)^(i+3) orient2d(other three in order):
//   C_a = +orient2d(b,c,d), C_b = -orient2d(a,c,d), C_c = +orient2d(a,b,d),
//   C_d = -orient2d(a,b,c).
Sign incircle_perturbed(const double* a, const double* b, const double* c, const double* d) {
  const Sign s = incircle(a, b, c, d);
  if (s != Sign::zero) return s;
  g_perturbed_ties.bump();
  const double* pts[4] = {a, b, c, d};
  int order[4];
  rank_order<4, 2>(pts, order);
  for (int i : order) {
    const double* q[3];
    int m = 0;
    for (int j = 0; j < 4; ++j)
      if (j != i) q[m++] = pts[j];
    const Sign o = orient2d(q[0], q[1], q[2]);
    if (o != Sign::zero) return (i % 2 == 1) ? -o : o;  // sign (-1)^((i+1)+3)
  }
  return Sign::zero;
}

// ----------------------------------------------------------------------- counters
PredicateCounters predicate_counters() {
  PredicateCounters c;
  c.orient2d_exact = g_orient2d_exact.get();
  c.orient3d_exact = g_orient3d_exact.get();
  c.incircle_exact = g_incircle_exact.get();
  c.insphere_exact = g_insphere_exact.get();
  c.insphere_expansion = g_insphere_expansion.get();
  c.perturbed_ties = g_perturbed_ties.get();
  return c;
}

void reset_predicate_counters() {
  g_orient2d_exact.reset();
  g_orient3d_exact.reset();
  g_incircle_exact.reset();
  g_insphere_exact.reset();
  g_insphere_expansion.reset();
  g_perturbed_ties.reset();
}

}  // namespace sharpmesh
