// Anti-aliasing after the fact, on the CPU: FXAA (T. Lottes, NVIDIA 2009, "FXAA 3.11", its
// quality variant), for frames that llvmpipe renders without multisampling. 4x MSAA costs a
// software rasteriser about 1.5 times the whole frame; this pass a few milliseconds at 720p.
// Per pixel: where the luma contrast with its four neighbours is below a threshold the pixel
// is kept; on an edge, the edge's direction (horizontal or vertical) and its end points along
// it give how far the pixel lies from the edge's centre line, and the pixel is blended with its
// neighbour across the edge by that fraction (plus a sub-pixel term for lone pixels).
#pragma once

#include <cstdint>
#include <vector>

namespace remedi::sim {

/// Anti-aliases the RGB image `in` (width * height * 3 bytes, rows bottom-up as OpenGL reads
/// them) into `out` (same size, rows top-down: flipped). Border pixels are copied. `luma` is
/// scratch (resized to width * height). With `channels` 4, `in` is RGBA (width * height * 4
/// bytes, the alpha ignored) and `out` still RGB: the same pixels as from the RGB image.
void fxaaFlip(const unsigned char* in, unsigned char* out, int width, int height,
              std::vector<std::uint8_t>& luma, int channels = 3);

}  // namespace remedi::sim
