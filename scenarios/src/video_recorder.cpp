#include "remedi/scenarios/video_recorder.hpp"

#include <cmath>
#include <exception>
#include <utility>

namespace remedi::scenarios {

void fillOverlay(const VideoTick& tick, sim::OverlayInfo& overlay) {
  overlay.t = tick.t;
  overlay.state = tick.state;
  overlay.f_S0_contact = tick.fc_S0.allFinite() ? tick.fc_S0 : Vector3d::Zero();
  overlay.contact_force = overlay.f_S0_contact.norm();
  overlay.pedal = tick.pedal;
  overlay.coupled = tick.coupled;
  if (tick.fault && tick.fault[0]) {
    overlay.fault = std::string(tick.fault);
  } else {
    overlay.fault.reset();
  }
}

VideoRecorder::VideoRecorder(sim::Plant& plant, const VideoRecordOptions& options,
                             const std::string& orientation_method)
    : plant_(plant), options_(options) {
  sim::RenderOptions render;
  render.multisamples = options.multisamples;
  render.shadows = options.shadows;
  render.fxaa = options.fxaa;
  render.slices = options.slices;
  render.plane_grid = options.plane_grid;
  render.linear_textures = options.linear_textures;
  renderer_ = std::make_unique<sim::Renderer>(plant.model(), options.width, options.height, render);
  renderer_->setCamera(options.camera);
  sim::VideoOptions video;
  video.width = options.width;
  video.height = options.height;
  video.fps = options.fps;
  writer_ = std::make_unique<sim::VideoWriter>(options.path, video);
  overlay_.orientation_method = orientation_method;
  for (auto& raw : raw_) raw.resize(renderer_->rawFrameBytes());
  rgb_.resize(static_cast<std::size_t>(options.width) * static_cast<std::size_t>(options.height) *
              3);
  encoder_ = std::thread([this] { encodeLoop(); });
}

VideoRecorder::~VideoRecorder() {
  close();
}

void VideoRecorder::setCompositor(FrameCompositor compositor) {
  std::lock_guard<std::mutex> lock(mutex_);
  compositor_ = std::move(compositor);
}

void VideoRecorder::setCapture(FrameCapture capture) {
  capture_ = std::move(capture);
}

void VideoRecorder::onTick(const VideoTick& tick) {
  if (!error_.empty() || closed_) return;
  // Frame n shows time n / fps: the first at t = 0, then whenever t reaches the next one.
  const double next = static_cast<double>(frames_) / options_.fps;
  if (tick.t + 1e-9 < next) return;
  const int n = frames_;
  {
    // raw_[n % 2] is free once frame n - 2 is written; the encoder's failure stops the video.
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [&] { return encoded_ >= n - 1 || !encoder_error_.empty(); });
    if (!encoder_error_.empty()) {
      error_ = encoder_error_;
      return;
    }
  }
  try {
    fillOverlay(tick, overlay_);
    if (capture_) capture_(n % 2);
    renderer_->drawFrame(plant_.model(), plant_.data(), &overlay_,
                         raw_[static_cast<std::size_t>(n % 2)].data());
  } catch (const std::exception& e) {
    error_ = std::string("stopped at t = ") + std::to_string(tick.t) + " s: " + e.what();
    return;
  }
  raw_t_[static_cast<std::size_t>(n % 2)] = tick.t;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++frames_;
  }
  cv_.notify_all();
}

void VideoRecorder::encodeLoop() {
  for (;;) {
    int n = 0;
    double t = 0.0;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      cv_.wait(lock, [&] { return encoded_ < frames_ || stop_; });
      if (encoded_ == frames_) return;  // stop_, and every frame written
      n = encoded_;
      t = raw_t_[static_cast<std::size_t>(n % 2)];
    }
    try {
      renderer_->finishFrame(raw_[static_cast<std::size_t>(n % 2)].data(), rgb_.data(), luma_);
      if (compositor_) compositor_(n % 2, t, rgb_.data(), options_.width, options_.height);
      writer_->write(rgb_);
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(mutex_);
      encoder_error_ = std::string("stopped at t = ") + std::to_string(t) + " s: " + e.what();
      cv_.notify_all();  // frame n and any drawn after it are not written
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++encoded_;
    }
    cv_.notify_all();
  }
}

void VideoRecorder::close() {
  if (closed_) return;
  closed_ = true;
  if (encoder_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    encoder_.join();
  }
  if (error_.empty()) error_ = encoder_error_;
  try {
    if (writer_) writer_->close();
  } catch (const std::exception& e) {
    if (error_.empty()) error_ = e.what();
  }
}

VideoResult VideoRecorder::result() const {
  VideoResult r;
  r.path = options_.path;
  r.frames = closed_ ? encoded_ : frames_;  // once closed: the frames ffmpeg got
  r.complete = closed_ && error_.empty();
  r.error = !error_.empty() ? error_ : closed_ ? "" : "the recording was not closed";
  return r;
}

}  // namespace remedi::scenarios
