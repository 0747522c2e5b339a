// The ultrasound image as a picture: grey map with depth marks (a tick every centimetre on the
// image's left edge, longer and numbered every 5 cm), for `remedi snapshot --ultrasound`
// and the video's picture in picture.
#pragma once

#include <string>
#include <vector>

#include "remedi/sim/ultrasound.hpp"

namespace remedi::sim {

/// The last formed image of `us` as RGB (top row first), with depth marks, `scale` times
/// its size (nearest pixel).
void ultrasoundRgb(const UltrasoundImager& us, std::vector<unsigned char>& rgb, int scale = 1);

/// Writes ultrasoundRgb() as a PNG (writePng: throws RenderError when it cannot).
void writeUltrasoundPng(const std::string& path, const UltrasoundImager& us);

/// Picture in picture: draws the last image of `us`, with depth marks and a frame, into the
/// top-right corner of `frame` (RGB, `width` x `height`, top row first), about 40 % of the
/// frame's height. Allocation-free.
void compositeUltrasound(const UltrasoundImager& us, unsigned char* frame, int width, int height);

}  // namespace remedi::sim
