// Exact fallbacks of the predicates, the symbolic perturbations and the counters.
//
// The exact fallbacks evaluate each determinant from the raw coordinates (no rounded
// translation) with expansion arithmetic (kernels/expansion.hpp): all xy 2x2 minors
// a_x b_y - a_y b_x, then orient2d of the xy projections as sums of minors, orient3d as
// z-weighted sums of those, and incircle / insphere by expanding along the |p|^2 column.
// Expansion arithmetic is exact only without overflow and without bits lost to
// underflow in products, so each call first measures the bit range of its coordinates:
// if a uniform scaling by a power of two (exact, and sign-preserving since the
// determinants are homogeneous) brings every coordinate into the range where a
// degree-d product can neither overflow nor underflow, the determinant is evaluated in
// double; otherwise (coordinates spanning more than roughly 2^400..2^1000 binary orders,
// depending on d) it is evaluated in long double, whose 15-bit exponent holds every
// degree-5 product of doubles exactly. See docs/predicates.md.
#include "kernels/predicates.hpp"

#include <algorithm>
#include <atomic>
#include <bit>
#include <climits>
#include <cstdint>
#include <cstring>
#include <limits>

#include "kernels/expansion.hpp"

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
    g_perturbed_ties;

// ----------------------------------------------------------------------- bit ranges
// top: exponent of the highest set bit; low: exponent of the lowest set bit, over all
// nonzero coordinates (x = m 2^low with m odd).
struct BitRange {
  int top = INT_MIN;
  int low = INT_MAX;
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
        for (int k = j + 1; k < P; ++k) orient2_from_minors(m[i][j], m[j][k], m[i][k], o[i][j][k]);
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
    const T s = (skip % 2 == 0) ? T(-1) : T(1);  // (-1)^((skip+1)+4)
    lift_times<T, 96, 3>(o3, p[skip], s, term);
    // acc holds at most skip * 1152 components, so the sum fits in kMax.
    next->n = detail::expansion_sum(acc->v, acc->n, term.v, term.n, next->v);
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

inline int orient2d_tr(const double (*v)[3]) {
  Exp<double, 4> m;
  minor2(v[0], v[1], m);
  return detail::sign_of(m);
}

inline int orient3d_tr(const double (*v)[3]) {
  Exp<double, 4> m[4][4];
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) minor2(v[i], v[j], m[i][j]);
  Exp<double, 24> d;
  det3_exp(m, v, 0, 1, 2, d);
  return detail::sign_of(d);
}

// det rows (v_i.x, v_i.y, L_i), i = 0..2, along the lift column:
//   + L_0 m(1,2) - L_1 m(0,2) + L_2 m(0,1)  (at most 96 components).
inline int incircle_tr(const double (*v)[3]) {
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
  Exp<double, 96> det;
  detail::sum(s, t2, det);
  return detail::sign_of(det);
}

// det rows (v_i, L_i), i = 0..3, along the lift column:
//   - L_0 det3(1,2,3) + L_1 det3(0,2,3) - L_2 det3(0,1,3) + L_3 det3(0,1,2)
// (each term at most 288 components, the sum at most 1152).
inline int insphere_tr(const double (*v)[3]) {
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
    Exp<double, 6> l;
    lift_exp<3>(v[skip], l);
    if (skip % 2 == 0) {  // sign (-1)^((skip+1)+4)
      detail::negate(d, nd);
      detail::multiply(nd, l, t[skip]);
    } else {
      detail::multiply(d, l, t[skip]);
    }
  }
  Exp<double, 576> s01, s23;
  detail::sum(t[0], t[1], s01);
  detail::sum(t[2], t[3], s23);
  Exp<double, 1152> det;
  detail::sum(s01, s23, det);
  return detail::sign_of(det);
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
template <int P, int Dim, class Double, class Wider>
inline Sign evaluate(const double* const* pts, DoubleRange ok, Double&& in_double,
                     Wider&& in_wide) {
  BitRange r;
  for (int i = 0; i < P; ++i)
    for (int j = 0; j < Dim; ++j) include(r, pts[i][j]);
  if (r.empty()) return Sign::zero;  // all points at the origin
  int k = 0;
  if (scaling_for(r, ok, k)) {
    double q[P][3] = {};
    for (int i = 0; i < P; ++i)
      for (int j = 0; j < Dim; ++j) q[i][j] = k == 0 ? pts[i][j] : std::ldexp(pts[i][j], k);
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
      pts, kRange2, [](auto& q) { return orient2d_raw<double>(q[0], q[1], q[2]); },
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
      pts, kRange3, [](auto& q) { return orient3d_raw<double>(q[0], q[1], q[2], q[3]); },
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
      pts, kRange4, [](auto& q) { return incircle_raw<double>(q[0], q[1], q[2], q[3]); },
      [](auto& w) { return incircle_raw<Wide>(w[0], w[1], w[2], w[3]); });
}

Sign insphere_exact(const double* a, const double* b, const double* c, const double* d,
                    const double* e) {
  g_insphere_exact.bump();
  const double* pts[5] = {a, b, c, d, e};
  int t = 0;
  if (try_translated<5, 3>(
          pts, kRange5, kExactSpan5, [](const double(*v)[3]) { return insphere_fp(v); },
          [](const double(*v)[3]) { return insphere_tr(v); }, t))
    return to_sign(t);
  return evaluate<5, 3>(
      pts, kRange5,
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
  c.perturbed_ties = g_perturbed_ties.get();
  return c;
}

void reset_predicate_counters() {
  g_orient2d_exact.reset();
  g_orient3d_exact.reset();
  g_incircle_exact.reset();
  g_insphere_exact.reset();
  g_perturbed_ties.reset();
}

}  // namespace sharpmesh
