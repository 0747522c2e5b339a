// FXAA after the readback (sim::fxaaFlip) against an oracle it does not use: the exact area
// coverage of a slanted edge, from 16 x 16 samples per pixel. It must flip the rows, keep flat
// and gently shaded pixels as they are, and bring the aliased edge closer to the coverage.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <vector>

#include "remedi/sim/fxaa.hpp"

using remedi::sim::fxaaFlip;

namespace {

constexpr int kW = 96, kH = 64;

// Bottom-up RGB rows, as OpenGL reads them: value(x, r) for every channel.
template <class F>
std::vector<unsigned char> image(F value) {
  std::vector<unsigned char> img(kW * kH * 3);
  for (int r = 0; r < kH; ++r) {
    for (int x = 0; x < kW; ++x) {
      const auto v = static_cast<unsigned char>(value(x, r));
      for (int c = 0; c < 3; ++c) img[(r * kW + x) * 3 + c] = v;
    }
  }
  return img;
}

// A white half-plane above the line y = 0.37 x + 11 on black; `samples` per axis per pixel
// (1: one sample at the pixel centre, the aliased rendering).
double whiteAbove(int x, int r, int samples) {
  int white = 0;
  for (int i = 0; i < samples; ++i) {
    for (int j = 0; j < samples; ++j) {
      const double px = x + (i + 0.5) / samples, py = r + (j + 0.5) / samples;
      white += py > 0.37 * px + 11.0 ? 1 : 0;
    }
  }
  return 255.0 * white / (samples * samples);
}

int at(const std::vector<unsigned char>& top_down, int x, int r) {  // r counted bottom-up
  return top_down[((kH - 1 - r) * kW + x) * 3];
}

}  // namespace

TEST_CASE("FXAA flips the rows and leaves flat and gently shaded pixels alone") {
  const auto in = image([](int x, int r) { return 40 + x + r; });  // 1 level per pixel
  std::vector<unsigned char> out(in.size());
  std::vector<std::uint8_t> luma;
  fxaaFlip(in.data(), out.data(), kW, kH, luma);
  for (int r = 0; r < kH; ++r) {
    for (int x = 0; x < kW; ++x) REQUIRE(at(out, x, r) == 40 + x + r);
  }
}

TEST_CASE("FXAA brings an aliased edge closer to its exact coverage, and only the edge") {
  const auto aliased = image([](int x, int r) { return whiteAbove(x, r, 1); });
  std::vector<unsigned char> out(aliased.size());
  std::vector<std::uint8_t> luma;
  fxaaFlip(aliased.data(), out.data(), kW, kH, luma);
  double error_before = 0.0, error_after = 0.0;
  int edge_pixels = 0, crossed = 0, softened = 0;
  for (int r = 2; r < kH - 2; ++r) {
    for (int x = 2; x < kW - 2; ++x) {
      const double exact = whiteAbove(x, r, 16);
      const int before = static_cast<int>(whiteAbove(x, r, 1)), after = at(out, x, r);
      const double line_distance =
          std::abs(r + 0.5 - (0.37 * (x + 0.5) + 11.0)) / std::hypot(1.0, 0.37);
      if (line_distance > 2.5) {
        REQUIRE(after == before);  // away from the edge nothing changes
        continue;
      }
      ++edge_pixels;
      error_before += std::abs(before - exact);
      error_after += std::abs(after - exact);
      if (exact > 0.0 && exact < 255.0) {  // the line crosses the pixel
        ++crossed;
        softened += (after != 0 && after != 255) ? 1 : 0;
      }
    }
  }
  INFO("mean |error| over " << edge_pixels << " edge pixels: " << error_before / edge_pixels
                            << " aliased, " << error_after / edge_pixels << " after FXAA");
  INFO(softened << " of the " << crossed << " pixels the line crosses got an intermediate value");
  CHECK(softened > crossed / 3);
  CHECK(error_after < 0.6 * error_before);
}

TEST_CASE("FXAA on RGBA rows gives the pixels it gives for the same RGB rows") {
  // The renderer reads RGBA (what the framebuffer holds); the RGB path above is the oracle.
  // 90 columns: not a multiple of the 16- and 4-pixel blocks, so the one-pixel loops run too.
  constexpr int w = 90, h = 40;
  std::vector<unsigned char> rgb(w * h * 3), rgba(w * h * 4);
  for (int r = 0; r < h; ++r) {
    for (int x = 0; x < w; ++x) {
      const int i = r * w + x;
      const unsigned char c[3] = {static_cast<unsigned char>(r > 0.37 * x + 5.0 ? 230 : 20),
                                  static_cast<unsigned char>(r > 0.8 * x - 10.0 ? 200 : 60),
                                  static_cast<unsigned char>(40 + (x * 7 + r * 3) % 50)};
      for (int k = 0; k < 3; ++k) rgb[3 * i + k] = rgba[4 * i + k] = c[k];
      rgba[4 * i + 3] = static_cast<unsigned char>(i * 37);  // alpha: ignored
    }
  }
  std::vector<unsigned char> from_rgb(rgb.size()), from_rgba(rgb.size(), 1);
  std::vector<std::uint8_t> luma;
  fxaaFlip(rgb.data(), from_rgb.data(), w, h, luma);
  fxaaFlip(rgba.data(), from_rgba.data(), w, h, luma, 4);
  int changed = 0;
  for (int r = 0; r < h; ++r) {
    for (int x = 0; x < w; ++x) {
      const int i = ((h - 1 - r) * w + x) * 3, j = (r * w + x) * 3;
      changed += from_rgb[i] != rgb[j] ? 1 : 0;
    }
  }
  CHECK(changed > 20);  // FXAA did work on the edges
  CHECK(from_rgba == from_rgb);
}
