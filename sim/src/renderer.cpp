#include "remedi/sim/renderer.hpp"

#include <GL/osmesa.h>
#include <png.h>

#include <cstdio>
#include <cstring>

namespace remedi::sim {

struct Renderer::GlContext {
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> buffer;  // OSMesa's colour buffer, RGBA
};

Renderer::Renderer(const mjModel* model, int width, int height)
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
  gl_->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr);
  if (!gl_->ctx) throw RenderError("OSMesa: cannot create an offscreen GL context");
  // The default framebuffer must be at least as large as MuJoCo's offscreen buffer.
  const int bw = model->vis.global.offwidth, bh = model->vis.global.offheight;
  gl_->buffer.resize(static_cast<size_t>(bw) * bh * 4);
  if (!OSMesaMakeCurrent(gl_->ctx, gl_->buffer.data(), GL_UNSIGNED_BYTE, bw, bh)) {
    OSMesaDestroyContext(gl_->ctx);
    throw RenderError("OSMesa: cannot make the context current");
  }
  mjv_defaultScene(&scene_);
  mjv_defaultCamera(&camera_);
  mjv_defaultOption(&option_);
  mjr_defaultContext(&context_);
  mjv_makeScene(model, &scene_, 2000);
  mjr_makeContext(model, &context_, mjFONTSCALE_150);
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);
  if (context_.currentBuffer != mjFB_OFFSCREEN) {
    throw RenderError("MuJoCo: the offscreen framebuffer is not supported by this GL context");
  }
  camera_.type = mjCAMERA_FREE;
  rgb_.resize(static_cast<size_t>(width) * height * 3);
  flipped_.resize(rgb_.size());
}

Renderer::~Renderer() {
  mjr_freeContext(&context_);
  mjv_freeScene(&scene_);
  if (gl_->ctx) OSMesaDestroyContext(gl_->ctx);
}

void Renderer::setCamera(const std::string& name) {
  const int cam = mj_name2id(model_, mjOBJ_CAMERA, name.c_str());
  if (cam < 0) {
    std::string names;
    for (int i = 0; i < model_->ncam; ++i) {
      if (!names.empty()) names += ", ";
      names += mj_id2name(model_, mjOBJ_CAMERA, i);
    }
    throw RenderError("camera '" + name + "': expected one of the scene's cameras (" + names +
                      "), got no such camera");
  }
  camera_.type = mjCAMERA_FIXED;
  camera_.fixedcamid = cam;
}

void Renderer::render(const mjModel* model, mjData* data) {
  mjv_updateScene(model, data, &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
  const mjrRect rect = viewport();
  mjr_render(rect, &scene_, &context_);
  mjr_readPixels(flipped_.data(), nullptr, rect, &context_);
  const size_t row = static_cast<size_t>(width_) * 3;
  for (int y = 0; y < height_; ++y) {  // OpenGL rows are bottom-up
    std::memcpy(rgb_.data() + y * row, flipped_.data() + (height_ - 1 - y) * row, row);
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
