#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "exam_window.hpp"
#include "remedi/sim/plant.hpp"
#include "remedi/sim/renderer.hpp"
#include "remedi/sim/video_writer.hpp"

using namespace remedi;

namespace {
const Vector7d kContactPose =
    (Vector7d() << -0.3105, 0.2404, 0.2330, -0.8885, 0.0542, -0.9401, -1.7613).finished();

double childCpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_CHILDREN, &usage);
  return double(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * double(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}
}  // namespace

// One video frame as the runner makes it: render with overlay from the overview camera (the
// main job's), read the pixels, pipe them to ffmpeg (H.264, veryfast). Args: width, height,
// multisamples (-1: the model's), shadows (0/1), FXAA (0/1), slices (0: the model's), the
// floor's grid [cm] (0: the model's), linear texture filtering (0/1), the overlay's text
// from the glyph atlas (1) or drawn by MuJoCo through GL (0). Between frames (not
// timed) the arm swings so
// that the encoder sees motion. ffmpeg's CPU time per frame is reported separately because it
// runs in parallel in its own process; `taskset -c 0` puts both on one core. The counters
// split the frame's wall time into its stages, medians over the frames [ms] (sim::RenderTimings;
// `pipe` is the write to ffmpeg, which blocks when ffmpeg lags). Three frames before the timed
// ones let llvmpipe compile its shaders.
static void BM_VideoFrame(benchmark::State& state) {
  const int w = int(state.range(0)), h = int(state.range(1));
  sim::Plant plant(bench::projectRoot() + "/models/remedi_scene.xml");
  plant.reset(kContactPose);
  sim::Renderer renderer(plant.model(), w, h,
                         {.multisamples = int(state.range(2)),
                          .shadows = state.range(3) != 0,
                          .fxaa = state.range(4) != 0,
                          .slices = int(state.range(5)),
                          .plane_grid = 0.01 * double(state.range(6)),
                          .linear_textures = state.range(7) != 0,
                          .glyph_atlas = state.range(8) != 0});
  renderer.setCamera("overview");
  sim::OverlayInfo info;
  info.state = "RemoteExamination";
  info.contact_force = 10.0;
  info.f_S0_contact = Vector3d(0.0, 0.0, 10.0);
  info.orientation_method = "mixed";
  auto swing = [&] {
    for (int i = 0; i < 33; ++i) {
      Vector7d tau = plant.gravityTorque(plant.q());
      tau[0] += 6.0 * std::sin(2.0 * plant.time());
      plant.setJointTorque(tau);
      plant.step();
    }
    info.t = plant.time();
  };
  const auto path = std::filesystem::temp_directory_path() / "remedi_bench_render.mp4";
  const double child_cpu_before = childCpuSeconds();
  std::vector<double> scene, draw, overlay, raster, readback, flip, pipe;
  int frames = 0;
  {
    sim::VideoOptions vo{.width = w, .height = h};
    if (const char* e = std::getenv("REMEDI_EXP_PRESET")) vo.preset = e;
    if (const char* e = std::getenv("REMEDI_EXP_THREADS")) vo.threads = std::atoi(e);
    sim::VideoWriter writer(path.string(), vo);
    for (int i = 0; i < 3; ++i, ++frames) {  // warm-up: llvmpipe compiles its shaders
      swing();
      renderer.render(plant.model(), plant.data(), &info);
      writer.write(renderer.rgb());
    }
    for (auto _ : state) {
      state.PauseTiming();
      swing();
      sim::RenderTimings t;
      renderer.setTimings(&t);
      state.ResumeTiming();
      renderer.render(plant.model(), plant.data(), &info);
      const auto before = std::chrono::steady_clock::now();
      writer.write(renderer.rgb());
      const auto after = std::chrono::steady_clock::now();
      state.PauseTiming();
      renderer.setTimings(nullptr);
      scene.push_back(t.scene);
      draw.push_back(t.draw);
      overlay.push_back(t.overlay);
      raster.push_back(t.raster);
      readback.push_back(t.readback);
      flip.push_back(t.flip);
      pipe.push_back(std::chrono::duration<double>(after - before).count());
      ++frames;
      state.ResumeTiming();
    }
    writer.close();
  }
  auto median_ms = [](std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return 1e3 * v[v.size() / 2];
  };
  state.counters["scene_ms"] = median_ms(scene);
  state.counters["draw_ms"] = median_ms(draw);
  state.counters["overlay_ms"] = median_ms(overlay);
  state.counters["raster_ms"] = median_ms(raster);
  state.counters["readback_ms"] = median_ms(readback);
  state.counters["flip_ms"] = median_ms(flip);
  state.counters["pipe_ms"] = median_ms(pipe);
  state.counters["ffmpeg_cpu_ms_per_frame"] =
      1e3 * (childCpuSeconds() - child_cpu_before) / double(frames);
  std::filesystem::remove(path);
}
BENCHMARK(BM_VideoFrame)
    ->ArgNames({"w", "h", "samples", "shadows", "fxaa", "slices", "grid_cm", "lin", "atlas"})
    ->Args({1280, 720, -1, 1, 0, 0, 0, 0, 1})    // the model's look: 4x MSAA, shadows
    ->Args({1280, 720, -1, 0, 0, 0, 0, 0, 1})    // 4x MSAA
    ->Args({1280, 720, 0, 0, 0, 0, 0, 0, 1})     // no anti-aliasing (the video before issue 16)
    ->Args({1280, 720, 0, 0, 1, 0, 0, 0, 1})     // FXAA
    ->Args({1280, 720, 0, 0, 1, 16, 50, 0, 1})   // FXAA, 16 slices, 50 cm floor grid: the video's
    ->Args({1280, 720, -1, 0, 0, 16, 50, 0, 1})  // 4x MSAA, 16 slices, 50 cm floor grid
    ->Args({640, 480, 0, 0, 1, 16, 50, 0, 1})
    ->Args({1280, 720, 0, 0, 1, 16, 50, 1, 1})  // and linear floor texture filtering
    ->Args({1280, 720, 0, 0, 1, 16, 50, 1, 0})  // the same, MuJoCo drawing the text
    ->Args({1280, 720, 0, 0, 1, 12, 50, 1, 1})  // and 12 slices
    ->Args({1280, 720, 0, 0, 1, 16, 100, 1, 1})
    ->Iterations(30)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
