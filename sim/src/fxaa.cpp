#include "remedi/sim/fxaa.hpp"

#include "render_simd.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace remedi::sim {
namespace {

// FXAA 3.11's quality settings (its "12" preset, the default): an edge needs a local contrast
// of at least max(kEdgeMin, brightest / 8), the sub-pixel term is weighted kSubpixel.
constexpr int kEdgeMin = 8;  // 0.0312 of full scale
constexpr float kSubpixel = 0.75f;
// Where the search along an edge looks for its ends [px from the pixel]: 1-pixel steps close
// by, longer ones further out, as the preset's 1, 1.5, 2, 2, 2, 2, 4, 8.
constexpr int kSearch[] = {1, 2, 3, 4, 6, 8, 10, 12, 16, 24};

// Luma of n pixels of `channels` bytes (RGB or RGBA), Rec. 601 weights in 8 bits:
// (77 R + 150 G + 29 B) >> 8.
void lumaScalar(const unsigned char* in, std::uint8_t* luma, std::size_t n, int channels) {
  const std::size_t c = static_cast<std::size_t>(channels);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char* p = in + c * i;
    luma[i] = static_cast<std::uint8_t>((77u * p[0] + 150u * p[1] + 29u * p[2]) >> 8);
  }
}

// One row of `w` pixels into RGB: a copy, or RGBA with the alpha bytes dropped.
void rgbRowScalar(const unsigned char* in, unsigned char* out, std::size_t begin, std::size_t w,
                  int channels) {
  if (channels == 3) {
    std::memcpy(out + 3 * begin, in + 3 * begin, 3 * (w - begin));
    return;
  }
  for (std::size_t x = begin; x < w; ++x) {
    out[3 * x] = in[4 * x];
    out[3 * x + 1] = in[4 * x + 1];
    out[3 * x + 2] = in[4 * x + 2];
  }
}

#ifdef REMEDI_RGB_SIMD
// The same sums 16 pixels at a time (they stay below 2^16: 256 * 255), bit for bit.
__attribute__((target("ssse3"))) void lumaSsse3(const unsigned char* in, std::uint8_t* luma,
                                                std::size_t n) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i wr = _mm_set1_epi16(77), wg = _mm_set1_epi16(150), wb = _mm_set1_epi16(29);
  std::size_t i = 0;
  for (; i + 16 <= n; i += 16) {
    __m128i r, g, b;
    simd::deinterleave16(in + 3 * i, r, g, b);
    const auto half = [&](__m128i r16, __m128i g16, __m128i b16) {
      const __m128i sum =
          _mm_add_epi16(_mm_add_epi16(_mm_mullo_epi16(r16, wr), _mm_mullo_epi16(g16, wg)),
                        _mm_mullo_epi16(b16, wb));
      return _mm_srli_epi16(sum, 8);
    };
    const __m128i lo =
        half(_mm_unpacklo_epi8(r, zero), _mm_unpacklo_epi8(g, zero), _mm_unpacklo_epi8(b, zero));
    const __m128i hi =
        half(_mm_unpackhi_epi8(r, zero), _mm_unpackhi_epi8(g, zero), _mm_unpackhi_epi8(b, zero));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(luma + i), _mm_packus_epi16(lo, hi));
  }
  lumaScalar(in + 3 * i, luma + i, n - i, 3);
}

// RGBA: the same sums in 32-bit lanes, 4 pixels a load, 16 a store, bit for bit.
__attribute__((target("ssse3"))) void lumaRgbaSsse3(const unsigned char* in, std::uint8_t* luma,
                                                    std::size_t n) {
  const __m128i byte = _mm_set1_epi32(0xff);
  const __m128i wr = _mm_set1_epi32(77), wg = _mm_set1_epi32(150), wb = _mm_set1_epi32(29);
  const auto four = [&](const unsigned char* p) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
    const __m128i r = _mm_and_si128(v, byte);
    const __m128i g = _mm_and_si128(_mm_srli_epi32(v, 8), byte);
    const __m128i b = _mm_and_si128(_mm_srli_epi32(v, 16), byte);
    // The lanes' upper halves are 0, so 16-bit products are the 32-bit ones.
    const __m128i sum = _mm_add_epi32(_mm_add_epi32(_mm_mullo_epi16(r, wr), _mm_mullo_epi16(g, wg)),
                                      _mm_mullo_epi16(b, wb));
    return _mm_srli_epi32(sum, 8);
  };
  std::size_t i = 0;
  for (; i + 16 <= n; i += 16) {
    const unsigned char* p = in + 4 * i;
    const __m128i lo = _mm_packs_epi32(four(p), four(p + 16));
    const __m128i hi = _mm_packs_epi32(four(p + 32), four(p + 48));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(luma + i), _mm_packus_epi16(lo, hi));
  }
  lumaScalar(in + 4 * i, luma + i, n - i, 4);
}

// RGBA to RGB, 4 pixels a shuffle; each 16-byte store's last 4 bytes are overwritten by the
// next, so the loop stops where they would pass the row's end.
__attribute__((target("ssse3"))) void rgbRowFromRgbaSsse3(const unsigned char* in,
                                                          unsigned char* out, std::size_t w) {
  const __m128i drop_alpha = _mm_setr_epi8(0, 1, 2, 4, 5, 6, 8, 9, 10, 12, 13, 14, -1, -1, -1, -1);
  std::size_t x = 0;
  for (; x + 6 <= w; x += 4) {
    const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + 4 * x));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 3 * x), _mm_shuffle_epi8(v, drop_alpha));
  }
  rgbRowScalar(in, out, x, w, 4);
}
#endif

void computeLuma(const unsigned char* in, std::uint8_t* out, std::size_t n, int channels) {
#ifdef REMEDI_RGB_SIMD
  if (simd::hasSsse3()) {
    if (channels == 3) {
      lumaSsse3(in, out, n);
    } else {
      lumaRgbaSsse3(in, out, n);
    }
    return;
  }
#endif
  lumaScalar(in, out, n, channels);
}

void rgbRow(const unsigned char* in, unsigned char* out, std::size_t w, int channels) {
#ifdef REMEDI_RGB_SIMD
  if (channels == 4 && simd::hasSsse3()) {
    rgbRowFromRgbaSsse3(in, out, w);
    return;
  }
#endif
  rgbRowScalar(in, out, 0, w, channels);
}

}  // namespace

void fxaaFlip(const unsigned char* in, unsigned char* out, int width, int height,
              std::vector<std::uint8_t>& luma, int channels) {
  const int W = width, H = height, C = channels == 4 ? 4 : 3;
  const std::size_t row_bytes = static_cast<std::size_t>(W) * 3;
  const std::size_t in_row_bytes = static_cast<std::size_t>(W) * static_cast<std::size_t>(C);
  luma.resize(static_cast<std::size_t>(W) * static_cast<std::size_t>(H));
  computeLuma(in, luma.data(), luma.size(), C);
  auto L = [&](int x, int r) -> int {
    return luma[static_cast<std::size_t>(r) * static_cast<std::size_t>(W) +
                static_cast<std::size_t>(x)];
  };
  auto src = [&](int x, int r) {
    return in + (static_cast<std::size_t>(r) * static_cast<std::size_t>(W) +
                 static_cast<std::size_t>(x)) *
                    static_cast<std::size_t>(C);
  };
  std::vector<std::uint8_t> edge(static_cast<std::size_t>(W), 0);
  for (int r = 0; r < H; ++r) {
    unsigned char* dst_row = out + static_cast<std::size_t>(H - 1 - r) * row_bytes;
    rgbRow(in + static_cast<std::size_t>(r) * in_row_bytes, dst_row, static_cast<std::size_t>(W),
           C);
    if (r == 0 || r == H - 1) continue;
    // Which pixels of the row lie on an edge: a branch-free pass the compiler vectorises.
    const std::uint8_t* lr = luma.data() + static_cast<std::size_t>(r) * W;
    const std::uint8_t* ln = lr + W;
    const std::uint8_t* ls = lr - W;
    std::uint8_t* edge_row = edge.data();
    for (int x = 1; x < W - 1; ++x) {
      const std::uint8_t m = lr[x], n = ln[x], so = ls[x], e = lr[x + 1], w = lr[x - 1];
      const std::uint8_t hi = std::max(std::max(std::max(m, n), std::max(so, e)), w);
      const std::uint8_t lo = std::min(std::min(std::min(m, n), std::min(so, e)), w);
      const std::uint8_t threshold =
          std::max(static_cast<std::uint8_t>(kEdgeMin), static_cast<std::uint8_t>(hi >> 3));
      edge_row[x] = static_cast<std::uint8_t>(hi - lo) >= threshold ? 1 : 0;
    }
    for (int x = 1; x < W - 1; ++x) {
      // No edge: the copy stands. Eight flags at a time over the (mostly empty) row.
      if (x + 8 <= W - 1) {
        std::uint64_t word;
        std::memcpy(&word, edge_row + x, sizeof word);
        if (word == 0) {
          x += 7;
          continue;
        }
      }
      if (!edge_row[x]) continue;
      const int lM = L(x, r), lN = L(x, r + 1), lS = L(x, r - 1), lE = L(x + 1, r),
                lW = L(x - 1, r);
      const int lMax = std::max({lM, lN, lS, lE, lW}), lMin = std::min({lM, lN, lS, lE, lW});
      const int range = lMax - lMin;
      const int lNW = L(x - 1, r + 1), lNE = L(x + 1, r + 1), lSW = L(x - 1, r - 1),
                lSE = L(x + 1, r - 1);
      // An edge along x changes luma across rows; one along the rows changes it across columns.
      const int edge_h = std::abs(lNW + lNE - 2 * lN) + 2 * std::abs(lW + lE - 2 * lM) +
                         std::abs(lSW + lSE - 2 * lS);
      const int edge_v = std::abs(lNW + lSW - 2 * lW) + 2 * std::abs(lN + lS - 2 * lM) +
                         std::abs(lNE + lSE - 2 * lE);
      const bool along_x = edge_h >= edge_v;
      const int l_neg = along_x ? lS : lW, l_pos = along_x ? lN : lE;
      const int g_neg = l_neg - lM, g_pos = l_pos - lM;
      const bool side_neg = std::abs(g_neg) >= std::abs(g_pos);
      const int l_side = side_neg ? l_neg : l_pos;
      const float grad_scaled =
          0.25f * static_cast<float>(std::max(std::abs(g_neg), std::abs(g_pos)));
      const float local_avg = 0.5f * static_cast<float>(lM + l_side);
      // Across the edge: the pixel beside this one on the steeper side.
      const int sx = along_x ? 0 : (side_neg ? -1 : 1), sr = along_x ? (side_neg ? -1 : 1) : 0;
      // Luma on the edge's centre line, t pixels along it.
      auto edge_luma = [&](int t) {
        const int ex = along_x ? std::clamp(x + t, 0, W - 1) : x;
        const int er = along_x ? r : std::clamp(r + t, 0, H - 1);
        const int fx = std::clamp(ex + sx, 0, W - 1), fr = std::clamp(er + sr, 0, H - 1);
        return 0.5f * static_cast<float>(L(ex, er) + L(fx, fr));
      };
      float dist[2] = {0.0f, 0.0f}, end_delta[2] = {0.0f, 0.0f};
      for (int d = 0; d < 2; ++d) {
        const int dir = d == 0 ? -1 : 1;
        bool found = false;
        for (int step : kSearch) {
          const float delta = edge_luma(dir * step) - local_avg;
          dist[d] = static_cast<float>(step);
          end_delta[d] = delta;
          if (std::abs(delta) >= grad_scaled) {
            found = true;
            break;
          }
        }
        if (!found) dist[d] += 8.0f;  // the edge goes on past the search
      }
      const bool neg_closer = dist[0] < dist[1];
      const float closer = neg_closer ? dist[0] : dist[1];
      const float delta_end = neg_closer ? end_delta[0] : end_delta[1];
      const float pixel_offset = 0.5f - closer / (dist[0] + dist[1]);
      const bool centre_darker = static_cast<float>(lM) < local_avg;
      const bool right_variation = (delta_end < 0.0f) != centre_darker;
      float offset = right_variation ? std::max(pixel_offset, 0.0f) : 0.0f;
      // Sub-pixel aliasing (a lone bright or dark pixel): the 3x3 average's distance.
      const float avg = static_cast<float>(2 * (lN + lS + lE + lW) + lNW + lNE + lSW + lSE) / 12.0f;
      const float s1 = std::clamp(
          std::abs(avg - static_cast<float>(lM)) / static_cast<float>(range), 0.0f, 1.0f);
      const float s2 = (-2.0f * s1 + 3.0f) * s1 * s1;
      offset = std::max(offset, s2 * s2 * kSubpixel);
      const unsigned char* m = src(x, r);
      const unsigned char* s = src(x + sx, r + sr);
      unsigned char* o = dst_row + static_cast<std::size_t>(x) * 3;
      for (int c = 0; c < 3; ++c) {
        const float v = static_cast<float>(m[c]) + offset * static_cast<float>(s[c] - m[c]);
        o[c] = static_cast<unsigned char>(v + 0.5f);  // v is in [0, 255]
      }
    }
  }
}

}  // namespace remedi::sim
