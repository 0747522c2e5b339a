// remedi shadow: the shadow twin (issue 18, docs/shadow.md). Listens for a run's mirror
// (`remedi run S.yaml [--hal udp://...] --mirror udp://HOST:PORT`), runs the model beside it
// and writes DIR/residuals.csv and DIR/shadow.json (alarms, resyncs). It only reports: it
// sends nothing to the arm. Exits 0 when its outputs are written (on the run's end marker,
// SIGINT/SIGTERM or --duration), 2 on invalid input, 3 when an output could not be written.
#include <atomic>
#include <csignal>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "remedi/hal/udp_socket.hpp"
#include "remedi/scenarios/scenario.hpp"
#include "remedi/shadow/shadow_run.hpp"

namespace remedi::app {
namespace {

struct ShadowCliOptions {
  std::string listen = "udp://127.0.0.1:5710";
  std::string out;
  std::string scenario;
  double duration = 0.0;
  double drop = 0.0;
  double idle = 3.0;
  double late = 0.0;
};

std::atomic<bool> g_stop_shadow{false};
extern "C" void onShadowSignal(int) {
  g_stop_shadow.store(true);
}

int runShadowCommand(const GlobalOptions& global, const ShadowCliOptions& o) {
  std::string text = o.listen;
  if (text.rfind("udp://", 0) == 0) text = text.substr(6);
  std::string host, error;
  std::uint16_t port = 0;
  shadow::ShadowRunOptions run;
  if (!hal::parseHostPort(text, "--listen", host, port, error, true) ||
      !hal::resolveIpv4(host, port, run.listen, error)) {
    std::cerr << "remedi shadow: " << error << "\n";
    return kExitInvalidInput;
  }
  if (o.out.empty()) {
    std::cerr << "remedi shadow: --out: expected an output folder, got none\n";
    return kExitInvalidInput;
  }
  if (!(o.duration >= 0.0) || !(o.drop >= 0.0 && o.drop < 1.0)) {
    std::cerr << "remedi shadow: --duration: expected seconds >= 0, --drop: a fraction in "
                 "[0, 1)\n";
    return kExitInvalidInput;
  }
  // The model: the scenario's scene, hardware parameters and RCCS commands (never its world
  // events); without --scenario, models/ as the abdominal examination uses them.
  const std::string path =
      o.scenario.empty() ? global.root + "/scenarios/abdominal_exam.yaml" : o.scenario;
  std::unique_ptr<shadow::Shadow> model;
  try {
    scenarios::LoadOptions load;
    load.root = global.root;
    const scenarios::Scenario sc = scenarios::loadScenario(path, load);
    model = std::make_unique<shadow::Shadow>(shadow::configFromScenario(sc));
  } catch (const std::exception& e) {
    std::cerr << "remedi shadow: " << e.what() << "\n";
    return kExitInvalidInput;
  }
  run.out_dir = o.out;
  run.duration_s = o.duration;
  run.drop = o.drop;
  run.idle_s = o.idle;
  run.late_s = o.late;
  run.scenario_path = path;
  std::signal(SIGINT, onShadowSignal);
  std::signal(SIGTERM, onShadowSignal);
  run.stop = &g_stop_shadow;
  run.on_listening = [](std::uint16_t p) {
    std::cerr << "remedi shadow: listening on port " << p << "\n";
  };
  const shadow::ShadowRunResult r = shadow::runShadow(*model, run);
  std::cerr << "remedi shadow: " << model->ticksReceived() << " ticks, " << model->alarmCount()
            << " alarm(s), " << model->resyncCount() << " resync(s), " << model->lostTotal()
            << " lost"
            << (r.ended     ? ""
                : r.stopped ? " (stopped)"
                : r.idle    ? " (mirror silent)"
                            : " (timed out)")
            << "\n";
  for (const shadow::Alarm& a : model->alarms()) {
    std::cerr << "  alarm t = " << a.t << " s: " << a.kind;
    if (a.joint > 0) std::cerr << " joint " << a.joint;
    if (a.link > 0 && a.kind == "collision") std::cerr << " link " << a.link;
    std::cerr << ", residual " << a.residual << " " << a.unit << " (threshold " << a.threshold
              << ")\n";
  }
  if (!r.error.empty()) {
    std::cerr << "remedi shadow: " << r.error << "\n";
    return r.listening ? kExitIoError : kExitInvalidInput;  // unbindable: invalid --listen
  }
  return kExitOk;
}

}  // namespace

void addShadowCommand(CLI::App& app, const GlobalOptions& global, Runner& selected) {
  auto o = std::make_shared<ShadowCliOptions>();
  CLI::App* cmd = app.add_subcommand(
      "shadow", "the shadow twin beside a mirrored run: residuals and alarms (docs/shadow.md)");
  cmd->add_option("--listen", o->listen,
                  "udp://HOST:PORT to receive the mirror on (port 0: any free port, printed)")
      ->capture_default_str();
  cmd->add_option("--out", o->out, "output folder: residuals.csv, shadow.json")->required();
  cmd->add_option("--scenario", o->scenario,
                  "the scenario whose model, patient and parameters the shadow believes "
                  "(never its world events; default: scenarios/abdominal_exam.yaml)");
  cmd->add_option("--duration", o->duration,
                  "stop after this many seconds of wall time (0: at the run's end marker)");
  cmd->add_option("--idle", o->idle,
                  "end when the mirror has been silent this long after its first tick, its end "
                  "marker lost [s] (0: never)")
      ->capture_default_str();
  cmd->add_option("--start-late", o->late,
                  "test option: ignore the run's first T seconds of ticks, as a shadow started "
                  "that late would");
  cmd->add_option("--drop", o->drop,
                  "test option: discard the tick datagrams whose tick modulo 1000 is below "
                  "drop x 1000 (a burst lost every second)");
  cmd->callback([&global, &selected, o] {
    selected = [&global, o] { return runShadowCommand(global, *o); };
  });
}

}  // namespace remedi::app
