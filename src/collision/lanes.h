// Lane types for the batch path: one configuration per lane of a SIMD register, so that the
// predicates written once as templates (the chain's forward kinematics, the box-box SAT) run for
// 1 (double), 2 (SSE2), 4 (AVX2) or 8 (AVX-512) configurations with the same operations in the
// same order, hence the same values in every lane as the scalar code computes (bit for bit, but
// for the sign of a zero from absOf).
//
// GCC/Clang vector extensions: arithmetic and comparisons act lane by lane, a comparison gives a
// mask vector (all bits set where true), `m ? a : b` selects per lane. The helpers below give
// double and bool the same vocabulary, so a template reads the same for both. Host code only.
#pragma once

#include <cmath>
#include <cstdint>

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace manipcd::lanes {

using D2 = double __attribute__((vector_size(16)));
using D4 = double __attribute__((vector_size(32)));
using D8 = double __attribute__((vector_size(64)));

/// Mask type and width of a lane type: a comparison's result and the number of doubles.
template <typename T>
struct LaneTraits {
  using Mask = decltype(T{} < T{});
  static constexpr int kWidth = sizeof(T) / sizeof(double);
};

template <typename T>
using MaskOf = typename LaneTraits<T>::Mask;

/// x in every lane (x itself for double).
template <typename T>
[[gnu::always_inline]] inline T splat(double x) {
  if constexpr (LaneTraits<T>::kWidth == 1) {
    return x;
  } else {
    // x - 0 is x for every x (-0 included, unlike 0 + x), so this compiles to one broadcast.
    return x - T{};
  }
}

[[gnu::always_inline]] inline bool anyOf(bool m) { return m; }
[[gnu::always_inline]] inline bool allOf(bool m) { return m; }
[[gnu::always_inline]] inline double sqrtOf(double x) { return std::sqrt(x); }

/// Vector types only (a scalar mask may arrive as bool or, from `m1 & m2`, as int).
template <typename V>
concept Packed = sizeof(V) >= 16;

template <Packed M>
[[gnu::always_inline]] inline bool anyOf(M m) {
#if defined(__AVX512F__)
  if constexpr (sizeof(M) == 64) {
    const __m512i v = reinterpret_cast<__m512i>(m);
    return _mm512_test_epi64_mask(v, v) != 0;
  }
#endif
#if defined(__AVX__)
  if constexpr (sizeof(M) == 32) return _mm256_movemask_pd(reinterpret_cast<__m256d>(m)) != 0;
#endif
#if defined(__SSE2__)
  if constexpr (sizeof(M) == 16) return _mm_movemask_pd(reinterpret_cast<__m128d>(m)) != 0;
#endif
  constexpr int n = sizeof(M) / sizeof(std::int64_t);
  std::int64_t acc = 0;
  for (int i = 0; i < n; ++i) acc |= m[i];
  return acc != 0;
}
template <Packed M>
[[gnu::always_inline]] inline bool allOf(M m) {
  return !anyOf(~m);
}

/// Bit i set where lane i of the mask is.
template <Packed M>
[[gnu::always_inline]] inline unsigned bitsOf(M m) {
#if defined(__AVX512F__)
  if constexpr (sizeof(M) == 64) {
    const __m512i v = reinterpret_cast<__m512i>(m);
    return _mm512_test_epi64_mask(v, v);
  }
#endif
#if defined(__AVX__)
  if constexpr (sizeof(M) == 32)
    return static_cast<unsigned>(_mm256_movemask_pd(reinterpret_cast<__m256d>(m)));
#endif
#if defined(__SSE2__)
  if constexpr (sizeof(M) == 16)
    return static_cast<unsigned>(_mm_movemask_pd(reinterpret_cast<__m128d>(m)));
#endif
  unsigned bits = 0;
  for (int i = 0; i < static_cast<int>(sizeof(M) / sizeof(std::int64_t)); ++i)
    bits |= (m[i] != 0 ? 1u : 0u) << i;
  return bits;
}

// sqrt is correctly rounded in IEEE 754, scalar and packed alike, so every lane equals
// std::sqrt of its value. (A template, so that translation units without the ISA never see it.)
template <Packed V>
[[gnu::always_inline]] inline V sqrtOf(V x) {
#if defined(__AVX512F__)
  if constexpr (sizeof(V) == 64) return _mm512_maskz_sqrt_pd(0xFF, x);  // GCC 12 warns on the unmasked form
#endif
#if defined(__AVX__)
  if constexpr (sizeof(V) == 32) return _mm256_sqrt_pd(x);
#endif
#if defined(__SSE2__)
  if constexpr (sizeof(V) == 16) return _mm_sqrt_pd(x);
#endif
  V r;
  for (int i = 0; i < static_cast<int>(sizeof(V) / sizeof(double)); ++i) r[i] = std::sqrt(x[i]);
  return r;
}

/// Lane-wise not (for a scalar mask: logical not; `~` on bool would give -1 or -2).
[[gnu::always_inline]] inline bool notOf(bool m) { return !m; }
template <Packed M>
[[gnu::always_inline]] inline M notOf(M m) {
  return ~m;
}

/// All-false mask of the lane type T.
template <typename T>
[[gnu::always_inline]] inline MaskOf<T> noLanes() {
  return MaskOf<T>{};
}

/// `m ? a : b` lane by lane (the vector extensions' ?: selects per lane).
template <typename T>
[[gnu::always_inline]] inline T select(MaskOf<T> m, T a, T b) {
  return m ? a : b;
}

/// |x| as the scalar SAT computes it (x < 0 ? -x : x), so both give the same bits.
template <typename T>
[[gnu::always_inline]] inline T absOf(T x) {
  return select<T>(x < T{}, -x, x);
}
/// Lanes: the sign bit cleared, one instruction where the comparison and selection take two. The
/// same value as the scalar form's but for -0, which comes out +0 here: -0 and +0 compare equal,
/// and a sum or product of values equal as numbers is equal as a number, so nothing computed
/// from |x| compares differently (the same verdicts, lane and scalar).
template <Packed T>
[[gnu::always_inline]] inline T absOf(T x) {
  using I = MaskOf<T>;
  return reinterpret_cast<T>(reinterpret_cast<I>(x) & ~reinterpret_cast<I>(splat<T>(-0.0)));
}

/// Float lanes for a cull that only rejects, twice as many per register as L has doubles: two
/// link boxes' lanes side by side (the first box in the low half). `kHas` where the ISA converts
/// with directed rounding in one instruction (AVX-512's embedded rounding), so that each float
/// bound holds its double one (down(a, b) <= a, b <= up(a, b) lane by lane).
template <typename L>
struct FloatLanes {
  static constexpr bool kHas = false;
};
#if defined(__AVX512F__) && defined(__AVX512DQ__)
using F16 = float __attribute__((vector_size(64)));
template <>
struct FloatLanes<D8> {
  static constexpr bool kHas = true;
  using F = F16;
  template <int kRound>
  [[gnu::always_inline]] static F16 join(D8 a, D8 b) {
    // The masked forms: GCC 12 warns on the unmasked ones' undefined source.
    const __m256 lo = _mm512_maskz_cvt_roundpd_ps(0xFF, reinterpret_cast<__m512d>(a), kRound);
    const __m256 hi = _mm512_maskz_cvt_roundpd_ps(0xFF, reinterpret_cast<__m512d>(b), kRound);
    return reinterpret_cast<F16>(_mm512_insertf32x8(_mm512_castps256_ps512(lo), hi, 1));
  }
  [[gnu::always_inline]] static F16 down(D8 a, D8 b) {
    return join<_MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC>(a, b);
  }
  [[gnu::always_inline]] static F16 up(D8 a, D8 b) {
    return join<_MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC>(a, b);
  }
  /// Bit i where lane i of x is <= 0 (16 bits), compared straight into a mask register.
  [[gnu::always_inline]] static unsigned nonPositive(F16 x) {
    return _mm512_cmp_ps_mask(reinterpret_cast<__m512>(x), _mm512_setzero_ps(), _CMP_LE_OQ);
  }
};
#endif

}  // namespace manipcd::lanes
