// Offscreen rendering of the plant with OSMesa: no display, no GLFW. One context per
// Renderer; frames come back as tightly packed RGB rows, top row first.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

namespace remedi::sim {

class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Renderer {
 public:
  /// Creates an OSMesa context of width x height pixels for `model`. Throws RenderError when
  /// the size exceeds the model's offscreen buffer (<visual><global offwidth/offheight>)
  /// or the context cannot be created.
  Renderer(const mjModel* model, int width, int height);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// Selects a camera by name; throws RenderError listing the model's cameras when unknown.
  void setCamera(const std::string& name);
  /// Renders the current state of `data` into rgb() (width * height * 3 bytes, top row first).
  void render(const mjModel* model, mjData* data);
  const std::vector<unsigned char>& rgb() const { return rgb_; }
  int width() const { return width_; }
  int height() const { return height_; }
  mjvScene& scene() { return scene_; }
  mjrContext& context() { return context_; }
  mjrRect viewport() const { return {0, 0, width_, height_}; }

 private:
  struct GlContext;
  std::unique_ptr<GlContext> gl_;
  const mjModel* model_;
  int width_, height_;
  mjvScene scene_;
  mjvCamera camera_;
  mjvOption option_;
  mjrContext context_;
  std::vector<unsigned char> rgb_, flipped_;
};

/// Writes an RGB image (top row first) as a PNG file (libpng). Throws RenderError when the
/// file cannot be written.
void writePng(const std::string& path, const std::vector<unsigned char>& rgb, int width,
              int height);

}  // namespace remedi::sim
