// Records a run as an H.264 MP4 while it runs: a frame whenever simulated time passes the
// next 1/fps instant, rendered offscreen from the chosen camera with the overlay (time,
// state, contact force, pedal, coupling, orientation method, fault). Rendering only reads
// mjData, so the log is the same with or without video.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "remedi/scenarios/video_result.hpp"
#include "remedi/sim/overlay.hpp"
#include "remedi/sim/plant.hpp"
#include "remedi/sim/renderer.hpp"
#include "remedi/sim/video_writer.hpp"

namespace remedi::scenarios {

struct VideoRecordOptions {
  std::string path;                 ///< the MP4 to write
  std::string camera = "overview";  ///< a scene camera or sim::Renderer::kProbeTrackCamera
  int width = 1280, height = 720;   ///< [px]
  int fps = 30;                     ///< [1/s]
  /// Quality against speed on a CPU renderer (build/bench/remedi_bench, BM_VideoFrame, has the
  /// figures): the model's 4x MSAA and shadows would cost 2.5 and 6 times the frame, so the
  /// video is anti-aliased by FXAA after the readback instead (a few ms), round geoms get 16
  /// slices instead of 28, and the floor a 50 cm lighting grid instead of 5 cm.
  int multisamples = 0;
  bool shadows = false;
  bool fxaa = true;
  int slices = 16;
  double plane_grid = 0.5;  ///< [m]
};

/// What the overlay shows at one tick.
struct VideoTick {
  double t = 0.0;  ///< [s]
  const char* state = "";
  Vector3d fc_S0 = Vector3d::Zero();  ///< patient's force on the probe [N]
  bool pedal = false, coupled = false;
  const char* fault = "";
};

/// The overlay's fields for one tick (the orientation method and limit are left alone).
void fillOverlay(const VideoTick& tick, sim::OverlayInfo& overlay);

class VideoRecorder {
 public:
  /// Checks camera, size and output path and starts ffmpeg. Throws sim::RenderError or
  /// sim::VideoError with a clear message (invalid input). `orientation_method` is shown in
  /// the overlay ("" hides it). ffmpeg runs in its own process group: a Ctrl-C at the
  /// terminal reaches the run, which then ends the stream, and ffmpeg finishes the file.
  VideoRecorder(sim::Plant& plant, const VideoRecordOptions& options,
                const std::string& orientation_method);
  /// Renders and writes a frame if `tick.t` has reached the next frame time. Never throws:
  /// when ffmpeg dies (or rendering fails) the recording stops and result() says why, while
  /// the run goes on.
  void onTick(const VideoTick& tick);
  /// Finishes the file (ends the stream and waits for ffmpeg). Never throws; see result().
  void close();
  int frames() const { return frames_; }
  /// Called with each frame (RGB, top row first) before it is written, to draw into it
  /// (the ultrasound picture in picture: sim/ultrasound_picture.hpp); empty: as rendered.
  std::function<void(unsigned char* rgb, int width, int height)> picture;
  /// The outcome; complete only after close().
  VideoResult result() const;

 private:
  sim::Plant& plant_;
  VideoRecordOptions options_;
  std::unique_ptr<sim::Renderer> renderer_;
  std::unique_ptr<sim::VideoWriter> writer_;
  sim::OverlayInfo overlay_;
  std::vector<unsigned char> frame_;  // the frame `picture` draws into
  int frames_ = 0;
  bool closed_ = false;
  std::string error_;  // the first failure, empty while none
};

}  // namespace remedi::scenarios
