#pragma once
// A block of points handled as one value per quantity: a vector register of doubles (8 with
// AVX-512, 4 with AVX, 2 otherwise) or of indices, through the GCC/Clang vector extensions.
// The gridded RK4 step (grid_lanes.hpp) runs its points through the arithmetic in these,
// so that each quantity of a block stays in a register instead of going through an array in
// memory between loops; the scatter (grid_scatter.hpp) runs a row of nodes through them.
// Every operation is the scalar operation lane by lane (+, -, *, /, square roots, fused
// multiply-adds and comparisons are correctly rounded IEEE operations on each lane; the build
// does not contract multiply-adds of its own, so only the explicit lanes::fma and std::fma
// fuse), so a lane gives the bits of the scalar code at any width.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>
#include <utility>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace partrans::lanes {

/// Points per block: one vector register of doubles on the target (AVX-512, AVX, or SSE2).
#if defined(__AVX512F__)
inline constexpr int width = 8;
#elif defined(__AVX__)
inline constexpr int width = 4;
#else
inline constexpr int width = 2;
#endif
using Real = double __attribute__((vector_size(width * sizeof(double))));
/// Also the type of a comparison of two Real: -1 in a lane where it holds, 0 elsewhere.
using Index = std::int64_t __attribute__((vector_size(width * sizeof(std::int64_t))));
/// Unsigned 64-bit words, for hashing lane by lane (shifts are logical, products wrap).
using Bits = std::uint64_t __attribute__((vector_size(width * sizeof(std::uint64_t))));

/// f(0), ..., f(width - 1) as the lanes of one initialiser, which compilers build with a
/// broadcast or a tree of loads and inserts (a loop assigning the lanes one by one becomes a
/// chain of masked moves).
template <class Vector, class F>
inline Vector from_lanes(F&& f) {
  return [&]<std::size_t... Q>(std::index_sequence<Q...>) {
    return Vector{f(static_cast<int>(Q))...};
  }(std::make_index_sequence<width>{});
}

/// Every lane set to v (an arithmetic broadcast, 0.0 + v, would turn -0.0 into +0.0).
inline Real splat(double v) {
  return from_lanes<Real>([v](int) { return v; });
}
inline Index splat_index(std::int64_t v) {
  return from_lanes<Index>([v](int) { return v; });
}

/// p[0 .. m) into the first m lanes (1 <= m <= width); the other lanes repeat p[0], a point
/// that is computed and never stored.
inline Real load(const double* p, std::ptrdiff_t m) {
  Real r{};
  if (m == width) {
    std::memcpy(&r, p, sizeof r);
  } else {
    for (int q = 0; q < width; ++q) r[q] = p[q < m ? q : 0];
  }
  return r;
}

/// p[0 .. m) into the first m lanes (1 <= m <= width), the other lanes zero; reads nothing
/// past p[m - 1] (one masked load with AVX-512).
inline Real load_or_zero(const double* p, std::ptrdiff_t m) {
  Real r{};
  if (m == width) {
    std::memcpy(&r, p, sizeof r);
  } else {
#if defined(__AVX512F__)
    const __m512d v = _mm512_maskz_loadu_pd(static_cast<__mmask8>((1u << m) - 1), p);
    std::memcpy(&r, &v, sizeof r);
#else
    for (std::ptrdiff_t q = 0; q < m; ++q) r[q] = p[q];
#endif
  }
  return r;
}

/// The first m lanes into p[0 .. m) (one masked store with AVX-512).
inline void store(double* p, const Real& v, std::ptrdiff_t m) {
  if (m == width) {
    std::memcpy(p, &v, sizeof v);
  } else {
#if defined(__AVX512F__)
    __m512d x;
    std::memcpy(&x, &v, sizeof v);
    _mm512_mask_storeu_pd(p, static_cast<__mmask8>((1u << m) - 1), x);
#else
    for (std::ptrdiff_t q = 0; q < m; ++q) p[q] = v[q];
#endif
  }
}

/// The square root of each lane, correctly rounded as std::sqrt is.
inline Real sqrt(const Real& x) {
  Real r;
#if defined(__AVX512F__)
  __m512d v;
  std::memcpy(&v, &x, sizeof x);
  v = _mm512_maskz_sqrt_pd(static_cast<__mmask8>(0xff), v);  // _mm512_sqrt_pd warns in GCC 12
  std::memcpy(&r, &v, sizeof r);
#elif defined(__AVX__)
  __m256d v;
  std::memcpy(&v, &x, sizeof x);
  v = _mm256_sqrt_pd(v);
  std::memcpy(&r, &v, sizeof r);
#elif defined(__SSE2__)
  __m128d v;
  std::memcpy(&v, &x, sizeof x);
  v = _mm_sqrt_pd(v);
  std::memcpy(&r, &v, sizeof r);
#else
  for (int q = 0; q < width; ++q) r[q] = std::sqrt(x[q]);
#endif
  return r;
}

/// a * b + c rounded once in each lane, as std::fma: one instruction where the target has
/// fused multiply-adds, std::fma lane by lane (correctly rounded in software) where not.
inline Real fma(const Real& a, const Real& b, const Real& c) {
  Real r;
#if defined(__AVX512F__)
  __m512d va, vb, vc;
  std::memcpy(&va, &a, sizeof a), std::memcpy(&vb, &b, sizeof b), std::memcpy(&vc, &c, sizeof c);
  const __m512d v = _mm512_fmadd_pd(va, vb, vc);
  std::memcpy(&r, &v, sizeof r);
#elif defined(__AVX__) && defined(__FMA__)
  __m256d va, vb, vc;
  std::memcpy(&va, &a, sizeof a), std::memcpy(&vb, &b, sizeof b), std::memcpy(&vc, &c, sizeof c);
  const __m256d v = _mm256_fmadd_pd(va, vb, vc);
  std::memcpy(&r, &v, sizeof r);
#elif defined(__SSE2__) && defined(__FMA__)
  __m128d va, vb, vc;
  std::memcpy(&va, &a, sizeof a), std::memcpy(&vb, &b, sizeof b), std::memcpy(&vc, &c, sizeof c);
  const __m128d v = _mm_fmadd_pd(va, vb, vc);
  std::memcpy(&r, &v, sizeof r);
#else
  for (int q = 0; q < width; ++q) r[q] = std::fma(a[q], b[q], c[q]);
#endif
  return r;
}
inline Real fma(double a, const Real& b, const Real& c) { return fma(splat(a), b, c); }

/// base[at[q]] in lane q, converted to double (base may hold float). A gather instruction
/// was slower than these loads on the processor measured (docs/dev/performance-history.md).
template <class T>
inline Real gather(const T* base, const Index& at) {
  return from_lanes<Real>([&](int q) { return static_cast<double>(base[at[q]]); });
}

#if defined(__AVX512F__) && defined(__AVX512DQ__)
using Floats8 = float __attribute__((vector_size(8 * sizeof(float))));

/// Eight floats widened to doubles by one conversion instruction (a vector conversion is
/// split into halves when the compiler prefers 256-bit vectors).
inline Real widen(const Floats8& eight) {
  __m256 v;
  std::memcpy(&v, &eight, sizeof v);
  const __m512d d = _mm512_maskz_cvtps_pd(0xFF, v);  // _mm512_cvtps_pd warns in GCC 12
  Real wide;
  std::memcpy(&wide, &d, sizeof wide);
  return wide;
}

/// Values 2 p and 2 p + 1 of every lane's row, base[at[q] + 2 p] and base[at[q] + 2 p + 1]
/// (converted to double), as two vectors: the pairs are loaded into the lanes of a register
/// as they are (64 or 128 bits a lane, a broadcast load merged under a mask) and one
/// permute per vector takes the even and the odd values out. Each load reads exactly the
/// pair. A masked load of a lane's whole row followed by a transpose in registers (22
/// shuffles per row of 6 values, against 6 permutes here) stalled on the processor measured
/// when the row was not in the first-level cache (docs/dev/performance-history.md, bench_rows.cpp).
template <class T>
inline std::array<Real, 2> gather_pair(const T* base, const Index& at) {
  std::array<Real, 2> out;
  if constexpr (std::is_same_v<T, double>) {
    const auto pair = [&](int q) { return _mm_loadu_pd(base + at[q]); };
    // Lanes 0-3 in `low`, 4-7 in `high`, each pair in 128 bits: a0 b0 a1 b1 a2 b2 a3 b3.
    const auto four = [&](int q0) {
      __m512d r = _mm512_zextpd128_pd512(pair(q0));
      r = _mm512_mask_broadcast_f64x2(r, 0x0C, pair(q0 + 1));
      r = _mm512_mask_broadcast_f64x2(r, 0x30, pair(q0 + 2));
      return _mm512_mask_broadcast_f64x2(r, 0xC0, pair(q0 + 3));
    };
    const __m512d low = four(0), high = four(4);
    const __m512d even = _mm512_permutex2var_pd(low, _mm512_setr_epi64(0, 2, 4, 6, 8, 10, 12, 14), high);
    const __m512d odd = _mm512_permutex2var_pd(low, _mm512_setr_epi64(1, 3, 5, 7, 9, 11, 13, 15), high);
    std::memcpy(&out[0], &even, sizeof even);
    std::memcpy(&out[1], &odd, sizeof odd);
  } else {
    static_assert(std::is_same_v<T, float>, "gather_pair: double or float values");
    // Each lane's two floats are 64 bits: eight of them fill one register, a0 b0 ... a7 b7.
    const auto pair = [&](int q) { return _mm_loadl_epi64(reinterpret_cast<const __m128i*>(base + at[q])); };
    __m512i r = _mm512_zextsi128_si512(pair(0));
    for (int q = 1; q < 8; ++q) r = _mm512_mask_broadcastq_epi64(r, static_cast<__mmask8>(1u << q), pair(q));
    using Floats = float __attribute__((vector_size(16 * sizeof(float))));
    Floats f;
    std::memcpy(&f, &r, sizeof f);
    out[0] = widen(__builtin_shufflevector(f, f, 0, 2, 4, 6, 8, 10, 12, 14));
    out[1] = widen(__builtin_shufflevector(f, f, 1, 3, 5, 7, 9, 11, 13, 15));
  }
  return out;
}

/// Values 0 to 3 of every lane's row of doubles, base[at[q]] .. base[at[q] + 3], as four
/// vectors: each lane's four values are one 256-bit load, lanes q and q + 4 side by side in
/// a register, and two rounds of
/// shuffles (in-lane unpacks, then two-source permutes) transpose the 8 x 4 block. Half the
/// loads of two gather_pair calls. (GCC 12's unmasked forms of these intrinsics warn of an
/// undefined operand, so the shuffles are written as vector shuffles.)
inline std::array<Real, 4> gather_quad(const double* base, const Index& at) {
  using Four = double __attribute__((vector_size(4 * sizeof(double))));
  const auto quad = [&](int q) {
    Four v;
    std::memcpy(&v, base + at[q], sizeof v);
    return v;
  };
  const auto two = [&](int k) {  // lane k in the low half, lane k + 4 in the high half
    return __builtin_shufflevector(quad(k), quad(k + 4), 0, 1, 2, 3, 4, 5, 6, 7);
  };
  const Real a0 = two(0), a1 = two(1), a2 = two(2), a3 = two(3);
  // Per 128 bits, (register k's value e, register k + 1's value e): e = 0, 2 in lo, 1, 3 in hi.
  const Real lo01 = __builtin_shufflevector(a0, a1, 0, 8, 2, 10, 4, 12, 6, 14);
  const Real hi01 = __builtin_shufflevector(a0, a1, 1, 9, 3, 11, 5, 13, 7, 15);
  const Real lo23 = __builtin_shufflevector(a2, a3, 0, 8, 2, 10, 4, 12, 6, 14);
  const Real hi23 = __builtin_shufflevector(a2, a3, 1, 9, 3, 11, 5, 13, 7, 15);
  return {__builtin_shufflevector(lo01, lo23, 0, 1, 8, 9, 4, 5, 12, 13),
          __builtin_shufflevector(hi01, hi23, 0, 1, 8, 9, 4, 5, 12, 13),
          __builtin_shufflevector(lo01, lo23, 2, 3, 10, 11, 6, 7, 14, 15),
          __builtin_shufflevector(hi01, hi23, 2, 3, 10, 11, 6, 7, 14, 15)};
}

/// The same for a row of floats: each lane's four values are one 128-bit load, four lanes
/// to a register; one two-source permute takes values 0 and 1 of all eight lanes (and
/// another 2 and 3), each half widened to double by one conversion.
inline std::array<Real, 4> gather_quad(const float* base, const Index& at) {
  using Four = float __attribute__((vector_size(4 * sizeof(float))));
  using Eight = Floats8;
  using Sixteen = float __attribute__((vector_size(16 * sizeof(float))));
  const auto quad = [&](int q) {
    Four v;
    std::memcpy(&v, base + at[q], sizeof v);
    return v;
  };
  const auto lanes4 = [&](int q0) {  // lanes q0 .. q0 + 3, four floats each
    const Eight lo = __builtin_shufflevector(quad(q0), quad(q0 + 1), 0, 1, 2, 3, 4, 5, 6, 7);
    const Eight hi = __builtin_shufflevector(quad(q0 + 2), quad(q0 + 3), 0, 1, 2, 3, 4, 5, 6, 7);
    return __builtin_shufflevector(lo, hi, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  };
  const Sixteen z0 = lanes4(0), z1 = lanes4(4);
  const Sixteen v01 = __builtin_shufflevector(z0, z1, 0, 4, 8, 12, 16, 20, 24, 28, 1, 5, 9, 13, 17, 21, 25, 29);
  const Sixteen v23 = __builtin_shufflevector(z0, z1, 2, 6, 10, 14, 18, 22, 26, 30, 3, 7, 11, 15, 19, 23, 27, 31);
  return {widen(__builtin_shufflevector(v01, v01, 0, 1, 2, 3, 4, 5, 6, 7)),
          widen(__builtin_shufflevector(v01, v01, 8, 9, 10, 11, 12, 13, 14, 15)),
          widen(__builtin_shufflevector(v23, v23, 0, 1, 2, 3, 4, 5, 6, 7)),
          widen(__builtin_shufflevector(v23, v23, 8, 9, 10, 11, 12, 13, 14, 15))};
}
#endif

/// E consecutive values per lane, base[at[q]] .. base[at[q] + E - 1] (converted to double),
/// as E vectors: `out[e][q] = base[at[q] + e]`. With AVX-512 (F and DQ) and an even E, four
/// values at a time (gather_quad) and a last pair (gather_pair); otherwise E gathers.
template <int E, class T>
inline std::array<Real, E> gather_rows(const T* base, const Index& at) {
  static_assert(E >= 1 && E <= 8, "gather_rows: 1 to 8 values per lane");
  std::array<Real, E> out;
#if defined(__AVX512F__) && defined(__AVX512DQ__)
  if constexpr (E % 2 == 0) {
    // Fours, then a pair for the rest.
    for (int p = 0; p + 4 <= E; p += 4) {
      const auto four = gather_quad(base + p, at);
      for (int e = 0; e < 4; ++e) out[p + e] = four[e];
    }
    if constexpr (E % 4 == 2) {
      const auto two = gather_pair(base + E - 2, at);
      out[E - 2] = two[0], out[E - 1] = two[1];
    }
    return out;
  }
#endif
  for (int e = 0; e < E; ++e) out[e] = gather(base + e, at);
  return out;
}

/// True when every lane of a comparison holds.
inline bool all(const Index& mask) {
  std::int64_t a = -1;
  for (int q = 0; q < width; ++q) a &= mask[q];
  return a != 0;
}

/// Lane by lane, positive values truncated to an index, anything else (zero, negative, NaN)
/// to 0: `!(x > 0) ? 0 : std::size_t(x)` for x below 2^63.
inline Index truncate_positive(const Real& x) {
  const Real positive = x > 0 ? x : Real{};
  return __builtin_convertvector(positive, Index);
}

}  // namespace partrans::lanes
