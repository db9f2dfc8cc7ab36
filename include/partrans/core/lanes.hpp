#pragma once
// A block of points handled as one value per quantity: a vector register of doubles (8 with
// AVX-512, 4 with AVX, 2 otherwise) or of indices, through the GCC/Clang vector extensions.
// The gridded RK4 step (grid_field.hpp) runs its points through the arithmetic in these,
// so that each quantity of a block stays in a register instead of going through an array in
// memory between loops; the scatter (grid_scatter.hpp) runs a row of nodes through them.
// Every operation is the scalar operation lane by lane (+, -, *, /, square roots and
// comparisons are exact IEEE operations on each lane, and the build does not contract
// multiply-adds), so a lane gives the bits of the scalar code at any width.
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

/// base[at[q]] in lane q, converted to double (base may hold float). A gather instruction
/// was slower than these loads on the processor measured (docs/performance.md).
template <class T>
inline Real gather(const T* base, const Index& at) {
  return from_lanes<Real>([&](int q) { return static_cast<double>(base[at[q]]); });
}

#if defined(__AVX512F__) && defined(__AVX512VL__)
/// p[0 .. E) in the first E lanes, converted to double, the other lanes zero: one masked
/// load, which reads nothing past p[E - 1].
template <int E, class T>
inline Real load_row(const T* p) {
  constexpr auto mask = static_cast<__mmask8>((1u << E) - 1);
  if constexpr (std::is_same_v<T, double>) {
    const __m512d r = _mm512_maskz_loadu_pd(mask, p);
    return reinterpret_cast<const Real&>(r);
  } else {
    using Floats = float __attribute__((vector_size(width * sizeof(float))));
    const __m256 r = _mm256_maskz_loadu_ps(mask, p);
    return __builtin_convertvector(reinterpret_cast<const Floats&>(r), Real);
  }
}

/// The 8 x E block row[q][e] as E vectors out[e][q]: three rounds of two-vector shuffles
/// (pairs of lanes, then quadruples, then halves).
template <int E>
inline std::array<Real, E> transpose(const std::array<Real, 8>& row) {
  std::array<Real, 8> t, u;
  for (int q = 0; q < 8; q += 2) {
    t[q] = __builtin_shufflevector(row[q], row[q + 1], 0, 8, 2, 10, 4, 12, 6, 14);
    t[q + 1] = __builtin_shufflevector(row[q], row[q + 1], 1, 9, 3, 11, 5, 13, 7, 15);
  }
  for (int h = 0; h < 8; h += 4)
    for (int r = 0; r < 2; ++r) {
      u[h + r] = __builtin_shufflevector(t[h + r], t[h + r + 2], 0, 1, 8, 9, 4, 5, 12, 13);
      u[h + r + 2] = __builtin_shufflevector(t[h + r], t[h + r + 2], 2, 3, 10, 11, 6, 7, 14, 15);
    }
  // Now u[k] (k < 4) holds, for rows 0-3, element k in its low half and element k + 4 in
  // its high half; u[k + 4] the same for rows 4-7.
  std::array<Real, E> out;
  for (int e = 0; e < E; ++e) {
    const int k = e % 4;
    out[e] = e < 4 ? __builtin_shufflevector(u[k], u[k + 4], 0, 1, 2, 3, 8, 9, 10, 11)
                   : __builtin_shufflevector(u[k], u[k + 4], 4, 5, 6, 7, 12, 13, 14, 15);
  }
  return out;
}
#endif

/// E consecutive values per lane, base[at[q]] .. base[at[q] + E - 1] (converted to double),
/// as E vectors: `out[e][q] = base[at[q] + e]`. With AVX-512 and more than two values, each
/// lane's values are one load and the block is transposed in registers, fewer
/// instructions than E gathers; otherwise E gathers.
template <int E, class T>
inline std::array<Real, E> gather_rows(const T* base, const Index& at) {
  static_assert(E >= 1 && E <= 8, "gather_rows: 1 to 8 values per lane");
#if defined(__AVX512F__) && defined(__AVX512VL__)
  if constexpr (E > 2) {
    std::array<Real, 8> row;
    for (int q = 0; q < 8; ++q) row[q] = load_row<E>(base + at[q]);
    return transpose<E>(row);
  }
#endif
  std::array<Real, E> out;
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
