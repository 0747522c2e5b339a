// Records a run as an H.264 MP4 while it runs: a frame whenever simulated time passes the
// next 1/fps instant, rendered offscreen from the chosen camera with the overlay (time,
// state, contact force, pedal, coupling, orientation method, fault). Rendering only reads
// mjData, so the log is the same with or without video.
//
// A frame goes through two stages. On the run's thread (onTick): the scene, the draw calls,
// the overlay and the readback (sim::Renderer::drawFrame, the GL context and mjData are
// there). On the recorder's encoder thread: FXAA and the flip (Renderer::finishFrame), the
// compositor (setCompositor: an extra image drawn into the finished frame), and the write
// to ffmpeg (sim::VideoWriter converts the frame to yuv420p first), which blocks while
// ffmpeg encodes. Two readback buffers: frame n is finished
// and written while the run ticks on and draws frame n + 1; onTick waits only when frame
// n - 1 is still being written when frame n + 1 is due.
#pragma once

#include <array>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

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
  /// The floor's checker sampled linearly, without mipmaps and anisotropic filtering:
  /// llvmpipe's rasterisation 27.9 -> 22.9 ms a frame (BM_VideoFrame lin:1).
  bool linear_textures = true;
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

/// Draws into a finished frame before it is encoded: `rgb` is width * height * 3 bytes, top
/// row first; `t` the frame's simulated time [s]; `slot` that of its FrameCapture. Runs on the
/// encoder thread, so it must read only what it owns (e.g. an image it copied at that time), never
/// mjData.
using FrameCompositor =
    std::function<void(int slot, double t, unsigned char* rgb, int width, int height)>;
/// Called on the run's thread when frame n is drawn (the plant as the frame shows it), with
/// slot = n % 2: what it captures there (e.g. the ultrasound image of that instant) is what
/// the compositor of frame n gets with the same slot. A slot is not captured again before
/// its frame is written (the frames' own double buffering), so the two never race.
using FrameCapture = std::function<void(int slot)>;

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
  /// An extra image composited into every frame from now on (see FrameCompositor); empty:
  /// none. Set it before the first frame (it is read on the encoder thread).
  void setCompositor(FrameCompositor compositor);
  /// What to capture on the run's thread with each frame (see FrameCapture); set it before
  /// the first frame.
  void setCapture(FrameCapture capture);
  /// Finishes the file (the frames still on the encoder thread, then ends the stream and
  /// waits for ffmpeg). Never throws; see result().
  void close();
  ~VideoRecorder();  ///< close()
  VideoRecorder(const VideoRecorder&) = delete;
  VideoRecorder& operator=(const VideoRecorder&) = delete;
  /// Frames drawn so far (written, or on their way to ffmpeg).
  int frames() const { return frames_; }
  /// The outcome; complete only after close().
  VideoResult result() const;

 private:
  sim::Plant& plant_;
  VideoRecordOptions options_;
  std::unique_ptr<sim::Renderer> renderer_;
  std::unique_ptr<sim::VideoWriter> writer_;
  sim::OverlayInfo overlay_;
  int frames_ = 0;  // drawn and handed to the encoder thread
  bool closed_ = false;
  std::string error_;  // the first failure, empty while none

  void encodeLoop();
  // Frame n is drawn into raw_[n % 2] and finished into rgb_ by the encoder thread.
  std::array<std::vector<unsigned char>, 2> raw_;
  std::array<double, 2> raw_t_{};
  std::vector<unsigned char> rgb_;
  std::vector<std::uint8_t> luma_;
  FrameCompositor compositor_;
  FrameCapture capture_;
  std::thread encoder_;
  std::mutex mutex_;
  std::condition_variable cv_;
  int encoded_ = 0;            // frames the encoder thread is done with (under mutex_)
  bool stop_ = false;          // under mutex_
  std::string encoder_error_;  // the encoder thread's failure (under mutex_)
};

}  // namespace remedi::scenarios
