// Floating-point expansion arithmetic (detail of kernels/predicates.cpp).
//
// An expansion is an unevaluated sum x_0 + x_1 + ... + x_{n-1} of floating-point numbers
// of type T, nonoverlapping and sorted by increasing magnitude, without zero components
// (the empty expansion is 0). Its sign is the sign of its last component. The algorithms
// are those of Dekker (splitting, two-product), Knuth (two-sum) and Shewchuk ("Adaptive
// Precision Floating-Point Arithmetic and Fast Robust Geometric Predicates", 1997:
// expansion sum and scale with zero elimination), written from the published
// mathematics. They are exact provided that
//  - T is binary floating point with round-to-nearest-even (IEEE double, x87 extended or
//    binary128 long double), evaluated in T's own precision, without contraction of
//    a*b+c into fused multiply-adds (the kernels build with -ffp-contract=off);
//  - no operation overflows (every magnitude stays below max/2^(digits/2+2)), and
//  - no product loses bits to underflow: for every two-product a*b the lowest set bits
//    of a and b have exponents summing to at least the exponent of T's smallest
//    subnormal (sums never lose bits: a subnormal sum is exact).
// The callers in predicates.cpp establish the last two conditions by scaling (double) or
// by working in long double, see docs/predicates.md.
//
// Output buffers are caller-provided fixed arrays; their capacities are checked at
// compile time (Exp<T, N> carries N) so no operation can write out of bounds.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace sharpmesh::detail {

template <class T>
struct ExpansionTraits {
  static_assert(std::numeric_limits<T>::radix == 2 && std::numeric_limits<T>::is_iec559,
                "expansion arithmetic needs IEEE binary floating point");
  static constexpr int kDigits = std::numeric_limits<T>::digits;
  // Dekker/Veltkamp splitter 2^ceil(p/2) + 1: splits a p-bit number into two halves of
  // at most floor(p/2) significant bits each (the low half carrying the sign trick).
  static constexpr T kSplitter =
      static_cast<T>(std::uint64_t{1} << ((kDigits + 1) / 2)) + static_cast<T>(1);
};

// x + y = a + b exactly, x = fl(a + b) (Knuth).
template <class T>
inline void two_sum(T a, T b, T& x, T& y) {
  x = a + b;
  const T bv = x - a;
  const T av = x - bv;
  const T br = b - bv;
  const T ar = a - av;
  y = ar + br;
}

// Same, requires |a| >= |b| or a == 0 (Dekker).
template <class T>
inline void fast_two_sum(T a, T b, T& x, T& y) {
  x = a + b;
  const T bv = x - a;
  y = b - bv;
}

// a = hi + lo, each with at most ceil(p/2) - 1 significant bits plus sign.
template <class T>
inline void split(T a, T& hi, T& lo) {
  const T c = ExpansionTraits<T>::kSplitter * a;
  const T abig = c - a;
  hi = c - abig;
  lo = a - hi;
}

// x + y = a * b exactly, x = fl(a * b) (Dekker), b already split.
template <class T>
inline void two_product_presplit(T a, T b, T bhi, T blo, T& x, T& y) {
  x = a * b;
  T ahi, alo;
  split(a, ahi, alo);
  const T err1 = x - ahi * bhi;
  const T err2 = err1 - alo * bhi;
  const T err3 = err2 - ahi * blo;
  y = alo * blo - err3;
}

template <class T>
inline void two_product(T a, T b, T& x, T& y) {
#if defined(FP_FAST_FMA)
  if constexpr (std::is_same_v<T, double>) {
    // The fused multiply-add computes a*b - fl(a*b) with one rounding; that value is
    // representable under the no-underflow condition above, so it is exact.
    x = a * b;
    y = std::fma(a, b, -x);
    return;
  }
#endif
  T bhi, blo;
  split(b, bhi, blo);
  two_product_presplit(a, b, bhi, blo, x, y);
}

// A fixed-capacity expansion.
template <class T, int N>
struct Exp {
  static constexpr int kCapacity = N;
  T v[N];
  int n = 0;
};

template <class T, int N>
inline int sign_of(const Exp<T, N>& e) {
  if (e.n == 0) return 0;
  return e.v[e.n - 1] > 0 ? 1 : -1;
}

// h = a * b as an expansion of at most two components.
template <class T, int N>
inline void product(T a, T b, Exp<T, N>& h) {
  static_assert(N >= 2);
  T x, y;
  two_product(a, b, x, y);
  h.n = 0;
  if (y != 0) h.v[h.n++] = y;
  if (x != 0) h.v[h.n++] = x;
}

// h = -e.
template <class T, int N, int M>
inline void negate(const Exp<T, N>& e, Exp<T, M>& h) {
  static_assert(M >= N);
  for (int i = 0; i < e.n; ++i) h.v[i] = -e.v[i];
  h.n = e.n;
}

// h = e + f (Shewchuk's FAST-EXPANSION-SUM with zero elimination): merge the components
// by increasing magnitude, then accumulate them with two-sums. Needs round-to-even; the
// output is again strongly nonoverlapping. h must not alias e or f.
template <class T>
inline int expansion_sum(const T* e, int en, const T* f, int fn, T* h) {
  if (en == 0) {
    for (int i = 0; i < fn; ++i) h[i] = f[i];
    return fn;
  }
  if (fn == 0) {
    for (int i = 0; i < en; ++i) h[i] = e[i];
    return en;
  }
  int ei = 0, fi = 0, hn = 0;
  auto next = [&]() -> T {
    if (fi >= fn || (ei < en && std::fabs(e[ei]) < std::fabs(f[fi]))) return e[ei++];
    return f[fi++];
  };
  T q = next();
  T g = next();
  T hh;
  fast_two_sum(g, q, q, hh);
  if (hh != 0) h[hn++] = hh;
  while (ei < en || fi < fn) {
    g = next();
    two_sum(q, g, q, hh);
    if (hh != 0) h[hn++] = hh;
  }
  if (q != 0) h[hn++] = q;
  return hn;
}

// h = e + b (Shewchuk's GROW-EXPANSION with zero elimination): nonoverlapping output for
// nonoverlapping e, with any rounding to nearest. h must not alias e.
template <class T, int N, int K>
inline void grow(const Exp<T, N>& e, T b, Exp<T, K>& h) {
  static_assert(K >= N + 1, "expansion buffer too small");
  T q = b, hh;
  h.n = 0;
  for (int i = 0; i < e.n; ++i) {
    two_sum(q, e.v[i], q, hh);
    if (hh != 0) h.v[h.n++] = hh;
  }
  if (q != 0) h.v[h.n++] = q;
}

template <class T, int N, int M, int K>
inline void sum(const Exp<T, N>& e, const Exp<T, M>& f, Exp<T, K>& h) {
  static_assert(K >= N + M, "expansion buffer too small");
  h.n = expansion_sum(e.v, e.n, f.v, f.n, h.v);
}

// h = e * b (Shewchuk's SCALE-EXPANSION with zero elimination). h must not alias e.
template <class T>
inline int scale_expansion(const T* e, int en, T b, T* h) {
  if (en == 0 || b == 0) return 0;
  T bhi, blo;
  split(b, bhi, blo);
  int hn = 0;
  T q, hh;
  two_product_presplit(e[0], b, bhi, blo, q, hh);
  if (hh != 0) h[hn++] = hh;
  for (int i = 1; i < en; ++i) {
    T p1, p0, s;
    two_product_presplit(e[i], b, bhi, blo, p1, p0);
    two_sum(q, p0, s, hh);
    if (hh != 0) h[hn++] = hh;
    fast_two_sum(p1, s, q, hh);
    if (hh != 0) h[hn++] = hh;
  }
  if (q != 0) h[hn++] = q;
  return hn;
}

template <class T, int N, int K>
inline void scale(const Exp<T, N>& e, T b, Exp<T, K>& h) {
  static_assert(K >= 2 * N, "expansion buffer too small");
  h.n = scale_expansion(e.v, e.n, b, h.v);
}

// e = e in place with (usually far) fewer components (Shewchuk's COMPRESS, 1997, Sec.
// 2.8): a pass from the largest component down accumulates with fast two-sums and keeps
// a partial sum whenever the accumulation leaves a nonzero roundoff; a pass back up
// renormalises those partial sums, keeping the nonzero roundoffs. The value is
// unchanged (every step is an exact two-sum), the result is sorted by increasing
// magnitude, has no zero components and is nonadjacent under round-to-even (hence
// strongly nonoverlapping: a valid input of every operation here), and its largest
// component approximates the value within one ulp of itself. Returns the new length.
template <class T>
inline int compress_expansion(T* e, int n) {
  if (n <= 1) return n;
  int bottom = n - 1;
  T q = e[n - 1];
  for (int i = n - 2; i >= 0; --i) {
    T s, r;
    fast_two_sum(q, e[i], s, r);
    if (r != 0) {
      e[bottom--] = s;  // bottom > i: e[i] and below are still unread
      q = r;
    } else {
      q = s;
    }
  }
  int top = 0;
  for (int i = bottom + 1; i < n; ++i) {
    T s, r;
    fast_two_sum(e[i], q, s, r);
    q = s;
    if (r != 0) e[top++] = r;  // top < i: e[top] was read already
  }
  if (q != 0) e[top++] = q;
  return top;
}

template <class T, int N>
inline void compress(Exp<T, N>& e) {
  e.n = compress_expansion(e.v, e.n);
}

// h = e * f: the sum of e scaled by each component of f.
template <class T, int N, int M, int K>
inline void multiply(const Exp<T, N>& e, const Exp<T, M>& f, Exp<T, K>& h) {
  static_assert(K >= 2 * N * M, "expansion buffer too small");
  Exp<T, 2 * N> part;
  Exp<T, K> tmp;
  Exp<T, K>* acc = &h;
  Exp<T, K>* other = &tmp;
  acc->n = 0;
  for (int j = 0; j < f.n; ++j) {
    scale(e, f.v[j], part);
    other->n = expansion_sum(acc->v, acc->n, part.v, part.n, other->v);
    Exp<T, K>* t = acc;
    acc = other;
    other = t;
  }
  if (acc != &h) {
    for (int i = 0; i < acc->n; ++i) h.v[i] = acc->v[i];
    h.n = acc->n;
  }
}

}  // namespace sharpmesh::detail
