// The 1 kHz tick and its parts, in a window of the abdominal examination with the probe on
// the abdomen (t = 20 .. 25 s: remote examination, about 9 N on the skin, the probe sweeping).
// Each benchmark runs exactly the window's 5000 ticks, so that they all see the same ticks;
// scripts/bench.sh runs them pinned to one core and prints the ratios.
//   BM_BareStep     the plant alone: the window's steps replayed from its first state with
//                   the torques and tissue forces the run applied (sim::Plant::step, no hook)
//   BM_BareMjStep   the same through mj_step directly (what Plant::step adds is visible)
//   BM_FullTick     the whole tick (read, events, teleoperation, ArmController, board and
//                   plant, log row, expectations, metrics), log: 1 with every row written to
//                   log.csv, 0 with none, 2 every row formatted on the log's writer thread
//                   (CPU time is the process's: both threads count)
//   BM_TickStages   the whole tick split by clock reads at the seam (counters: medians over
//                   the ticks [us], wall time)
//   BM_ControllerTick  ArmController::step alone on the states the window's PC side read and
//                   the master messages it got (same_commands: 1 when it commanded what the
//                   run commanded, every tick)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <ctime>

#include "exam_window.hpp"
#include "remedi/hal/arm_bridge.hpp"

using namespace remedi;
using remedi::bench::ExamWindow;

namespace {
// CPU time of the calling thread [us] (the tick's, without a log writer thread's).
double threadCpuMicros() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * double(ts.tv_sec) + 1e-3 * double(ts.tv_nsec);
}

constexpr double kWindowStart = 20.0;  // [s]
constexpr int kWindowTicks = 5000;

// The window's plant inputs and its first and last states, recorded once per process.
struct Recording {
  bench::PlantState first, last;
  std::vector<bench::StepInputs> inputs;
  std::array<double, 2> skin_height0{};
  std::vector<double> frictionloss, damping;  // brakes as they were in the window
  int probe_body = -1, abdomen = -1, chest = -1;
};

const Recording& recording() {
  static const Recording r = [] {
    Recording rec;
    ExamWindow w(kWindowStart);
    const mjModel* m = w.plant().model();
    rec.first.save(m, w.plant().data());
    rec.abdomen = w.plant().id(mjOBJ_GEOM, "abdomen");
    rec.chest = w.plant().id(mjOBJ_GEOM, "chest");
    rec.probe_body = w.plant().id(mjOBJ_BODY, "probe");
    rec.skin_height0 = {m->geom_size[3 * rec.abdomen + 2], m->geom_size[3 * rec.chest + 2]};
    rec.frictionloss.assign(m->dof_frictionloss, m->dof_frictionloss + m->nv);
    rec.damping.assign(m->dof_damping, m->dof_damping + m->nv);
    w.record(true);
    for (int k = 0; k < kWindowTicks; ++k) w.tick();
    rec.last.save(m, w.plant().data());
    rec.inputs = w.inputs();
    return rec;
  }();
  return r;
}

// A fresh plant set up as the window's: brakes, then the first state.
struct Replay {
  sim::Plant plant{bench::projectRoot() + "/models/remedi_scene.xml"};
  const Recording& rec = recording();
  Replay() {
    const mjModel* m = plant.model();
    for (int i = 0; i < m->nv; ++i) {
      m->dof_frictionloss[i] = rec.frictionloss[static_cast<std::size_t>(i)];
      m->dof_damping[i] = rec.damping[static_cast<std::size_t>(i)];
    }
    restart();
  }
  void restart() { rec.first.restore(plant.model(), plant.data()); }
  // Step i's inputs; the skin's breathing height is the one of step i - 1 (the tissue hook
  // sets it after the collision stage of its own step).
  void apply(int i) {
    const mjModel* m = plant.model();
    mjData* d = plant.data();
    const bench::StepInputs& in = rec.inputs[static_cast<std::size_t>(i)];
    for (int j = 0; j < kNumJoints; ++j) d->ctrl[j] = in.ctrl[static_cast<std::size_t>(j)];
    std::memcpy(d->xfrc_applied + 6 * rec.probe_body, in.xfrc_probe.data(), 6 * sizeof(double));
    const std::array<double, 2>& h =
        i > 0 ? rec.inputs[static_cast<std::size_t>(i - 1)].skin_height : rec.skin_height0;
    const int geoms[2] = {rec.abdomen, rec.chest};
    for (int g = 0; g < 2; ++g) {
      double* size = m->geom_size + 3 * geoms[g];
      size[2] = h[static_cast<std::size_t>(g)];
      m->geom_rbound[geoms[g]] = std::max({size[0], size[1], size[2]});
    }
  }
  // 1 when the replayed state equals the run's, bit for bit.
  double exact() const {
    bench::PlantState now;
    now.save(plant.model(), plant.data());
    return now.qpos == rec.last.qpos && now.qvel == rec.last.qvel ? 1.0 : 0.0;
  }
};

template <bool kThroughPlant>
void bareStep(benchmark::State& state) {
  Replay replay;
  int i = 0;
  double exact = 1.0;
  for (auto _ : state) {
    if (i == kWindowTicks) {
      exact = std::min(exact, replay.exact());
      replay.restart();
      i = 0;
    }
    replay.apply(i++);
    if constexpr (kThroughPlant) {
      replay.plant.step();
    } else {
      mj_step(replay.plant.model(), replay.plant.data());
    }
  }
  if (i == kWindowTicks) exact = std::min(exact, replay.exact());
  state.counters["replay_exact"] = exact;
  state.counters["ncon_last"] = replay.plant.data()->ncon;
}
}  // namespace

static void BM_BareStep(benchmark::State& state) {
  bareStep<true>(state);
}
BENCHMARK(BM_BareStep)->Iterations(kWindowTicks)->Unit(benchmark::kMicrosecond);

static void BM_BareMjStep(benchmark::State& state) {
  bareStep<false>(state);
}
BENCHMARK(BM_BareMjStep)->Iterations(kWindowTicks)->Unit(benchmark::kMicrosecond);

static void BM_FullTick(benchmark::State& state) {
  // log: 0 no rows, 1 every row formatted on the tick's thread, 2 every row formatted on the
  // log's writer thread (on one core it competes with the tick; on two it runs beside it).
  const auto log = state.range(0);
  ExamWindow w(kWindowStart, log != 0 ? 1 : 0,
               log == 2 ? scenarios::LogThread::kWriter : scenarios::LogThread::kCaller);
  const double cpu0 = threadCpuMicros();
  for (auto _ : state) w.tick();
  state.counters["tick_thread_us"] =
      (threadCpuMicros() - cpu0) /
      double(std::max<benchmark::IterationCount>(state.iterations(), 1));
  state.counters["sim_s_per_cpu_s"] =
      benchmark::Counter(0.001 * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_FullTick)
    ->ArgName("log")
    ->Arg(1)
    ->Arg(0)
    ->Iterations(kWindowTicks)
    ->Unit(benchmark::kMicrosecond);
// The writer thread's CPU time counts too (CPU column: both threads' work); the wall time is
// what the run waits for.
BENCHMARK(BM_FullTick)
    ->ArgName("log")
    ->Arg(2)
    ->Iterations(kWindowTicks)
    ->MeasureProcessCPUTime()
    ->Unit(benchmark::kMicrosecond);

static void BM_TickStages(benchmark::State& state) {
  ExamWindow w(kWindowStart);
  w.timeStages(true);
  for (auto _ : state) w.tick();
  const bench::TickStages& s = w.stages();
  auto median = [](std::vector<std::int64_t> v) {
    if (v.empty()) return 0.0;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
    return 1e-3 * double(v[v.size() / 2]);
  };
  state.counters["read_us"] = median(s.read);
  state.counters["pc_us"] = median(s.pc);
  state.counters["board_us"] = median(s.board);
  state.counters["after_us"] = median(s.after);
}
BENCHMARK(BM_TickStages)->Iterations(kWindowTicks)->Unit(benchmark::kMicrosecond);

static void BM_ControllerTick(benchmark::State& state) {
  ExamWindow w(kWindowStart);
  ArmController controller = w.arm().controller();  // as it was at the window's start
  const std::int64_t k0 = w.nextTick();
  w.record(true);
  for (int k = 0; k < kWindowTicks; ++k) w.tick();
  // The run's inputs of each tick: the state read and the master messages that arrived (the
  // doctor's hand moves the reference; without them the controller holds still and does
  // about half the work). Then the copy commands what the run commanded, bit for bit.
  ArmFeedback fb;
  std::size_t i = 0;
  double exact = 1.0;
  for (auto _ : state) {
    hal::toArmFeedback(w.states()[i], w.statuses()[i], fb);
    const double t =
        static_cast<double>(k0 + static_cast<std::int64_t>(i)) * scenarios::kTickSeconds;
    const ArmOutputs& out = controller.step(t, fb, w.masters()[i]);
    benchmark::DoNotOptimize(out.q_sd.data());
    if (out.q_sd != w.commands()[i].q_sd) exact = 0.0;
    ++i;
  }
  state.counters["same_commands"] = exact;
}
BENCHMARK(BM_ControllerTick)->Iterations(kWindowTicks)->Unit(benchmark::kMicrosecond);

// One log.csv row formatted and buffered (CsvLogWriter::write), on the window's rows; the
// file is /dev/null, so that the disk does not count.
static void BM_LogRow(benchmark::State& state) {
  std::vector<scenarios::LogRow> rows;
  {
    ExamWindow w(kWindowStart, 0);
    for (int k = 0; k < kWindowTicks; ++k) {
      w.tick();
      rows.push_back(w.lastRow());
    }
  }
  scenarios::CsvLogWriter csv("/dev/null");
  std::size_t i = 0;
  // median_us: the median over batches of 100 rows of a batch's time per row (wall time, two
  // clock reads per batch), steadier than the mean on a machine that others share.
  constexpr std::size_t kBatch = 100;
  std::vector<std::int64_t> batches;
  batches.reserve(rows.size() / kBatch + 1);
  auto batch_start = std::chrono::steady_clock::now();
  for (auto _ : state) {
    csv.write(rows[i]);
    if (++i % kBatch == 0) {
      const auto now = std::chrono::steady_clock::now();
      batches.push_back(
          std::chrono::duration_cast<std::chrono::nanoseconds>(now - batch_start).count());
      batch_start = now;
    }
    if (i == rows.size()) i = 0;
  }
  if (!batches.empty()) {
    std::nth_element(batches.begin(), batches.begin() + std::ptrdiff_t(batches.size() / 2),
                     batches.end());
    state.counters["median_us"] = 1e-3 * double(batches[batches.size() / 2]) / double(kBatch);
  }
}
BENCHMARK(BM_LogRow)->Iterations(kWindowTicks)->Unit(benchmark::kMicrosecond);
