// remedi emulate: serves the JointsController protocol (docs/jointscontroller-protocol.md)
// from the simulated board, so that `remedi run S.yaml --hal udp://HOST:PORT` and the real
// PC software can be tested on loopback. Prints a JSON report when it ends (and writes it
// to --stats FILE).
#include <atomic>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "remedi/hal/udp_socket.hpp"
#include "remedi/scenarios/runner_world.hpp"
#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/yaml_util.hpp"
#include "remedi/sim/board_emulator.hpp"
#include "remedi/sim/tissue.hpp"

namespace remedi::app {
namespace {

struct EmulateCliOptions {
  std::string listen = "127.0.0.1:5700";
  std::string scenario;
  bool lockstep = false;
  bool realtime = false;
  double duration = 0.0;
  double hold_after_ms = hal::BoardWatchdog::kDefaultHoldAfterMs;
  double brake_after_ms = hal::BoardWatchdog::kDefaultBrakeAfterMs;
  std::vector<std::string> withhold_states;  // "AT:N"
  std::string peer;                          // "HOST:PORT" (port 0: any port of HOST)
  std::string key;                           // key file
  std::string stats;                         // JSON written at exit
  bool once = false;
  int rt_priority = 80;
  int cpu = -1;
  bool no_mlock = false;
};

// "--withhold-states AT:N": the states of session periods AT .. AT+N-1 are not sent.
bool parseWithhold(const std::string& text, sim::EmulatorOptions::Withhold& w) {
  unsigned long long at = 0, count = 0;
  char colon = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%llu%c%llu%c", &at, &colon, &count, &rest) != 3 || colon != ':' ||
      at < 1 || count < 1 || text.find('-') != std::string::npos) {
    return false;
  }
  w.at = at;
  w.count = count;
  return true;
}

std::atomic<bool> g_stop_emulator{false};
extern "C" void onEmulatorSignal(int) {
  g_stop_emulator.store(true);
}

void printPort(std::uint16_t port, void*) {
  std::cerr << "remedi emulate: listening on port " << port << "\n";
}

// The scenario's plant-side timeline, before each board period (EmulatorOptions).
void beforePeriod(std::uint64_t period, void* timeline) {
  static_cast<scenarios::BoardTimeline*>(timeline)->beforePeriod(static_cast<std::int64_t>(period));
}

int runEmulator(const GlobalOptions& global, const EmulateCliOptions& o) {
  if (o.lockstep && o.realtime) {
    std::cerr << "remedi emulate: --lockstep and --realtime: expected one of them, got both\n";
    return kExitInvalidInput;
  }
  sim::EmulatorOptions options;
  options.lockstep = !o.realtime;
  std::string error;
  if (!hal::parseHostPort(o.listen, "--listen", options.endpoint.listen_host,
                          options.endpoint.listen_port, error, true)) {
    std::cerr << "remedi emulate: " << error << "\n";
    return kExitInvalidInput;
  }
  if (!(o.duration >= 0.0)) {
    std::cerr << "remedi emulate: --duration: expected seconds >= 0, got " << o.duration << "\n";
    return kExitInvalidInput;
  }
  options.duration_s = o.duration;
  options.once = o.once;
  if (!o.peer.empty() && !hal::parseHostPort(o.peer, "--peer", options.endpoint.peer_host,
                                             options.endpoint.peer_port, error, true)) {
    std::cerr << "remedi emulate: " << error << "\n";
    return kExitInvalidInput;
  }
  if (!o.key.empty()) {
    hal::LinkKey key;
    if (!hal::loadLinkKey(o.key, key, error)) {
      std::cerr << "remedi emulate: --key " << error << "\n";
      return kExitInvalidInput;
    }
    options.endpoint.key = key;
  }
  if (o.rt_priority < 0 || o.rt_priority > 99) {
    std::cerr << "remedi emulate: --rt-priority: expected 0 (no SCHED_FIFO) to 99, got "
              << o.rt_priority << "\n";
    return kExitInvalidInput;
  }
  options.realtime.fifo_priority = o.rt_priority;
  options.realtime.lock_memory = !o.no_mlock;
  options.realtime.cpu = o.cpu;
  options.hold_after_ms = o.hold_after_ms;
  options.brake_after_ms = o.brake_after_ms;
  for (const std::string& text : o.withhold_states) {
    sim::EmulatorOptions::Withhold w;
    if (!parseWithhold(text, w)) {
      std::cerr << "remedi emulate: --withhold-states: expected AT:N with AT >= 1 (the "
                   "session's period [ms]) and N >= 1 states, got '"
                << text << "'\n";
      return kExitInvalidInput;
    }
    options.withhold_states.push_back(w);
  }
  if (!(o.hold_after_ms > 0.0 && o.hold_after_ms <= o.brake_after_ms)) {
    std::cerr << "remedi emulate: --hold-after-ms/--brake-after-ms: expected 0 < hold <= brake, "
                 "got "
              << o.hold_after_ms << " and " << o.brake_after_ms << "\n";
    return kExitInvalidInput;
  }
  // The board's hardware and initial condition: from the scenario when one is given, so
  // that the emulated arm is the one the scenario would simulate in process.
  const std::string path =
      o.scenario.empty() ? global.root + "/scenarios/joint_hold.yaml" : o.scenario;
  scenarios::LoadOptions load;
  load.root = global.root;
  const scenarios::Scenario sc = scenarios::loadScenario(path, load);

  sim::installMujocoWarningHandler();
  sim::Plant plant = scenarios::makeScenePlant(sc);  // with the world events' obstacles
  sim::TissueContact tissue(plant, sc.patient);
  sim::SimJointsController board(plant, *sc.model, sc.firmware, sc.plant, sc.seed);
  board.reset(sc.q0, sc.initial != scenarios::InitialCondition::kPowerOff);
  // A scenario given: its plant-side events (input, push, tool, the board's and plant's
  // faults, world) run here, at the ticks the in-process run applies them; the PC's run
  // of the same file leaves them to the board (`remedi run --hal-plant-events board`).
  std::unique_ptr<scenarios::BoardTimeline> timeline;
  if (!o.scenario.empty()) {
    timeline = std::make_unique<scenarios::BoardTimeline>(sc, board, tissue);
    options.before_period = beforePeriod;
    options.period_user = timeline.get();
  }

  std::signal(SIGINT, onEmulatorSignal);
  std::signal(SIGTERM, onEmulatorSignal);
  options.stop = &g_stop_emulator;
  options.on_listening = printPort;
  if (options.endpoint.key) {
    std::cerr << "remedi emulate: key " << o.key
              << ": every datagram must carry its MAC (protocol version 2 only)\n";
  } else {
    std::cerr << "remedi emulate: no key (--key FILE): datagrams are not authenticated; a "
                 "session id and the peer's address protect the session (protocol versions 1 "
                 "and 2)\n";
  }
  sim::BoardEmulator emulator(board, options);
  const sim::EmulatorReport report = emulator.run();
  const std::string json = sim::emulatorReportJson(report, options.lockstep);
  std::cout << json << std::endl;
  if (!o.stats.empty()) {
    std::ofstream out(o.stats, std::ios::trunc);
    out << json << "\n";
    out.close();
    if (!out) {
      std::cerr << "remedi emulate: --stats " << o.stats << ": could not be written\n";
      return kExitIoError;
    }
  }
  if (!report.error.empty()) {
    std::cerr << "remedi emulate: " << report.error << "\n";
    return kExitInvalidInput;
  }
  return kExitOk;
}

}  // namespace

void addEmulateCommand(CLI::App& app, const GlobalOptions& global, Runner& selected) {
  auto o = std::make_shared<EmulateCliOptions>();
  auto* cmd = app.add_subcommand(
      "emulate", "serve the JointsController UDP protocol from the simulated board");
  cmd->add_option("--listen", o->listen, "HOST:PORT to bind (port 0: any free port)")
      ->capture_default_str();
  cmd->add_option("--scenario", o->scenario,
                  "take the plant, firmware and initial condition from this scenario, and run "
                  "its plant-side events (input, push, tool, fault, world) on the board side");
  cmd->add_flag("--lockstep", o->lockstep,
                "one board period per valid command: deterministic (the default)");
  cmd->add_flag("--realtime", o->realtime, "run 1 kHz on the wall clock; report its timing");
  cmd->add_option("--duration", o->duration, "stop after this many seconds (0: until Ctrl-C)");
  cmd->add_option("--hold-after-ms", o->hold_after_ms,
                  "board watchdog: hold after this long without a valid command [ms]")
      ->capture_default_str();
  cmd->add_option("--brake-after-ms", o->brake_after_ms,
                  "board watchdog: drives off, brakes on after this long [ms]")
      ->capture_default_str();
  cmd->add_option("--withhold-states", o->withhold_states,
                  "a stall: the board keeps running but does not send the states of the "
                  "session's periods AT..AT+N-1 (AT:N, 1 = the first period after the link "
                  "start [ms]); repeatable")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_option("--peer", o->peer,
                  "accept only this PC: HOST:PORT (port 0: any port of HOST); default: the "
                  "first to link");
  cmd->add_option("--key", o->key,
                  "pre-shared key file (64 hex digits, mode 600): every datagram must carry "
                  "its MAC");
  cmd->add_option("--stats", o->stats,
                  "write the report (received, accepted, rejected by reason, sessions, "
                  "watchdog trips) as JSON to this file at exit");
  cmd->add_flag("--once", o->once, "exit once the first PC session has ended");
  cmd->add_option("--rt-priority", o->rt_priority,
                  "--realtime: SCHED_FIFO priority when permitted (0: no SCHED_FIFO)")
      ->capture_default_str();
  cmd->add_option("--cpu", o->cpu, "--realtime: pin the loop to this CPU (-1: no pinning)")
      ->capture_default_str();
  cmd->add_flag("--no-mlock", o->no_mlock, "--realtime: do not lock the memory (mlockall)");
  cmd->callback([&global, &selected, o] {
    selected = [&global, o]() -> int {
      try {
        return runEmulator(global, *o);
      } catch (const scenarios::InputError& e) {
        std::cerr << "remedi emulate: " << e.what() << "\n";
        return kExitInvalidInput;
      }
    };
  });
}

}  // namespace remedi::app
