// remedi run: runs a scenario (docs/scenarios.md) on the simulated arm, or with
// --hal udp://HOST:PORT against a JointsController board over UDP (a real one, or
// `remedi emulate`), and writes log.csv, summary.json and the resolved scenario.yaml.
// Exit 0 when every expectation holds, 1 when one fails (or the run is interrupted, the
// simulation diverged, or a lockstep run's board missed an answer: summary.json
// hal_lockstep_broken), 2 on invalid input (a bad --hal, a board that does not answer, an
// output folder another run holds: nothing is run), 3 when an output could not be written
// whole (disk full, ffmpeg died: the message says what was lost).
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <charconv>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "remedi/controller/tick.hpp"
#include "remedi/hal/link_key.hpp"
#include "remedi/hal/master_link.hpp"
#include "remedi/hal/mirror.hpp"
#include "remedi/hal/realtime.hpp"
#include "remedi/hal/udp_joints_controller.hpp"
#include "remedi/hal/udp_socket.hpp"
#include "remedi/scenarios/output_files.hpp"
#include "remedi/scenarios/runner.hpp"
#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/yaml_util.hpp"
#include "report_command.hpp"

namespace remedi::app {
namespace {

struct RunCliOptions {
  std::string scenario;
  std::string out;
  std::string seed;  // parsed by parseSeed(): CLI11 would wrap -1 and saturate 2^64
  std::vector<std::string> sets;
  bool realtime = false;
  bool quiet = false;
  int decimate = 0;
  std::string hal;
  std::string hal_key;                      // --hal-key FILE
  int hal_max_missed = 0;                   // --hal-max-missed N (0: the default)
  std::string hal_plant_events = "refuse";  // --hal-plant-events refuse|board
  int rt_priority = 80;                     // --realtime: SCHED_FIFO priority, 0 = none
  int cpu = -1;                             // --realtime: CPU to pin the loop to
  bool no_mlock = false;
  CLI::Option* seed_option = nullptr;
  CLI::Option* decimate_option = nullptr;
  std::string video;
  std::string camera = "overview";
  std::string size = "1280x720";
  int fps = 30;
  std::string master_listen;        // --master-listen udp://HOST:PORT (issue 17)
  std::string key;                  // --key FILE: the master link's pre-shared key
  std::string log_thread = "auto";  // --log-thread auto|on|off
  std::string mirror;               // --mirror udp://HOST:PORT: a shadow (issue 18)
};

std::atomic<bool> g_stop{false};
extern "C" void onInterrupt(int) {
  g_stop.store(true);
}

// SIGINT and SIGTERM end the run cleanly (the loop sees g_stop, the outputs are finished);
// SIGPIPE is ignored, so that a closed stdout or stderr cannot kill the run before its
// summary is written (the write fails with EPIPE instead).
class RunSignals {
 public:
  RunSignals() {
    int_ = std::signal(SIGINT, onInterrupt);
    term_ = std::signal(SIGTERM, onInterrupt);
    pipe_ = std::signal(SIGPIPE, SIG_IGN);
  }
  ~RunSignals() {
    std::signal(SIGINT, int_);
    std::signal(SIGTERM, term_);
    std::signal(SIGPIPE, pipe_);
  }
  RunSignals(const RunSignals&) = delete;
  RunSignals& operator=(const RunSignals&) = delete;

 private:
  void (*int_)(int) = SIG_DFL;
  void (*term_)(int) = SIG_DFL;
  void (*pipe_)(int) = SIG_DFL;
};

// A one-line progress bar on a terminal, redrawn at most every 100 ms of wall time. It
// formats into a stack buffer: it runs inside the loop, between ticks.
class ProgressBar {
 public:
  void operator()(double t, double duration, double wall) {
    if (wall - last_wall_ < 0.1 && t < duration) return;
    last_wall_ = wall;
    constexpr int kWidth = 30;
    const int filled = duration > 0 ? static_cast<int>(kWidth * t / duration) : kWidth;
    char bar[kWidth + 1];
    for (int i = 0; i < kWidth; ++i) bar[i] = i < filled ? '#' : '.';
    bar[kWidth] = '\0';
    const double rtf = wall > 0 ? t / wall : 0.0;
    std::fprintf(stderr, "\r[%s] %7.2f / %.2f s  %6.1fx real time", bar, t, duration, rtf);
    std::fflush(stderr);
    drawn_ = true;
  }
  void clear() const {
    if (drawn_) std::fprintf(stderr, "\r\033[K");
  }

 private:
  double last_wall_ = -1.0;
  bool drawn_ = false;
};

// A lockstep run against `remedi emulate` (no --realtime): each read() waits for the state
// echoing the command just sent, as long as the board needs, so the log equals the
// in-process run; only a board that has not answered within this bound breaks the lockstep
// (the run then fails). With --realtime the read never blocks (a real board answers within
// its period) and the state timeout applies.
constexpr int kLockstepTimeoutMs = 2000;

// Link supervision of a real-time run over UDP (--hal ... --realtime): the consecutive
// ticks without a state the link and the monitoring allow, like libfranka's bound on
// missed packets. The board holds the arm after N1 = 10 ms without a command and brakes it
// after N2 = 100 ms; this bound stays below N2 (docs/jointscontroller-protocol.md §9).
constexpr int kRealtimeMaxMissedStates = 50;

// "--hal udp://HOST:PORT" into the client's configuration; false with `error` otherwise.
bool parseHalUrl(const std::string& url, hal::UdpJointsControllerConfig& config,
                 std::string& error) {
  const std::string scheme = "udp://";
  if (url.rfind(scheme, 0) != 0) {
    error =
        "--hal: expected udp://HOST:PORT (the JointsController board, e.g. "
        "udp://127.0.0.1:5005 for `remedi emulate`), got '" +
        url + "'";
    return false;
  }
  std::string host;
  std::uint16_t port = 0;
  if (!hal::parseHostPort(std::string_view(url).substr(scheme.size()), "--hal " + url, host, port,
                          error, false)) {
    error += " (after udp://)";
    return false;
  }
  config.board_host = host;
  config.board_port = port;
  return true;
}

std::string valueText(double v, const std::string& unit) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return std::string(buf) + (unit.empty() ? "" : " " + unit);
}

}  // namespace

void parseSize(const std::string& text, int& width, int& height) {
  int w = 0, h = 0;
  char x = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || x != 'x' || w < 16 ||
      h < 16 || w % 2 || h % 2) {
    throw scenarios::InputError("--size: expected WxH with even sizes of at least 16 px, got '" +
                                text + "'");
  }
  width = w;
  height = h;
}

std::uint64_t parseSeed(const std::string& text) {
  std::uint64_t v = 0;
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, v);
  if (text.empty() || !std::isdigit(static_cast<unsigned char>(text[0])) || r.ec != std::errc() ||
      r.ptr != end) {
    throw scenarios::InputError("--seed: expected a decimal whole number in [0, " +
                                std::to_string(UINT64_MAX) + "], got '" + text + "'");
  }
  return v;
}

namespace {

void report(const scenarios::Scenario& sc, const scenarios::RunResult& r, const std::string& dir,
            bool quiet) {
  int passed = 0;
  for (const auto& e : r.expectations) passed += e.passed;
  for (const auto& e : r.expectations) {
    const std::string limit = !e.text ? valueText(e.limit, e.unit) : "'" + e.text_limit + "'";
    const std::string line = std::string(e.passed ? "  ok    " : "  FAIL  ") + e.name + ": " +
                             valueText(e.value, e.unit) + " (limit " + limit + ")" +
                             (e.detail.empty() ? "" : ", " + e.detail);
    if (!e.passed)
      std::cerr << "remedi: expectation failed: " << e.name << ": " << valueText(e.value, e.unit)
                << " (limit " << limit << ")\n";
    if (!quiet) std::cout << line << "\n";
  }
  if (r.lockstep_broken) {
    std::cerr << "remedi: lockstep broken at t = " << r.metrics.first_hal_error_s
              << " s: " << r.lockstep_error
              << "; from there on the log is not the in-process run's, so the run fails "
                 "(summary.json hal_lockstep_broken)\n";
  } else if (r.metrics.hal_errors > 0) {
    // Not a verdict (a fault scenario silences the board on purpose), but never silent:
    // a joint-level run has no monitoring to react to a board that stopped answering.
    std::cerr << "remedi: warning: " << r.metrics.hal_errors
              << " ticks with JointsController errors, the first at t = "
              << r.metrics.first_hal_error_s << " s (summary.json metrics.hal_errors"
              << (r.has_link ? ", link" : "") << ")\n";
  }
  if (r.interrupted) {
    std::cerr << "remedi: interrupted at t = " << r.sim_time_s << " s; expectations not judged\n";
  }
  if (r.divergence.kind != scenarios::PlantSide::Divergence::kNone) {
    std::cerr << "remedi: the simulation diverged at t = " << valueText(r.divergence.t_s, "s")
              << " (" << scenarios::toString(r.divergence.kind) << "): " << r.divergence.message
              << "; the run fails (summary.json divergence)\n";
  }
  for (const std::string& e : r.output_errors) std::cerr << "remedi: output lost: " << e << "\n";
  if (quiet) return;
  char head[512];
  std::snprintf(head, sizeof head,
                "%s: %s (%d/%zu expectations), %.3f s simulated in %.3f s (%.1fx real time)",
                sc.name.c_str(), r.passed ? "passed" : "FAILED", passed, r.expectations.size(),
                r.sim_time_s, r.wall_time_s, r.realtime_factor);
  std::cout << head << "\noutputs in " << dir << "\n";
  if (r.has_master_link) {
    const hal::mlink::Stats& s = r.master_link.stats;
    std::snprintf(head, sizeof head,
                  "master link: %llu received, %llu accepted, rejected %llu auth %llu replay %llu "
                  "malformed %llu foreign, %llu lost, %llu late, rtt p50 %.2f ms, p99 %.2f ms, "
                  "max %.2f ms",
                  static_cast<unsigned long long>(s.received),
                  static_cast<unsigned long long>(s.accepted),
                  static_cast<unsigned long long>(s.rejected.auth),
                  static_cast<unsigned long long>(s.rejected.replay),
                  static_cast<unsigned long long>(s.rejected.malformed),
                  static_cast<unsigned long long>(s.rejected.foreign),
                  static_cast<unsigned long long>(r.master_link.lost),
                  static_cast<unsigned long long>(s.late), 1e3 * s.rtt.percentileSeconds(0.5),
                  1e3 * s.rtt.percentileSeconds(0.99), 1e3 * s.rtt.maxSeconds());
    std::cout << head << "\n";
  }
  if (r.has_link) {
    std::snprintf(head, sizeof head,
                  "link: %llu sent, %llu accepted, %llu lost, %llu late, rtt p50 %.0f us, p99 "
                  "%.0f us, max %.0f us",
                  static_cast<unsigned long long>(r.link.sent),
                  static_cast<unsigned long long>(r.link.accepted),
                  static_cast<unsigned long long>(r.link.lost),
                  static_cast<unsigned long long>(r.link.late),
                  1e6 * r.link.rtt.percentileSeconds(0.5), 1e6 * r.link.rtt.percentileSeconds(0.99),
                  1e6 * r.link.rtt.maxSeconds());
    std::cout << head << "\n";
  }
}

}  // namespace

void addRunCommand(CLI::App& app, const GlobalOptions& global, Runner& selected) {
  auto opt = std::make_shared<RunCliOptions>();
  auto* cmd = app.add_subcommand(
      "run", "run a scenario on the simulated arm: DIR/log.csv, summary.json, scenario.yaml");
  cmd->add_option("scenario", opt->scenario, "scenario file (YAML; see docs/scenarios.md)")
      ->required();
  cmd->add_option("--out", opt->out, "output folder (default: <root>/renders/<scenario name>/)");
  opt->seed_option =
      cmd->add_option("--seed", opt->seed,
                      "seed of the sensor noise, a decimal in [0, 2^64-1] (overrides the file's)");
  cmd->add_option("--set", opt->sets,
                  "override KEY=VALUE in the scenario (e.g. duration=2, firmware.kp_position=20); "
                  "repeatable")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_flag("--realtime", opt->realtime, "pace the run to the wall clock (1 ms per tick)");
  cmd->add_option("--log-thread", opt->log_thread,
                  "format log.csv on a writer thread: auto (when the run may use two CPUs), "
                  "on, off (on the tick's thread; what sweeps ask: their runs fill the CPUs)")
      ->check(CLI::IsMember({"auto", "on", "off"}))
      ->capture_default_str();
  cmd->add_flag("--quiet", opt->quiet, "no progress bar and no report (failures still on stderr)");
  opt->decimate_option =
      cmd->add_option("--decimate", opt->decimate, "log every N-th tick (default: the file's, 1)")
          ->check(CLI::PositiveNumber);
  cmd->add_option("--hal", opt->hal,
                  "run against a JointsController board over UDP instead of the simulated arm: "
                  "udp://HOST:PORT (a real board, or `remedi emulate`)");
  cmd->add_option("--hal-key", opt->hal_key,
                  "with --hal: the board link's pre-shared key file (64 hex digits, mode 600): "
                  "every datagram carries a MAC");
  cmd->add_option("--hal-plant-events", opt->hal_plant_events,
                  "with --hal: the plant-side events (input, push, tool, fault, world): "
                  "`refuse` (exit 2: no plant behind the link) or `board` (the board runs "
                  "them: `remedi emulate --scenario` of the same file; the run keeps their PC "
                  "parts)")
      ->check(CLI::IsMember({"refuse", "board"}))
      ->capture_default_str();
  cmd->add_option("--hal-max-missed", opt->hal_max_missed,
                  "with --hal: consecutive ticks without a state before the link fails (and "
                  "the monitoring's board_timeout_ticks for this run); default: 50 with "
                  "--realtime, the scenario's board_timeout_ticks without")
      ->check(CLI::Range(1, 90));
  cmd->add_option("--rt-priority", opt->rt_priority,
                  "with --realtime: SCHED_FIFO priority when permitted (0: no SCHED_FIFO)")
      ->capture_default_str()
      ->check(CLI::Range(0, 99));
  cmd->add_option("--cpu", opt->cpu, "with --realtime: pin the loop to this CPU (-1: no pinning)")
      ->capture_default_str();
  cmd->add_flag("--no-mlock", opt->no_mlock, "with --realtime: do not lock the memory (mlockall)");
  cmd->add_option("--video", opt->video, "also record an H.264 MP4 of the run to this file");
  cmd->add_option("--camera", opt->camera,
                  "video camera: overview, side, probe_closeup or probe_track")
      ->capture_default_str();
  cmd->add_option("--size", opt->size, "video size WxH [px]")->capture_default_str();
  cmd->add_option("--fps", opt->fps, "video frame rate [1/s]")
      ->capture_default_str()
      ->check(CLI::Range(1, 120));
  cmd->add_option("--mirror", opt->mirror,
                  "send every tick's command and state to a shadow (`remedi shadow`), "
                  "udp://HOST:PORT (docs/mirror-protocol.md); never blocks the run");
  cmd->add_option("--master-listen", opt->master_listen,
                  "take the master samples from the doctor's station over the network "
                  "(`remedi master ... --connect`): udp://HOST:PORT; needs --realtime and --key "
                  "(docs/master-link-protocol.md)");
  cmd->add_option("--key", opt->key,
                  "with --master-listen: the master link's pre-shared key file (remedi keygen)");
  addNoReportFlag(*cmd);
  cmd->callback([&global, &selected, opt] {
    selected = [&global, opt]() -> int {
      if (!opt->master_listen.empty() && !opt->realtime) {
        throw scenarios::InputError(
            "--master-listen: expected --realtime (a run with the doctor on the network cannot "
            "be faster than the wall clock), got a run as fast as it goes");
      }
      if (!opt->master_listen.empty() && opt->key.empty()) {
        throw scenarios::InputError(
            "--master-listen: expected --key FILE (the master link's pre-shared key, made by "
            "`remedi keygen --out FILE`), got none");
      }
      if (opt->master_listen.empty() && !opt->key.empty()) {
        throw scenarios::InputError(
            "--key: expected --master-listen udp://HOST:PORT (the master link), got none");
      }
      hal::UdpJointsControllerConfig udp;
      if (!opt->hal.empty()) {
        std::string error;
        if (!parseHalUrl(opt->hal, udp, error)) throw scenarios::InputError(error);
        udp.receive_wait_us = 0;
        udp.lockstep_timeout_ms = opt->realtime ? 0 : kLockstepTimeoutMs;
        if (!opt->hal_key.empty()) {
          hal::LinkKey key;
          if (!hal::loadLinkKey(opt->hal_key, key, error)) {
            throw scenarios::InputError("--hal-key " + error);
          }
          udp.key = key;
        }
      } else if (!opt->hal_key.empty() || opt->hal_max_missed > 0) {
        throw scenarios::InputError(
            std::string(opt->hal_key.empty() ? "--hal-max-missed" : "--hal-key") +
            ": expected --hal udp://HOST:PORT (a board link), got the simulated arm");
      }
      if (opt->hal.empty() && opt->hal_plant_events != "refuse") {
        throw scenarios::InputError(
            "--hal-plant-events: expected --hal udp://HOST:PORT (a board link), got the "
            "simulated arm (which runs the plant-side events itself)");
      }
      scenarios::LoadOptions load;
      load.root = global.root;
      load.sets = opt->sets;
      // Link supervision: the link and the monitoring allow the board the same silence.
      // --hal-max-missed wins; the real-time default gives way to a --set of the timeout.
      bool timeout_set = false;
      for (const std::string& set : opt->sets) {
        timeout_set =
            timeout_set || set.rfind("controller.monitoring.board_timeout_ticks=", 0) == 0;
      }
      const int max_missed = opt->hal_max_missed > 0 ? opt->hal_max_missed
                             : (!opt->hal.empty() && opt->realtime && !timeout_set)
                                 ? kRealtimeMaxMissedStates
                                 : 0;
      if (max_missed > 0) {
        load.sets.push_back("controller.monitoring.board_timeout_ticks=" +
                            std::to_string(max_missed));
      }
      if (opt->seed_option->count()) load.seed = parseSeed(opt->seed);
      int width = 0, height = 0;
      parseSize(opt->size, width, height);  // checked even without --video
      if (opt->decimate_option->count()) load.decimate = opt->decimate;
      const scenarios::Scenario sc = scenarios::loadScenario(opt->scenario, load);
      const std::string dir = opt->out.empty() ? global.root + "/renders/" + sc.name : opt->out;
      // The link's state timeout is the monitoring's board timeout (10 ticks by default): a
      // scenario that allows the board a longer silence allows it on the link too.
      const auto board_timeout = kTickPeriod * sc.controller.monitoring.board_timeout_ticks;
      udp.state_timeout_ms =
          static_cast<int>(std::chrono::ceil<std::chrono::milliseconds>(board_timeout).count());

      scenarios::RunOptions run;
      run.out_dir = dir;
      run.log_thread = opt->log_thread == "on"    ? scenarios::LogThread::kWriter
                       : opt->log_thread == "off" ? scenarios::LogThread::kCaller
                                                  : scenarios::LogThread::kAuto;
      // The doctor's station over the network (issue 17): the link is up before the loop.
      std::unique_ptr<hal::mlink::MasterLinkArm> master_link;
      if (!opt->master_listen.empty()) {
        if (!sc.master.enabled) {
          throw scenarios::InputError(
              "--master-listen: expected a scenario with a master: "
              "section, got " +
              opt->scenario + " without one");
        }
        hal::mlink::ArmConfig link;
        std::string error;
        if (!hal::mlink::parseUdpUrl(opt->master_listen, "--master-listen", link.listen, error,
                                     true)) {
          throw scenarios::InputError(error);
        }
        if (!hal::loadLinkKey(opt->key, link.key, error)) {
          throw scenarios::InputError("--key " + error);
        }
        link.mode = sc.master.channel.mode;
        master_link = std::make_unique<hal::mlink::MasterLinkArm>();
        if (!master_link->open(link, error)) {
          throw scenarios::InputError("--master-listen " + opt->master_listen + ": " + error);
        }
        std::cerr << "remedi run: master link listening on port "
                  << master_link->localAddress().port << "\n";
        run.master_link = master_link.get();
      }
      if (!opt->video.empty()) {
        if (!opt->hal.empty()) {
          throw scenarios::InputError("--video: expected the simulated arm, got --hal " + opt->hal +
                                      " (a real board has no scene to render)");
        }
        scenarios::VideoRecordOptions v;
        v.path = opt->video;
        v.camera = opt->camera;
        parseSize(opt->size, v.width, v.height);
        v.fps = opt->fps;
        run.video = v;
      }
      // The mirror to a shadow (issue 18): non-blocking, its errors counted, never thrown.
      hal::MirrorJointsController mirror;
      if (!opt->mirror.empty()) {
        hal::UdpAddress to;
        std::string error;
        if (!hal::mlink::parseUdpUrl(opt->mirror, "--mirror", to, error)) {
          throw scenarios::InputError(error);
        }
        hal::mirror::StartInfo start;
        start.dt = kTickPeriod_s;
        start.seed = sc.seed;
        start.scenario_hash = hal::mirror::fnv1a64(scenarios::resolvedScenarioYaml(sc));
        start.run_id = start.scenario_hash ^ (sc.seed * 0x9E3779B97F4A7C15ull) ^
                       static_cast<std::uint64_t>(::getpid());
        for (std::size_t i = 0; i < sc.name.size() && i + 1 < start.name.size(); ++i) {
          start.name[i] = sc.name[i];
        }
        if (!mirror.open(to, start, error)) {
          throw scenarios::InputError("--mirror " + opt->mirror + ": " + error);
        }
        run.mirror = &mirror;
      }
      run.realtime = opt->realtime;
      hal::PeriodicPacer pacer;  // one tick, kTickPeriod
      if (opt->realtime) {
        hal::RealtimeOptions rt;
        rt.fifo_priority = opt->rt_priority;
        rt.lock_memory = !opt->no_mlock;
        rt.cpu = opt->cpu;
        pacer.setPolicy(hal::applyRealtimePolicy(rt));
        run.pacer = &pacer;
      }
      run.stop = &g_stop;
      auto bar = std::make_shared<ProgressBar>();
      if (!opt->quiet && ::isatty(STDERR_FILENO)) {
        run.progress = [bar](double t, double d, double w) { (*bar)(t, d, w); };
      }
      scenarios::RunResult r;
      auto signals = std::make_unique<RunSignals>();
      if (opt->hal.empty()) {
        r = scenarios::runScenario(sc, run);
      } else {
        hal::UdpJointsController board(udp);
        run.link_stats = &board.stats();
        run.lockstep = !opt->realtime;
        run.plant_events_on_board = opt->hal_plant_events == "board";
        run.hal_error_text = [&board] { return std::string(board.lastError()); };
        // No plant behind a UDP board: plant-side events are an InputError here. The loop
        // brings the board up and down (runLoop), on every exit path.
        try {
          r = scenarios::runScenario(sc, board, nullptr, run);
        } catch (const scenarios::BoardError& e) {
          // configure()/activate() failed: the board is not there (nothing was written).
          throw scenarios::InputError("--hal " + opt->hal + ": " + e.what() + ": " +
                                      std::string(board.lastError()));
        }
      }
      if (master_link) master_link->close();  // a bye: the station ends too
      signals.reset();
      bar->clear();
      report(sc, r, dir, opt->quiet);
      const bool report_ok = writeRunReport(global, dir, opt->quiet);  // DIR/report.html
      if (!r.output_errors.empty() || !report_ok) return kExitIoError;
      return r.passed ? kExitOk : kExitFailed;
    };
  });
}

}  // namespace remedi::app
