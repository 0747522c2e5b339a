#include "remedi/sim/renderer.hpp"

#include "remedi/hal/realtime.hpp"
#include "remedi/sim/fxaa.hpp"

#include <GL/osmesa.h>
#include <dlfcn.h>
#include <png.h>

#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <type_traits>

namespace remedi::sim {
namespace {
// The probe_track view: from the patient's feet and right, above the bed, far enough for
// the arm to come into the frame from the top and the torso to fill its lower half.
constexpr double kTrackDistance = 0.8;     // [m]
constexpr double kTrackAzimuth = 225.0;    // [deg], 180 looks along -x
constexpr double kTrackElevation = -35.0;  // [deg], negative looks down
}  // namespace

namespace {
// OSMesa is opened when the first Renderer is made, not linked: it brings in libLLVM, whose
// loading cost every run of the binary some 80 ms, rendering or not. RTLD_GLOBAL puts its GL
// entry points where MuJoCo's GL loader (mjr_makeContext) looks them up.
struct OsMesa {
  decltype(&OSMesaCreateContextExt) createContextExt = nullptr;
  decltype(&OSMesaMakeCurrent) makeCurrent = nullptr;
  decltype(&OSMesaGetCurrentContext) getCurrentContext = nullptr;
  decltype(&OSMesaDestroyContext) destroyContext = nullptr;
  decltype(&glFinish) finish = nullptr;
  decltype(&glBindTexture) bindTexture = nullptr;
  decltype(&glTexParameteri) texParameteri = nullptr;
  decltype(&glTexParameterf) texParameterf = nullptr;
  decltype(&glReadPixels) readPixels = nullptr;
  std::string error;  // why it could not be loaded; empty when loaded
};

const OsMesa& osmesa() {
  static const OsMesa api = [] {
    OsMesa a;
    // llvmpipe rasterises on as many threads as the machine has CPUs. On one usable CPU those
    // threads only take turns with the run and ffmpeg: rasterising on the drawing thread is
    // cheaper (BM_VideoFrame pinned to one core: rasterisation 25.7 -> 19.0 ms a frame, the
    // exam's video 76.8 -> 72.9 s). Set before the library reads it; the user's value wins.
    if (hal::usableCpus() == 1) setenv("LP_NUM_THREADS", "0", 0);
    void* lib = nullptr;
    std::string tried;
    for (const char* name :
         {REMEDI_OSMESA_LIBRARY, "libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"}) {
      lib = dlopen(name, RTLD_NOW | RTLD_GLOBAL);
      if (lib) break;
      tried += std::string(tried.empty() ? "" : "; ") + dlerror();
    }
    if (!lib) {
      a.error = "cannot load libOSMesa (" + tried + ")";
      return a;
    }
    auto get = [&](auto& fn, const char* name) {
      fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(lib, name));
      if (!fn && a.error.empty()) a.error = std::string("libOSMesa has no ") + name;
    };
    get(a.createContextExt, "OSMesaCreateContextExt");
    get(a.makeCurrent, "OSMesaMakeCurrent");
    get(a.getCurrentContext, "OSMesaGetCurrentContext");
    get(a.destroyContext, "OSMesaDestroyContext");
    get(a.finish, "glFinish");
    get(a.bindTexture, "glBindTexture");
    get(a.texParameteri, "glTexParameteri");
    get(a.texParameterf, "glTexParameterf");
    get(a.readPixels, "glReadPixels");
    return a;
  }();
  if (!api.error.empty()) throw RenderError("OSMesa: " + api.error);
  return api;
}
}  // namespace

struct Renderer::GlContext {
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> buffer;  // OSMesa's colour buffer, RGBA
};

Renderer::Renderer(const mjModel* model, int width, int height, const RenderOptions& options)
    : gl_(std::make_unique<GlContext>()), model_(model), width_(width), height_(height) {
  if (width <= 0 || height <= 0) {
    throw RenderError("render size: expected positive width and height, got " +
                      std::to_string(width) + "x" + std::to_string(height));
  }
  if (width > model->vis.global.offwidth || height > model->vis.global.offheight) {
    throw RenderError("render size: expected at most the scene's offscreen buffer " +
                      std::to_string(model->vis.global.offwidth) + "x" +
                      std::to_string(model->vis.global.offheight) + ", got " +
                      std::to_string(width) + "x" + std::to_string(height));
  }
  if (options.multisamples < -1 || options.multisamples > 16) {
    throw RenderError("render multisamples: expected -1 (the model's) or 0..16, got " +
                      std::to_string(options.multisamples));
  }
  const OsMesa& gl = osmesa();
  gl_->ctx = gl.createContextExt(OSMESA_RGBA, 24, 8, 8, nullptr);
  if (!gl_->ctx) throw RenderError("OSMesa: cannot create an offscreen GL context");
  // The default framebuffer must be at least as large as MuJoCo's offscreen buffer.
  const int bw = model->vis.global.offwidth, bh = model->vis.global.offheight;
  gl_->buffer.resize(static_cast<size_t>(bw) * bh * 4);
  if (!gl.makeCurrent(gl_->ctx, gl_->buffer.data(), GL_UNSIGNED_BYTE, bw, bh)) {
    gl.destroyContext(gl_->ctx);
    throw RenderError("OSMesa: cannot make the context current");
  }
  mjv_defaultScene(&scene_);
  mjv_defaultCamera(&camera_);
  mjv_defaultOption(&option_);
  mjr_defaultContext(&context_);
  mjv_makeScene(model, &scene_, 2000);
  if (options.slices < 0 || options.slices == 1 || options.slices == 2) {
    throw RenderError("render slices: expected 0 (the model's) or at least 3, got " +
                      std::to_string(options.slices));
  }
  {
    // mjr_makeContext takes the sample count and the tessellation from the model and keeps no
    // pointer to it: a shallow copy with other values changes only the GL buffers and the
    // built-in meshes.
    mjModel tweaked = *model;
    if (options.multisamples >= 0) tweaked.vis.quality.offsamples = options.multisamples;
    if (options.slices > 0) {
      tweaked.vis.quality.numslices = options.slices;
      tweaked.vis.quality.numstacks = std::max(2, options.slices / 2);
    }
    mjr_makeContext(&tweaked, &context_, fontScaleForHeight(height));
  }
  if (options.linear_textures) {
    constexpr GLenum kMaxAnisotropy = 0x84FE;  // GL_TEXTURE_MAX_ANISOTROPY(_EXT)
    for (int i = 0; i < context_.ntexture; ++i) {
      if (context_.textureType[i] != mjTEXTURE_2D) continue;
      gl.bindTexture(GL_TEXTURE_2D, context_.texture[i]);
      gl.texParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      gl.texParameterf(GL_TEXTURE_2D, kMaxAnisotropy, 1.0f);
    }
    gl.bindTexture(GL_TEXTURE_2D, 0);
  }
  fxaa_ = options.fxaa;
  plane_grid_ = options.plane_grid;
  scene_.flags[mjRND_SHADOW] = options.shadows ? 1 : 0;
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  if (context_.currentBuffer != mjFB_OFFSCREEN) {
    throw RenderError("MuJoCo: the offscreen framebuffer is not supported by this GL context");
  }
  // Multisampled frames keep MuJoCo's text (the atlas is read from a single-sample buffer).
  if (options.glyph_atlas && context_.rangeFont > 0 && context_.offSamples == 0) {
    buildGlyphAtlas();
  }
  camera_.type = mjCAMERA_FREE;
  tip_site_ = mj_name2id(model, mjOBJ_SITE, "tip");
  rgb_.resize(static_cast<size_t>(width) * height * 3);
  flipped_.resize(rawFrameBytes());
  if (context_.offSamples > 0) msaa_rgb_.resize(rgb_.size());
}

void Renderer::buildGlyphAtlas() {
  // Each glyph drawn white by mjr_label (MuJoCo's font display lists) on black, its pen on a
  // whole pixel (mjr_label's projection is in pixels), as many as fit in the frame at a time;
  // the pixels it set read back as offsets from the pen. A margin of a character height
  // around each keeps a glyph's overhang inside its cell.
  std::vector<unsigned char> pixels(rawFrameBytes());
  struct Cell {
    int font, code, left, bottom;  // the pen
  };
  std::vector<Cell> cells;
  auto flush = [&] {
    if (cells.empty()) return;
    osmesa().readPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
    for (const Cell& c : cells) {
      const int m = c.font == 1 ? context_.charHeightBig : context_.charHeight;
      const int cw = c.font == 1 ? context_.charWidthBig[c.code] : context_.charWidth[c.code];
      for (int y = std::max(0, c.bottom - m); y < std::min(height_, c.bottom + 2 * m); ++y) {
        for (int x = std::max(0, c.left - m); x < std::min(width_, c.left + cw + m); ++x) {
          const unsigned char* p = pixels.data() + (static_cast<std::size_t>(y) * width_ + x) * 4;
          if (p[0] > 127) {
            glyphs_[c.font][c.code].push_back(
                {static_cast<std::int16_t>(x - c.left), static_cast<std::int16_t>(y - c.bottom)});
          }
        }
      }
    }
    cells.clear();
  };
  const mjrRect all = viewport();
  for (int font = 0; font < 2; ++font) {
    const int m = font == 1 ? context_.charHeightBig : context_.charHeight;
    int widest = 0;
    for (int code = 33; code < 127; ++code) {
      widest = std::max(widest, font == 1 ? context_.charWidthBig[code] : context_.charWidth[code]);
    }
    const int pitch_x = widest + 2 * m, pitch_y = 3 * m;
    int x = 0, y = 0;
    bool cleared = false;
    for (int code = 33; code < 127; ++code) {
      if (x + pitch_x > width_) {
        x = 0;
        y += pitch_y;
      }
      if (y + pitch_y > height_) {
        flush();
        x = y = 0;
        cleared = false;
      }
      if (x + pitch_x > width_ || y + pitch_y > height_) break;  // a frame too small
      if (!cleared) {
        mjr_rectangle(all, 0, 0, 0, 1);
        cleared = true;
      }
      const char text[2] = {static_cast<char>(code), '\0'};
      const int cw = font == 1 ? context_.charWidthBig[code] : context_.charWidth[code];
      const int ch = font == 1 ? context_.charHeightBig : context_.charHeight;
      mjr_label({x + m, y + m, std::max(1, cw), ch}, font == 1 ? mjFONT_BIG : mjFONT_NORMAL, text,
                0, 0, 0, 0, 1, 1, 1, &context_);
      cells.push_back({font, code, x + m, y + m});
      x += pitch_x;
    }
    flush();
  }
  glyph_atlas_ = true;
}

void Renderer::drawText(unsigned char* gl_rows) const {
  // A colour's 8-bit level as llvmpipe stores it: c * 255 in single precision, rounded to
  // the nearest, halves to even (0.7 -> 178).
  auto level = [](float c) {
    return static_cast<unsigned char>(std::nearbyint(std::clamp(c, 0.0f, 1.0f) * 255.0f));
  };
  for (int r = 0; r < text_.count; ++r) {
    const OverlayText& run = text_.runs[r];
    const int font = run.font == mjFONT_BIG ? 1 : 0;
    const unsigned char rgba[4] = {level(run.rgb[0]), level(run.rgb[1]), level(run.rgb[2]), 255};
    int pen = run.x;
    for (const char* c = run.text; *c; ++c) {
      const auto code = static_cast<unsigned char>(*c);
      if (code >= 127) continue;
      for (const GlyphPixel& g : glyphs_[font][code]) {
        const int x = pen + g.dx, y = run.y + g.dy;
        if (x < 0 || y < 0 || x >= width_ || y >= height_) continue;
        std::memcpy(gl_rows + (static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
                               static_cast<std::size_t>(x)) *
                                  4,
                    rgba, 4);
      }
      pen += font == 1 ? context_.charWidthBig[code] : context_.charWidth[code];
    }
  }
}

Renderer::~Renderer() {
  makeCurrent();  // the GL objects to free live in this context
  mjr_freeContext(&context_);
  mjv_freeScene(&scene_);
  if (gl_->ctx) osmesa().destroyContext(gl_->ctx);
}

void Renderer::makeCurrent() {
  // Several renderers may coexist; GL calls go to whichever context is current.
  if (gl_->ctx && osmesa().getCurrentContext() != gl_->ctx) {
    osmesa().makeCurrent(gl_->ctx, gl_->buffer.data(), GL_UNSIGNED_BYTE,
                         model_->vis.global.offwidth, model_->vis.global.offheight);
  }
}

std::vector<std::string> Renderer::cameraNames() const {
  std::vector<std::string> names;
  for (int i = 0; i < model_->ncam; ++i) names.emplace_back(mj_id2name(model_, mjOBJ_CAMERA, i));
  const bool model_has_track = mj_name2id(model_, mjOBJ_CAMERA, kProbeTrackCamera) >= 0;
  if (tip_site_ >= 0 && !model_has_track) names.emplace_back(kProbeTrackCamera);
  return names;
}

void Renderer::setCamera(const std::string& name) {
  const int cam = mj_name2id(model_, mjOBJ_CAMERA, name.c_str());
  if (cam >= 0) {  // the model's own cameras win over ours
    camera_.type = mjCAMERA_FIXED;
    camera_.fixedcamid = cam;
    tracking_ = false;
    camera_name_ = name;
    return;
  }
  if (name == kProbeTrackCamera && tip_site_ >= 0) {
    camera_.type = mjCAMERA_FREE;
    camera_.fixedcamid = -1;
    camera_.trackbodyid = -1;
    camera_.distance = kTrackDistance;
    camera_.azimuth = kTrackAzimuth;
    camera_.elevation = kTrackElevation;
    tracking_ = true;
    camera_name_ = name;
    return;
  }
  std::string names;
  for (const std::string& n : cameraNames()) names += (names.empty() ? "" : ", ") + n;
  throw RenderError("camera '" + name + "': expected one of " + names + ", got no such camera");
}

namespace {
// Adds the process's CPU time since the last mark to `stage` when timing: all of its threads
// (llvmpipe rasterises in its own), none of another process's (ffmpeg).
class StageClock {
 public:
  explicit StageClock(RenderTimings* timings) : timings_(timings) {
    if (timings_) last_ = now();
  }
  void mark(double RenderTimings::*stage) {
    if (!timings_) return;
    const double t = now();
    timings_->*stage += t - last_;
    last_ = t;
  }

 private:
  static double now() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
  }
  RenderTimings* timings_;
  double last_ = 0.0;
};
}  // namespace

void Renderer::render(const mjModel* model, mjData* data, const OverlayInfo* overlay) {
  drawFrame(model, data, overlay, flipped_.data());
  StageClock clock(timings_);
  finishFrame(flipped_.data(), rgb_.data(), luma_);
  clock.mark(&RenderTimings::flip);
  if (timings_) ++timings_->frames;
}

void Renderer::drawFrame(const mjModel* model, mjData* data, const OverlayInfo* overlay,
                         unsigned char* gl_rows) {
  makeCurrent();
  StageClock clock(timings_);
  // site_xpos comes from the same kinematics pass as the geom poses the scene is built from,
  // so the camera and the arrow sit exactly on the drawn tip.
  const mjtNum* tip = tip_site_ >= 0 ? data->site_xpos + 3 * tip_site_ : nullptr;
  if (tracking_) mju_copy3(camera_.lookat, tip);
  // The cameras' and lights' poses: sim::Plant::step leaves mj_camlight to whoever draws (it is
  // the same pass from the same body poses that mj_step would have made).
  mj_camlight(model, data);
  mjv_updateScene(model, data, &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
  if (overlay && tip) {
    addForceArrow(scene_, Vector3d(tip[0], tip[1], tip[2]), overlay->f_S0_contact,
                  overlay->force_limit);
  }
  if (plane_grid_ > 0.0) {
    for (int i = 0; i < scene_.ngeom; ++i) {
      mjvGeom& g = scene_.geoms[i];
      if (g.type == mjGEOM_PLANE) g.size[2] = std::max(g.size[2], static_cast<float>(plane_grid_));
    }
  }
  clock.mark(&RenderTimings::scene);
  const mjrRect rect = viewport();
  mjr_render(rect, &scene_, &context_);
  clock.mark(&RenderTimings::draw);
  text_.count = 0;
  if (overlay) drawOverlay(*overlay, rect, context_, glyph_atlas_ ? &text_ : nullptr);
  clock.mark(&RenderTimings::overlay);
  if (timings_) {
    osmesa().finish();
    clock.mark(&RenderTimings::raster);
  }
  if (context_.offSamples == 0) {
    // RGBA as the framebuffer holds it: llvmpipe copies rows where mjr_readPixels' RGB has it
    // convert every pixel (BM_VideoFrame readback 1.4 -> 0.7 ms at 720p). The offscreen
    // framebuffer is the one bound for reading (mjr_setBuffer).
    osmesa().readPixels(0, 0, width_, height_, GL_RGBA, GL_UNSIGNED_BYTE, gl_rows);
  } else {
    // Multisampled: mjr_readPixels resolves the samples first; its RGB is spread to RGBA.
    mjr_readPixels(msaa_rgb_.data(), nullptr, rect, &context_);
    const std::size_t n = static_cast<std::size_t>(width_) * static_cast<std::size_t>(height_);
    for (std::size_t i = 0; i < n; ++i) {
      std::memcpy(gl_rows + 4 * i, msaa_rgb_.data() + 3 * i, 3);
      gl_rows[4 * i + 3] = 255;
    }
  }
  clock.mark(&RenderTimings::readback);
  if (text_.count > 0) {
    drawText(gl_rows);
    clock.mark(&RenderTimings::overlay);
  }
}

void Renderer::finishFrame(const unsigned char* gl_rows, unsigned char* rgb,
                           std::vector<std::uint8_t>& luma) const {
  if (fxaa_) {
    fxaaFlip(gl_rows, rgb, width_, height_, luma, 4);
  } else {
    const size_t w = static_cast<size_t>(width_);
    for (int y = 0; y < height_; ++y) {  // OpenGL rows are bottom-up
      const unsigned char* in = gl_rows + static_cast<size_t>(height_ - 1 - y) * w * 4;
      unsigned char* out = rgb + static_cast<size_t>(y) * w * 3;
      for (size_t x = 0; x < w; ++x) std::memcpy(out + 3 * x, in + 4 * x, 3);
    }
  }
}

void writePng(const std::string& path, const std::vector<unsigned char>& rgb, int width,
              int height) {
  FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) throw RenderError(path + ": cannot open for writing");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(file);
    throw RenderError(path + ": cannot write PNG");
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int y = 0; y < height; ++y) {
    png_write_row(png, rgb.data() + static_cast<size_t>(y) * width * 3);
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(file) != 0) throw RenderError(path + ": cannot write PNG");
}

}  // namespace remedi::sim
