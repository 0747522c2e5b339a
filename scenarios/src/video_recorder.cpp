#include "remedi/scenarios/video_recorder.hpp"

#include <cmath>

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
  // Frame n shows time n / fps: the first at t = 0, then whenever t reaches the next one.
  const double next = static_cast<double>(frames_) / options_.fps;
  if (tick.t + 1e-9 < next) return;
  fillOverlay(tick, overlay_);
  renderer_->render(plant_.model(), plant_.data(), &overlay_);
  writer_->write(renderer_->rgb());
  ++frames_;
}

void VideoRecorder::close() {
  if (writer_) writer_->close();
}

}  // namespace remedi::scenarios
