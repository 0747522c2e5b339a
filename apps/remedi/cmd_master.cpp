// remedi master S.yaml --connect udp://HOST:PORT --key FILE [--out DIR]: the doctor's
// station as its own process (issue 17). It runs the scenario's `master:` section — the
// scripted or force-regulating hand, the pedal, the master end of the channel (direct or
// wave) and the haptic device's force rendering with its clamp — at 1 kHz on the wall clock
// (hal::PeriodicPacer), and exchanges samples with the arm's PC (`remedi run S.yaml
// --master-listen ... --realtime`) over the master link (docs/master-link-protocol.md).
// Its clock starts at the arm's welcome, on the arm's scenario time, so that the doctor's
// keyframes meet the arm's timeline. Writes DIR/log.csv (one row per tick) and
// DIR/summary.json (with "master_link"). Exit 0 when it ran to the end of the scenario (or
// the arm ended the session), 1 when it never got a session (the reason on stderr: e.g. a
// wrong key) or lost the arm, 2 on invalid input.
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "remedi/controller/tick.hpp"
#include "remedi/hal/link_key.hpp"
#include "remedi/hal/master_link.hpp"
#include "remedi/hal/realtime.hpp"
#include "remedi/scenarios/output_files.hpp"
#include "remedi/scenarios/run_result.hpp"
#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/yaml_util.hpp"
#include "remedi/sim/doctor_hand.hpp"
#include "remedi/sim/force_feedback.hpp"
#include "remedi/sim/master_end.hpp"

namespace remedi::app {
namespace {

struct MasterCliOptions {
  std::string scenario;
  std::string connect;
  std::string key;
  std::string out;
  std::vector<std::string> sets;
  double connect_timeout_s = 10.0;
  double arm_silence_s = 2.0;
  int rt_priority = 80;
  int cpu = -1;
  bool quiet = false;
};

// How far (ticks) the station's clock may drift from the arm's before it steps.
constexpr std::int64_t kClockSlackTicks = 3;
constexpr std::int64_t kClockBlockTicks = 100;  // the estimate's block [ticks]
constexpr std::int64_t kNoEstimate = std::int64_t{1} << 40;

std::atomic<bool> g_stop_master{false};
extern "C" void onMasterSignal(int) {
  g_stop_master.store(true);
}

// One log row into a fixed buffer (no allocation in the tick).
struct RowWriter {
  std::FILE* f = nullptr;
  std::array<char, 512> line{};
  void header() {
    std::fputs(
        "t,pedal_hand,pedal,x_m_x,x_m_y,x_m_z,phi_m_x,phi_m_y,phi_m_z,f_rendered_x,f_rendered_y,"
        "f_rendered_z,coupled,fresh,timed_out,session,rtt_ms,received,accepted,rejected\n",
        f);
  }
  void row(double t, bool pedal_hand, bool pedal, const MasterSample& m, const Vector3d& f_r,
           const sim::MasterEnd& me, bool session, double rtt_ms, const hal::mlink::Stats& s) {
    const int n = std::snprintf(
        line.data(), line.size(),
        "%.3f,%d,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%d,%d,%d,%.4f,%llu,%llu,%llu\n",
        t, pedal_hand ? 1 : 0, pedal ? 1 : 0, m.x_m.x(), m.x_m.y(), m.x_m.z(), m.phi_m.x(),
        m.phi_m.y(), m.phi_m.z(), f_r.x(), f_r.y(), f_r.z(), me.coupled ? 1 : 0, me.fresh ? 1 : 0,
        me.timed_out ? 1 : 0, session ? 1 : 0, rtt_ms, static_cast<unsigned long long>(s.received),
        static_cast<unsigned long long>(s.accepted),
        static_cast<unsigned long long>(s.rejected.total()));
    if (n > 0) std::fwrite(line.data(), 1, static_cast<std::size_t>(n), f);
  }
};

int runStation(const GlobalOptions& global, const MasterCliOptions& opt) {
  scenarios::LoadOptions load;
  load.root = global.root;
  load.sets = opt.sets;
  const scenarios::Scenario sc = scenarios::loadScenario(opt.scenario, load);
  if (!sc.master.enabled) {
    throw scenarios::InputError("remedi master: expected a scenario with a master: section, got " +
                                opt.scenario + " without one");
  }
  hal::mlink::StationConfig link;
  std::string error;
  if (!hal::mlink::parseUdpUrl(opt.connect, "--connect", link.arm, error)) {
    throw scenarios::InputError(error);
  }
  if (!hal::loadLinkKey(opt.key, link.key, error)) throw scenarios::InputError("--key " + error);
  link.mode = sc.master.channel.mode;
  link.local = hal::UdpAddress{0, 0};
  const std::string dir =
      opt.out.empty() ? global.root + "/renders/" + sc.name + "_master" : opt.out;
  std::filesystem::create_directories(dir);

  // The doctor's side of the scenario, as TeleopDriver builds it in-process.
  const scenarios::MasterSpec& spec = sc.master;
  sim::ScriptedHand hand(spec.keyframes, sim::HandInterpolation::kQuintic);
  std::unique_ptr<sim::ForceRegulatingHand> regulated;
  if (spec.regulate_force)
    regulated = std::make_unique<sim::ForceRegulatingHand>(hand, spec.regulation);
  sim::MasterChannelEnd master_end(spec.channel);
  sim::ForceFeedback feedback(spec.feedback);

  hal::mlink::MasterLinkStation station;
  if (!station.open(link, error))
    throw scenarios::InputError("--connect " + opt.connect + ": " + error);

  std::FILE* log = std::fopen((dir + "/log.csv").c_str(), "w");
  if (!log) throw scenarios::OutputError(dir + "/log.csv: cannot be written");
  static std::array<char, 1 << 20> log_buffer;
  std::setvbuf(log, log_buffer.data(), _IOFBF, log_buffer.size());
  RowWriter rows{log};
  rows.header();

  hal::RealtimeOptions rt;
  rt.fifo_priority = opt.rt_priority;
  rt.cpu = opt.cpu;
  hal::PeriodicPacer pacer;
  pacer.setPolicy(hal::applyRealtimePolicy(rt));
  auto* old_int = std::signal(SIGINT, onMasterSignal);
  auto* old_term = std::signal(SIGTERM, onMasterSignal);

  // Connecting: a hello every 20 ms until the arm's welcome (or the timeout).
  const std::int64_t start_ns = hal::mlink::nowNs();
  while (!station.sessionUp() && !g_stop_master.load()) {
    pacer.wait();
    station.connect();
    station.poll();
    if (hal::mlink::nowNs() - start_ns > static_cast<std::int64_t>(opt.connect_timeout_s * 1e9)) {
      break;
    }
  }
  std::string outcome;
  int status = kExitOk;
  std::uint64_t ticks = 0, feedback_timeouts = 0;
  std::uint64_t clock_skipped = 0, clock_held = 0;  // ticks the arm's clock made us skip/hold
  bool ran_to_end = false, lost_arm = false;
  double t_first = NAN, t_last = NAN;
  if (!station.sessionUp()) {
    const hal::mlink::NoticeReason why = station.lastNotice();
    outcome = why != hal::mlink::NoticeReason::kNone
                  ? std::string("no session: the arm says (unauthenticated notice): ") +
                        hal::mlink::toString(why)
                  : "no session: no answer from the arm at " + opt.connect + " within " +
                        std::to_string(opt.connect_timeout_s) + " s (not running, or a wrong key)";
    std::cerr << "remedi master: " << outcome << "\n";
    status = kExitFailed;
  } else {
    // The station's clock is the arm's: its time at the welcome plus half the round trip.
    std::int64_t k =
        static_cast<std::int64_t>(std::ceil(station.armTimeAtWelcome() / scenarios::kTickSeconds));
    const auto end_k =
        static_cast<std::int64_t>(std::llround(sc.duration_s / scenarios::kTickSeconds));
    std::int64_t block_best = -kNoEstimate, block_ticks = 0, to_hold = 0;
    bool pedal_released = false;  // the station's own rule: a pedal down at connect waits
    bool timed_out = false;
    std::int64_t last_fresh_ns = hal::mlink::nowNs();
    if (!opt.quiet) {
      std::cerr << "remedi master: session up at t = "
                << static_cast<double>(k) * scenarios::kTickSeconds << " s (rtt "
                << 1e3 * station.lastRttSeconds() << " ms)\n";
    }
    t_first = static_cast<double>(k) * scenarios::kTickSeconds;
    while (k <= end_k && !g_stop_master.load()) {
      pacer.wait();
      const std::span<const SlaveMessage> arrived = station.poll();
      // Keep to the arm's clock. Each reply says where the arm was (t_send) half the
      // shortest round trip ago at least; jitter only makes a reply look older, so the
      // least delayed one of a block of ticks (the largest offset) is the estimate. At the
      // end of each block, an offset beyond the slack steps the clock (periods the pacer
      // skipped here under load) or holds it a tick at a time (periods the arm skipped).
      const double one_way = 0.5 * station.stats().rtt.minSeconds();
      for (const SlaveMessage& s : arrived) {
        const auto est =
            static_cast<std::int64_t>(std::llround((s.t_send + one_way) / scenarios::kTickSeconds));
        block_best = std::max(block_best, est - k);
      }
      bool hold = false;
      if (++block_ticks >= kClockBlockTicks) {
        if (block_best > kClockSlackTicks && block_best < kNoEstimate) {
          clock_skipped += static_cast<std::uint64_t>(block_best);
          k += block_best;
        } else if (block_best < -kClockSlackTicks && block_best > -kNoEstimate) {
          to_hold = -block_best;
        }
        block_best = -kNoEstimate;
        block_ticks = 0;
      }
      if (to_hold > 0) {
        hold = true;
        --to_hold;
        ++clock_held;
      }
      const double t = static_cast<double>(k) * scenarios::kTickSeconds;
      const MasterSample& hs =
          regulated ? regulated->step(t, feedback.force()) : hand.step(t, feedback.force());
      MasterSample m = hs;
      if (!m.pedal) pedal_released = true;
      if (!pedal_released) m.pedal = false;
      const sim::MasterEnd& me = master_end.step(t, arrived, m);
      feedback.update(me.f_s, me.coupled);
      station.send(master_end.message());
      if (me.timed_out && !timed_out) ++feedback_timeouts;
      timed_out = me.timed_out;
      const std::int64_t now = hal::mlink::nowNs();
      if (me.fresh) last_fresh_ns = now;
      rows.row(t, hs.pedal, m.pedal, m, feedback.force(), me, station.sessionUp(),
               1e3 * station.lastRttSeconds(), station.stats());
      ++ticks;
      t_last = t;
      if (!hold) ++k;
      if (station.ended()) break;  // the arm's run is over
      if (now - last_fresh_ns > static_cast<std::int64_t>(opt.arm_silence_s * 1e9)) {
        lost_arm = true;
        break;
      }
    }
    ran_to_end = k > end_k || station.ended();
    if (lost_arm) {
      outcome = "lost the arm: nothing from it for " + std::to_string(opt.arm_silence_s) + " s";
      std::cerr << "remedi master: " << outcome << "\n";
      status = kExitFailed;
    } else if (g_stop_master.load()) {
      outcome = "interrupted";
      status = kExitFailed;
    } else {
      outcome = station.ended() ? "the arm ended the session" : "ran to the end of the scenario";
    }
    station.close();
  }
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  const bool log_ok = std::fflush(log) == 0 && std::ferror(log) == 0;
  std::fclose(log);

  scenarios::MasterLinkFigures fig;
  fig.stats = station.stats();
  fig.lost = station.lostSoFar();
  fig.watchdog_trips = feedback_timeouts;
  const hal::RealtimeFigures& rf = pacer.figures();
  nlohmann::json j = {
      {"scenario", sc.name},
      {"passed", status == kExitOk},
      {"outcome", outcome},
      {"connected", station.stats().sessions > 0},
      {"ran_to_end", ran_to_end},
      {"ticks", ticks},
      {"t_first_s", std::isnan(t_first) ? nlohmann::json() : nlohmann::json(t_first)},
      {"t_last_s", std::isnan(t_last) ? nlohmann::json() : nlohmann::json(t_last)},
      {"channel_mode", spec.channel.mode == ChannelMode::kWave ? "wave" : "direct"},
      {"feedback_saturated_ticks", feedback.saturatedTicks()},
      {"clock", {{"skipped_ticks", clock_skipped}, {"held_ticks", clock_held}}},
      {"master_link", nlohmann::json::parse(scenarios::masterLinkJson(fig))},
      {"realtime",
       {{"scheduler", pacer.policy().scheduler()},
        {"periods", rf.periods},
        {"deadline_misses", rf.deadline_misses},
        {"skipped_periods", rf.skipped_periods},
        {"longest_period_s", rf.longest_period_s}}},
  };
  std::ofstream(dir + "/summary.json") << j.dump(2) << "\n";
  if (!opt.quiet) {
    const hal::mlink::Stats& s = station.stats();
    std::printf(
        "remedi master: %s; %llu ticks; master link: %llu received, %llu accepted, rejected %llu "
        "auth %llu replay %llu malformed %llu foreign, %llu lost, %llu late, rtt p50 %.2f ms p99 "
        "%.2f ms max %.2f ms\noutputs in %s\n",
        outcome.c_str(), static_cast<unsigned long long>(ticks),
        static_cast<unsigned long long>(s.received), static_cast<unsigned long long>(s.accepted),
        static_cast<unsigned long long>(s.rejected.auth),
        static_cast<unsigned long long>(s.rejected.replay),
        static_cast<unsigned long long>(s.rejected.malformed),
        static_cast<unsigned long long>(s.rejected.foreign),
        static_cast<unsigned long long>(fig.lost), static_cast<unsigned long long>(s.late),
        1e3 * s.rtt.percentileSeconds(0.5), 1e3 * s.rtt.percentileSeconds(0.99),
        1e3 * s.rtt.maxSeconds(), dir.c_str());
  }
  if (!log_ok) return kExitIoError;
  return status;
}

}  // namespace

void addMasterCommand(CLI::App& app, const GlobalOptions& global, Runner& selected) {
  auto opt = std::make_shared<MasterCliOptions>();
  auto* cmd = app.add_subcommand(
      "master",
      "the doctor's station: run a scenario's master: section on the wall clock against "
      "`remedi run --master-listen` over the network: DIR/log.csv, summary.json");
  cmd->add_option("scenario", opt->scenario, "scenario file with a master: section")->required();
  cmd->add_option("--connect", opt->connect, "the arm's master link: udp://HOST:PORT")->required();
  cmd->add_option("--key", opt->key, "the pre-shared key file (remedi keygen)")->required();
  cmd->add_option("--out", opt->out, "output folder (default: <root>/renders/<scenario>_master/)");
  cmd->add_option("--set", opt->sets, "override KEY=VALUE in the scenario; repeatable")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_option("--connect-timeout", opt->connect_timeout_s,
                  "give up when the arm has not answered within this long [s]")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 600.0));
  cmd->add_option("--arm-silence", opt->arm_silence_s,
                  "end when nothing has come from the arm for this long [s]")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 600.0));
  cmd->add_option("--rt-priority", opt->rt_priority, "SCHED_FIFO priority when permitted (0: none)")
      ->capture_default_str()
      ->check(CLI::Range(0, 99));
  cmd->add_option("--cpu", opt->cpu, "pin the loop to this CPU (-1: no pinning)")
      ->capture_default_str();
  cmd->add_flag("--quiet", opt->quiet, "no report on stdout (failures still on stderr)");
  cmd->callback([&global, &selected, opt] {
    selected = [&global, opt]() -> int { return runStation(global, *opt); };
  });
}

}  // namespace remedi::app
