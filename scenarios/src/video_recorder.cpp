#include "remedi/scenarios/video_recorder.hpp"

#include <cmath>
#include <exception>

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
  renderer_ = std::make_unique<sim::Renderer>(plant.model(), options.width, options.height, render);
  renderer_->setCamera(options.camera);
  sim::VideoOptions video;
  video.width = options.width;
  video.height = options.height;
  video.fps = options.fps;
  writer_ = std::make_unique<sim::VideoWriter>(options.path, video);
  overlay_.orientation_method = orientation_method;
}

void VideoRecorder::onTick(const VideoTick& tick) {
  if (!error_.empty() || closed_) return;
  // Frame n shows time n / fps: the first at t = 0, then whenever t reaches the next one.
  const double next = static_cast<double>(frames_) / options_.fps;
  if (tick.t + 1e-9 < next) return;
  try {
    fillOverlay(tick, overlay_);
    renderer_->render(plant_.model(), plant_.data(), &overlay_);
    if (picture) {
      frame_.assign(renderer_->rgb().begin(), renderer_->rgb().end());
      picture(frame_.data(), options_.width, options_.height);
      writer_->write(frame_);
    } else {
      writer_->write(renderer_->rgb());
    }
  } catch (const std::exception& e) {
    error_ = std::string("stopped at t = ") + std::to_string(tick.t) + " s: " + e.what();
    return;
  }
  ++frames_;
}

void VideoRecorder::close() {
  if (closed_) return;
  closed_ = true;
  try {
    if (writer_) writer_->close();
  } catch (const std::exception& e) {
    if (error_.empty()) error_ = e.what();
  }
}

VideoResult VideoRecorder::result() const {
  VideoResult r;
  r.path = options_.path;
  r.frames = frames_;
  r.complete = closed_ && error_.empty();
  r.error = !error_.empty() ? error_ : closed_ ? "" : "the recording was not closed";
  return r;
}

}  // namespace remedi::scenarios
