#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>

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
// multisamples (-1: the model's), shadows (0/1). Between frames (not timed) the arm swings so
// that the encoder sees motion. ffmpeg's CPU time per frame is reported separately because it
// runs in parallel in its own process; `taskset -c 0` puts both on one core. The counters
// split the frame's wall time into its stages [ms/frame] (sim::RenderTimings; `pipe` is the
// write to ffmpeg, which blocks when ffmpeg lags).
static void BM_VideoFrame(benchmark::State& state) {
  const int w = int(state.range(0)), h = int(state.range(1));
  sim::Plant plant(bench::projectRoot() + "/models/remedi_scene.xml");
  plant.reset(kContactPose);
  sim::Renderer renderer(plant.model(), w, h,
                         {.multisamples = int(state.range(2)), .shadows = state.range(3) != 0});
  renderer.setCamera("overview");
  sim::RenderTimings timings;
  renderer.setTimings(&timings);
  double pipe_s = 0.0;
  sim::OverlayInfo info;
  info.state = "RemoteExamination";
  info.contact_force = 10.0;
  info.f_S0_contact = Vector3d(0.0, 0.0, 10.0);
  info.orientation_method = "mixed";
  const auto path = std::filesystem::temp_directory_path() / "remedi_bench_render.mp4";
  const double child_cpu_before = childCpuSeconds();
  {
    sim::VideoWriter writer(path.string(), {.width = w, .height = h});
    for (auto _ : state) {
      state.PauseTiming();
      for (int i = 0; i < 33; ++i) {
        Vector7d tau = plant.gravityTorque(plant.q());
        tau[0] += 6.0 * std::sin(2.0 * plant.time());
        plant.setJointTorque(tau);
        plant.step();
      }
      info.t = plant.time();
      state.ResumeTiming();
      renderer.render(plant.model(), plant.data(), &info);
      const auto before = std::chrono::steady_clock::now();
      writer.write(renderer.rgb());
      pipe_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - before).count();
    }
    writer.close();
  }
  const double per_frame = 1e3 / double(std::max(timings.frames, 1));
  state.counters["scene_ms"] = timings.scene * per_frame;
  state.counters["draw_ms"] = timings.draw * per_frame;
  state.counters["overlay_ms"] = timings.overlay * per_frame;
  state.counters["raster_ms"] = timings.raster * per_frame;
  state.counters["readback_ms"] = timings.readback * per_frame;
  state.counters["flip_ms"] = timings.flip * per_frame;
  state.counters["pipe_ms"] = pipe_s * per_frame;
  state.counters["ffmpeg_cpu_ms_per_frame"] =
      1e3 * (childCpuSeconds() - child_cpu_before) / double(state.iterations());
  std::filesystem::remove(path);
}
BENCHMARK(BM_VideoFrame)
    ->ArgNames({"w", "h", "samples", "shadows"})
    ->Args({1280, 720, -1, 1})
    ->Args({1280, 720, -1, 0})
    ->Args({1280, 720, 0, 0})
    ->Args({640, 480, 0, 0})
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
