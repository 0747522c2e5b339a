// SSSE3 helpers for the per-pixel passes over RGB frames (FXAA's luma, the yuv420p conversion):
// GCC does not vectorise loads of 3-byte pixels on its own. The callers compile these with
// __attribute__((target("ssse3"))) and run them only when the CPU has SSSE3
// (__builtin_cpu_supports), so the binary still runs on any x86-64; elsewhere the scalar loops.
#pragma once

#if defined(__x86_64__) || defined(__i386__)
#define REMEDI_RGB_SIMD 1
#include <immintrin.h>

namespace remedi::sim::simd {

/// 16 RGB pixels (48 bytes at p) into their R, G and B bytes.
__attribute__((target("ssse3"), always_inline)) inline void deinterleave16(const unsigned char* p,
                                                                           __m128i& r, __m128i& g,
                                                                           __m128i& b) {
  const __m128i a = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  const __m128i m = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 16));
  const __m128i c = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p + 32));
  constexpr char z = -1;  // pshufb writes 0
  r = _mm_or_si128(
      _mm_or_si128(
          _mm_shuffle_epi8(a, _mm_setr_epi8(0, 3, 6, 9, 12, 15, z, z, z, z, z, z, z, z, z, z)),
          _mm_shuffle_epi8(m, _mm_setr_epi8(z, z, z, z, z, z, 2, 5, 8, 11, 14, z, z, z, z, z))),
      _mm_shuffle_epi8(c, _mm_setr_epi8(z, z, z, z, z, z, z, z, z, z, z, 1, 4, 7, 10, 13)));
  g = _mm_or_si128(
      _mm_or_si128(
          _mm_shuffle_epi8(a, _mm_setr_epi8(1, 4, 7, 10, 13, z, z, z, z, z, z, z, z, z, z, z)),
          _mm_shuffle_epi8(m, _mm_setr_epi8(z, z, z, z, z, 0, 3, 6, 9, 12, 15, z, z, z, z, z))),
      _mm_shuffle_epi8(c, _mm_setr_epi8(z, z, z, z, z, z, z, z, z, z, z, 2, 5, 8, 11, 14)));
  b = _mm_or_si128(
      _mm_or_si128(
          _mm_shuffle_epi8(a, _mm_setr_epi8(2, 5, 8, 11, 14, z, z, z, z, z, z, z, z, z, z, z)),
          _mm_shuffle_epi8(m, _mm_setr_epi8(z, z, z, z, z, 1, 4, 7, 10, 13, z, z, z, z, z, z))),
      _mm_shuffle_epi8(c, _mm_setr_epi8(z, z, z, z, z, z, z, z, z, z, 0, 3, 6, 9, 12, 15)));
}

inline bool hasSsse3() {
  static const bool has = __builtin_cpu_supports("ssse3");
  return has;
}

}  // namespace remedi::sim::simd
#endif
