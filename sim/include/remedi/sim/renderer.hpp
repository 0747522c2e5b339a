// Offscreen rendering of the plant with OSMesa: no display, no GLFW. One context per
// Renderer; frames come back as tightly packed RGB rows, top row first.
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "remedi/sim/overlay.hpp"

namespace remedi::sim {

class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Image quality against speed. The defaults keep the model's look; llvmpipe (OSMesa's
/// software rasteriser) spends most of a frame on multisampling (which also keeps it on one
/// thread) and on the extra shadow pass. CPU per 1280x720 frame measured on the 2-core dev
/// machine (bench/bench_render.cpp): about 170 ms with the model's 4 samples and shadows,
/// 75 ms with no multisampling, 32 ms with neither.
struct RenderOptions {
  int multisamples = -1;  ///< MSAA samples [-], 0..16; -1 keeps the model's <quality offsamples>
  bool shadows = true;    ///< shadow mapping for the lights that cast shadows
  /// FXAA on the CPU after the readback (fxaa.hpp): anti-aliasing for frames rendered
  /// without multisampling, a few ms at 720p where llvmpipe's 4x MSAA costs some 50 ms.
  bool fxaa = false;
  /// Tessellation of spheres, capsules, cylinders and ellipsoids: slices around the axis
  /// (stacks along it: half as many) [-]; 0 keeps the model's <quality numslices> (28).
  int slices = 0;
  /// Spacing of the grid planes are drawn with (for per-vertex lighting) [m], used where it is
  /// coarser than the model's (the floor's is 5 cm); 0 keeps the model's.
  double plane_grid = 0.0;
  /// The model's 2D textures (the floor's checker) sampled with plain linear filtering
  /// instead of MuJoCo's trilinear mipmapping with anisotropic filtering, which is what
  /// llvmpipe spends most on for the floor seen at a grazing angle; false keeps MuJoCo's.
  bool linear_textures = false;
  /// The overlay's text put into the read-back frame from an atlas of MuJoCo's own glyphs
  /// (drawn once by its font at start-up) instead of drawn by MuJoCo through GL, whose
  /// bitmap fonts llvmpipe draws slowly; the same pixels (tests/sim/test_renderer.cpp).
  /// Without multisampling only (with it MuJoCo draws the text).
  bool glyph_atlas = true;
};

/// Where a frame's time goes, accumulated over frames while enabled (Renderer::setTimings):
/// `flip` includes FXAA when it is on.
/// the process's CPU time [s] in each stage, llvmpipe's rasteriser threads included. To tell
/// the rasteriser's work from the readback, a timed frame waits for the GL to finish before
/// reading (glFinish: the same total).
struct RenderTimings {
  double scene = 0.0;     ///< mjv_updateScene and the force arrow
  double draw = 0.0;      ///< mjr_render: GL calls (llvmpipe queues most of the work)
  double overlay = 0.0;   ///< the 2D overlay
  double raster = 0.0;    ///< glFinish: the rasteriser finishing the frame
  double readback = 0.0;  ///< glReadPixels into memory
  double flip = 0.0;      ///< rows bottom-up to top-down
  int frames = 0;
};

class Renderer {
 public:
  /// Creates an OSMesa context of width x height pixels for `model`. Throws RenderError when
  /// the size exceeds the model's offscreen buffer (<visual><global offwidth/offheight>)
  /// or the context cannot be created.
  Renderer(const mjModel* model, int width, int height, const RenderOptions& options = {});
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  /// The camera that follows the probe tip (a free camera whose lookat is the "tip" site),
  /// offered in addition to the model's cameras when the model has that site.
  static constexpr const char* kProbeTrackCamera = "probe_track";

  /// Selects a camera by name: one of the model's or probe_track. Throws RenderError listing
  /// all of cameraNames() when unknown.
  void setCamera(const std::string& name);
  /// The names setCamera() accepts, the model's cameras first.
  std::vector<std::string> cameraNames() const;
  /// The selected camera's name; empty for the default free camera.
  const std::string& cameraName() const { return camera_name_; }

  /// Renders the current state of `data` into rgb() (width * height * 3 bytes, top row first).
  /// Writes nothing in `data` that physics reads: stepping gives bit-identical states with
  /// or without rendering (tests/sim/test_renderer.cpp).
  void render(const mjModel* model, mjData* data) { render(model, data, nullptr); }
  /// The same, with `overlay` (when not null) drawn into the frame: a force arrow at the
  /// probe tip in the scene, and text and a force bar over it (see overlay.hpp).
  void render(const mjModel* model, mjData* data, const OverlayInfo* overlay);
  const std::vector<unsigned char>& rgb() const { return rgb_; }
  /// render() in two halves, so that a recorder can finish one frame on another thread
  /// while the next is drawn: drawFrame() does everything that needs the GL context and
  /// `data` (scene, draw calls, overlay, the readback into `gl_rows`: rawFrameBytes(), RGBA,
  /// bottom row first, as OpenGL has it); finishFrame() only reads `gl_rows` and writes
  /// `rgb` (top row first; FXAA when enabled; `luma` its scratch), so it may run on any
  /// thread, one call at a time per `luma`. render() is the two in turn.
  void drawFrame(const mjModel* model, mjData* data, const OverlayInfo* overlay,
                 unsigned char* gl_rows);
  void finishFrame(const unsigned char* gl_rows, unsigned char* rgb,
                   std::vector<std::uint8_t>& luma) const;
  std::size_t rawFrameBytes() const {
    return static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_) * 4;
  }
  /// Accumulates the stages of every following render() into `timings` (null: stop).
  void setTimings(RenderTimings* timings) { timings_ = timings; }
  int width() const { return width_; }
  int height() const { return height_; }
  mjvScene& scene() { return scene_; }
  mjrContext& context() { return context_; }
  mjrRect viewport() const { return {0, 0, width_, height_}; }
  mjvCamera& camera() { return camera_; }
  mjvOption& option() { return option_; }

 private:
  void makeCurrent();

  struct GlContext;
  std::unique_ptr<GlContext> gl_;
  const mjModel* model_;
  int width_, height_;
  mjvScene scene_;
  mjvCamera camera_;
  mjvOption option_;
  mjrContext context_;
  std::string camera_name_;
  int tip_site_ = -1;                         // the probe tip, -1 when the model has none
  bool tracking_ = false;                     // probe_track selected: lookat follows the tip
  std::vector<unsigned char> rgb_, flipped_;  // flipped_: the readback, RGBA bottom-up
  std::vector<unsigned char> msaa_rgb_;       // mjr_readPixels' RGB when multisampled
  std::vector<std::uint8_t> luma_;            // FXAA's scratch
  bool fxaa_ = false;
  double plane_grid_ = 0.0;
  RenderTimings* timings_ = nullptr;
  // The glyph atlas: for each font (normal, big) and ASCII code, the pixels its bitmap sets,
  // as offsets from the pen [px, y up]; empty when the atlas is off.
  void buildGlyphAtlas();
  void drawText(unsigned char* gl_rows) const;
  struct GlyphPixel {
    std::int16_t dx, dy;
  };
  std::vector<GlyphPixel> glyphs_[2][128];
  bool glyph_atlas_ = false;
  OverlayTextList text_;  // the overlay's text of the frame being drawn
};

/// Writes an RGB image (top row first) as a PNG file (libpng). Throws RenderError when the
/// file cannot be written.
void writePng(const std::string& path, const std::vector<unsigned char>& rgb, int width,
              int height);

}  // namespace remedi::sim
