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
