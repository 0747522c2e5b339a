// The shadow twin's tick (issue 18): one mirrored tick through shadow::Shadow::onTick (the
// observer's MuJoCo step, the F/T input, the residuals and the alarm tests). It must keep up
// with the arm's 1 kHz on one core: well below 1000 us.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>
#include <vector>

#include "exam_window.hpp"
#include "remedi/hal/mirror.hpp"
#include "remedi/scenarios/runner.hpp"
#include "remedi/shadow/shadow.hpp"
#include "remedi/shadow/shadow_run.hpp"

using namespace remedi;

namespace {

// The mirror without a socket, keeping every tick it would send.
class CaptureMirror : public hal::MirrorJointsController {
 public:
  hal::HalStatus read(hal::JointsState& s) override {
    const hal::HalStatus st = MirrorJointsController::read(s);
    tick_.state = s;
    tick_.read_status = st;
    return st;
  }
  hal::HalStatus write(const hal::JointsCommand& c) override {
    const hal::HalStatus st = MirrorJointsController::write(c);
    tick_.command = c;
    tick_.write_status = st;
    tick_.tick = ticks.size();
    tick_.t = static_cast<double>(tick_.tick) * kTickPeriod_s;
    ticks.push_back(tick_);
    return st;
  }
  std::vector<hal::mirror::TickInfo> ticks;

 private:
  hal::mirror::TickInfo tick_;
};

struct Recording {
  scenarios::Scenario sc;
  std::vector<hal::mirror::TickInfo> ticks;
};

const Recording& recording() {
  static const Recording r = [] {
    Recording rec;
    scenarios::LoadOptions load;
    load.root = bench::projectRoot();
    rec.sc = scenarios::loadScenario(bench::projectRoot() + "/scenarios/shadow_nominal.yaml", load);
    CaptureMirror capture;
    scenarios::RunOptions options;
    options.out_dir = (std::filesystem::temp_directory_path() / "remedi_bench_shadow").string();
    options.mirror = &capture;
    options.log_thread = scenarios::LogThread::kCaller;
    scenarios::runScenario(rec.sc, options);
    rec.ticks = std::move(capture.ticks);
    return rec;
  }();
  return r;
}

}  // namespace

// One shadow tick, observing (the free-space sweeps of shadow_nominal.yaml, after settling).
static void BM_ShadowTick(benchmark::State& state) {
  const Recording& rec = recording();
  auto make = [&] { return std::make_unique<shadow::Shadow>(shadow::configFromScenario(rec.sc)); };
  std::unique_ptr<shadow::Shadow> s = make();
  shadow::Residuals row;
  std::size_t k = 0;
  for (auto _ : state) {
    if (k == rec.ticks.size()) {
      state.PauseTiming();
      s = make();
      k = 0;
      state.ResumeTiming();
    }
    s->onTick(rec.ticks[k++], row);
    benchmark::DoNotOptimize(row);
  }
  state.counters["us_per_tick"] = benchmark::Counter(
      static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert, benchmark::Counter::kIs1000);
  state.counters["alarms"] = static_cast<double>(s->alarmCount());
}
BENCHMARK(BM_ShadowTick)->Unit(benchmark::kMicrosecond);

namespace {

// A board that does nothing: the mirror's own cost.
class NullBoard : public hal::JointsController {
 public:
  hal::HalStatus configure() override { return hal::HalStatus::kOk; }
  hal::HalStatus activate() override { return hal::HalStatus::kOk; }
  hal::HalStatus deactivate() override { return hal::HalStatus::kOk; }
  hal::HalStatus read(hal::JointsState&) override { return hal::HalStatus::kOk; }
  hal::HalStatus write(const hal::JointsCommand&) override { return hal::HalStatus::kOk; }
};

}  // namespace

// What --mirror adds to one tick: read() and write() forwarded, the datagram encoded and
// handed to the kernel (a loopback port nobody listens on).
static void BM_MirrorTick(benchmark::State& state) {
  NullBoard board;
  hal::MirrorJointsController mirror;
  mirror.setInner(board);
  hal::UdpSocket probe;
  std::string error;
  hal::UdpAddress local;
  local.ipv4 = 0x7F000001;
  probe.open(local, error);
  const hal::UdpAddress to = probe.localAddress();
  probe.close();
  mirror.open(to, hal::mirror::StartInfo{}, error);
  mirror.configure();
  mirror.activate();
  hal::JointsState s;
  hal::JointsCommand c;
  for (auto _ : state) {
    mirror.read(s);
    mirror.write(c);
    c.sequence += 1;
  }
  state.counters["send_errors"] = static_cast<double>(mirror.stats().send_errors);
}
BENCHMARK(BM_MirrorTick)->Unit(benchmark::kMicrosecond);
