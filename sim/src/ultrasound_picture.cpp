#include "remedi/sim/ultrasound_picture.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "remedi/sim/renderer.hpp"

namespace remedi::sim {
namespace {

// 3x5 digits, one row per 3 bits (MSB left).
constexpr std::array<std::array<unsigned char, 5>, 10> kDigits = {{
    {7, 5, 5, 5, 7},
    {2, 6, 2, 2, 7},
    {7, 1, 7, 4, 7},
    {7, 1, 7, 1, 7},
    {5, 5, 7, 1, 1},
    {7, 4, 7, 1, 7},
    {7, 4, 7, 5, 7},
    {7, 1, 1, 1, 1},
    {7, 5, 7, 5, 7},
    {7, 5, 7, 1, 7},
}};
constexpr unsigned char kMark[3] = {255, 220, 60};

// Draws `us`'s image scaled by s (nearest) at (x0, y0) of an RGB buffer of width w, height h.
void draw(const UltrasoundImager& us, unsigned char* rgb, int w, int h, int x0, int y0, double s) {
  const int iw = static_cast<int>(us.width() * s), ih = static_cast<int>(us.height() * s);
  const auto img = us.image();
  for (int y = 0; y < ih && y0 + y < h; ++y) {
    const int sy = std::min(static_cast<int>(y / s), us.height() - 1);
    for (int x = 0; x < iw && x0 + x < w; ++x) {
      const int sx = std::min(static_cast<int>(x / s), us.width() - 1);
      const unsigned char g = img[static_cast<std::size_t>(sy * us.width() + sx)];
      unsigned char* p = rgb + 3 * (static_cast<std::size_t>(y0 + y) * static_cast<std::size_t>(w) +
                                    static_cast<std::size_t>(x0 + x));
      p[0] = p[1] = p[2] = g;
    }
  }
  auto put = [&](int x, int y) {
    if (x < 0 || y < 0 || x >= w || y >= h || x >= x0 + iw || y >= y0 + ih) return;
    unsigned char* p = rgb + 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
                                  static_cast<std::size_t>(x));
    p[0] = kMark[0], p[1] = kMark[1], p[2] = kMark[2];
  };
  const int px = std::max(1, static_cast<int>(std::lround(s)));
  const double depth = us.probe().depth;
  for (int cm = 1; cm * 0.01 <= depth + 1e-9; ++cm) {
    const double row = (cm * 0.01 - us.rowDepth(0)) / us.pixelSize();
    const int y = y0 + static_cast<int>(std::lround(row * s));
    const int len = (cm % 5 == 0 ? 8 : 4) * px;
    for (int t = 0; t < px; ++t)
      for (int x = 0; x < len; ++x) put(x0 + x, y + t);
    if (cm % 5 != 0) continue;
    // the number of centimetres right of the long tick, its middle on the tick
    int cx = x0 + len + 2 * px;
    const int digits[2] = {cm / 10, cm % 10};
    for (int k = cm >= 10 ? 0 : 1; k < 2; ++k) {
      for (int r = 0; r < 5; ++r)
        for (int c = 0; c < 3; ++c)
          if (kDigits[static_cast<std::size_t>(digits[k])][static_cast<std::size_t>(r)] & (4 >> c))
            for (int a = 0; a < px; ++a)
              for (int b = 0; b < px; ++b) put(cx + c * px + b, y - 2 * px + r * px + a);
      cx += 4 * px;
    }
  }
}

}  // namespace

void ultrasoundRgb(const UltrasoundImager& us, std::vector<unsigned char>& rgb, int scale) {
  const int w = us.width() * scale, h = us.height() * scale;
  rgb.assign(static_cast<std::size_t>(w * h * 3), 0);
  draw(us, rgb.data(), w, h, 0, 0, scale);
}

void writeUltrasoundPng(const std::string& path, const UltrasoundImager& us) {
  std::vector<unsigned char> rgb;
  ultrasoundRgb(us, rgb, 2);
  writePng(path, rgb, us.width() * 2, us.height() * 2);
}

void compositeUltrasound(const UltrasoundImager& us, unsigned char* frame, int width, int height) {
  const double s = 0.4 * height / us.height();
  const int iw = static_cast<int>(us.width() * s), ih = static_cast<int>(us.height() * s);
  const int margin = height / 40;
  const int x0 = width - iw - margin, y0 = margin;
  if (x0 < 1 || y0 + ih + 1 > height) return;
  // a thin grey frame, then the picture
  for (int y = y0 - 1; y <= y0 + ih; ++y) {
    for (int x = x0 - 1; x <= x0 + iw; ++x) {
      unsigned char* p =
          frame + 3 * (static_cast<std::size_t>(y) * static_cast<std::size_t>(width) +
                       static_cast<std::size_t>(x));
      p[0] = p[1] = p[2] = 90;
    }
  }
  draw(us, frame, width, height, x0, y0, s);
}

}  // namespace remedi::sim
