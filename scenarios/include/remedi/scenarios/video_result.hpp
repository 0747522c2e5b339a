// The outcome of a run's video (video_recorder.hpp), as summary.json reports it. Plain data,
// no MuJoCo.
#pragma once

#include <string>

namespace remedi::scenarios {

/// The MP4 of a run, as it ended.
struct VideoResult {
  std::string path;
  int frames = 0;         ///< frames ffmpeg accepted
  bool complete = false;  ///< every frame taken and ffmpeg exited with 0: a finished MP4
  std::string error;      ///< why not, when not complete (ffmpeg's last words included)
};

}  // namespace remedi::scenarios
