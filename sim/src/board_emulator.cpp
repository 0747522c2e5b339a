#include "remedi/sim/board_emulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>

#include "remedi/controller/tick.hpp"

namespace remedi::sim {
namespace {

using Clock = std::chrono::steady_clock;

bool stopRequested(const EmulatorOptions& o, Clock::time_point start) {
  if (o.stop && o.stop->load(std::memory_order_relaxed)) return true;
  if (o.duration_s > 0.0) {
    return std::chrono::duration<double>(Clock::now() - start).count() >= o.duration_s;
  }
  return false;
}

// What a link start does to the mode the board is in: never more than the watchdog's hold
// (docs/jointscontroller-protocol.md §6): no drive is enabled by it.
JointSpaceCommand linkStartMode(JointSpaceCommand c) {
  switch (c) {
    case JointSpaceCommand::kTrack:
    case JointSpaceCommand::kHoming:
      return JointSpaceCommand::kHold;
    case JointSpaceCommand::kRelax:
      return JointSpaceCommand::kDrivesOff;
    case JointSpaceCommand::kHold:
    case JointSpaceCommand::kDrivesOff:
      break;
  }
  return c;
}

std::string u64(std::uint64_t v) {
  return std::to_string(v);
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", std::isfinite(v) ? v : 0.0);
  return buf;
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    out += c;
  }
  return out + "\"";
}

}  // namespace

BoardEmulator::BoardEmulator(SimJointsController& board, const EmulatorOptions& options)
    : board_(board), options_(options), watchdog_(options.hold_after_ms, options.brake_after_ms) {
  last_.c_js = JointSpaceCommand::kDrivesOff;
}

void BoardEmulator::applyCommand(const hal::JointsCommand& cmd) {
  beforePeriod();
  board_.write(cmd);  // one 1 ms board period
  ++report_.periods;
}

void BoardEmulator::beforePeriod() {
  if (!linked_) return;
  if (options_.before_period) options_.before_period(session_periods_, options_.period_user);
  ++session_periods_;
}

bool BoardEmulator::withheld(std::uint64_t session_period) const {
  for (const EmulatorOptions::Withhold& w : options_.withhold_states) {
    if (session_period >= w.at && session_period - w.at < w.count) return true;
  }
  return false;
}

void BoardEmulator::answer(bool link_start) {
  board_.read(state_);
  if (link_start) session_period_ = 0;
  if (!link_start && endpoint_.sessionActive() && withheld(++session_period_)) {
    ++report_.withheld_states;  // the board ran this period; its state is not sent
    return;
  }
  endpoint_.sendState(state_, link_start);
}

bool BoardEmulator::sessionOver() const {
  return options_.once && endpoint_.stats().sessions_ended > 0;
}

EmulatorReport BoardEmulator::run() {
  report_ = EmulatorReport{};
  hal::UdpBoardEndpointConfig config = options_.endpoint;
  config.takeover_idle_ms = options_.lockstep ? options_.lockstep_takeover_ms : 0.0;
  if (!endpoint_.open(config)) {
    report_.error = std::string(endpoint_.lastError());
    return report_;
  }
  report_.authenticated = endpoint_.authenticated();
  if (options_.on_listening) options_.on_listening(endpoint_.localAddress().port, options_.user);
  board_.configure();
  board_.activate();
  EmulatorReport r = options_.lockstep ? runLockstep() : runRealtime();
  r.link = endpoint_.stats();
  r.limits = board_.firmware().commandRejections();
  return r;
}

EmulatorReport BoardEmulator::runLockstep() {
  const Clock::time_point start = Clock::now();
  hal::ReceivedCommand rx;
  while (!stopRequested(options_, start) && !sessionOver()) {
    const auto poll = endpoint_.poll(rx, std::chrono::microseconds(2000));
    if (poll == hal::UdpBoardEndpoint::Poll::kError) {
      report_.error = std::string(endpoint_.lastError());
      break;
    }
    if (poll == hal::UdpBoardEndpoint::Poll::kCommand) {
      if (rx.link_start) {
        // No period runs and no mode changes: the state as it is, which the PC adopts
        // before its first command (a repeated link start gets the same answer again).
        linked_ = true;
        session_periods_ = 0;
        answer(true);
        continue;
      }
      last_ = rx.command;
      applyCommand(rx.command);
      ++report_.commands;
      answer(false);
      if (rx.link_end) endpoint_.endSession();  // the PC's deactivate(): answered, ended
    }
    // Nothing arrived: in lockstep simulated time stands still until the PC speaks, so the
    // arm cannot move; the wall-clock watchdog belongs to the realtime mode. (Running it here
    // would make a slow PC change the log.)
  }
  return report_;
}

EmulatorReport BoardEmulator::runRealtime() {
  const Clock::time_point start = Clock::now();
  hal::PeriodicPacer pacer(
      std::chrono::duration_cast<std::chrono::nanoseconds>(kTickPeriod).count(),
      options_.realtime.spin_us);
  pacer.setPolicy(hal::applyRealtimePolicy(options_.realtime));
  report_.policy = pacer.policy();
  hal::ReceivedCommand rx;
  bool brake_applied = false, holding = false;
  pacer.start();
  while (!stopRequested(options_, start) && !sessionOver()) {
    pacer.wait();
    // The newest valid command of this period (older ones are superseded).
    bool fresh = false, link_start = false, link_end = false;
    for (;;) {
      const auto poll = endpoint_.poll(rx);
      if (poll != hal::UdpBoardEndpoint::Poll::kCommand) break;
      if (rx.link_start) {
        link_start = true;
        linked_ = true;
        session_periods_ = 0;
        last_.c_js = linkStartMode(last_.c_js);  // a link start enables nothing
      } else {
        last_ = rx.command;
        fresh = true;
        link_end = rx.link_end;
      }
    }
    hal::JointsCommand cmd = last_;
    if (fresh) {
      ++report_.commands;
      brake_applied = false;
      holding = false;
    } else if (endpoint_.sessionActive() || brake_applied) {
      const hal::WatchdogAction action = watchdog_.action(endpoint_.msSinceLastValidCommand());
      if (action == hal::WatchdogAction::kHold) {
        cmd.c_js =
            (last_.c_js == JointSpaceCommand::kRelax || last_.c_js == JointSpaceCommand::kDrivesOff)
                ? JointSpaceCommand::kDrivesOff
                : JointSpaceCommand::kHold;
        ++report_.watchdog_holds;
        if (!holding) ++report_.watchdog_hold_trips;
        holding = true;
      } else if (action == hal::WatchdogAction::kBrake) {
        cmd.c_js = JointSpaceCommand::kDrivesOff;
        if (!brake_applied) {
          ++report_.watchdog_brakes;
          endpoint_.endSession();
          brake_applied = true;
          last_.c_js = JointSpaceCommand::kDrivesOff;  // what the next session finds
        }
      }
    }
    applyCommand(cmd);
    answer(link_start);
    if (link_end) {
      endpoint_.endSession();  // the PC's deactivate(): applied, answered, ended
      last_.c_js = JointSpaceCommand::kDrivesOff;
    }
  }
  const hal::RealtimeFigures& f = pacer.figures();
  report_.deadline_misses = f.deadline_misses;
  report_.skipped_periods = f.skipped_periods;
  report_.jitter_us = {1e6 * f.lateness.percentileSeconds(0.5),
                       1e6 * f.lateness.percentileSeconds(0.99), 1e6 * f.lateness.maxSeconds()};
  return report_;
}

std::string emulatorReportJson(const EmulatorReport& r, bool lockstep) {
  const hal::BoardLinkStats& l = r.link;
  // Classes of rejection (docs/jointscontroller-protocol.md §7); "limits" are commands the
  // link accepted and the firmware refused, so that accepted + rejected = received.
  std::uint64_t malformed = 0, crc = 0, auth = 0, foreign = 0, stale = 0, replay = 0, window = 0;
  std::string by_reason;
  for (int i = 0; i < hal::wire::kNumRejectReasons; ++i) {
    const auto reason = static_cast<hal::wire::RejectReason>(i);
    const std::uint64_t n = l.rejected[reason];
    const std::string c = hal::wire::category(reason);
    (c == "malformed" ? malformed
     : c == "crc"     ? crc
     : c == "auth"    ? auth
     : c == "foreign" ? foreign
     : c == "stale"   ? stale
     : c == "replay"  ? replay
                      : window) += n;
    by_reason +=
        (by_reason.empty() ? "" : ", ") + quoted(hal::wire::toString(reason)) + ": " + u64(n);
  }
  const std::uint64_t limits = r.limits.total();
  const std::uint64_t rejected = l.rejected.total() + limits;
  const std::uint64_t accepted = l.accepted >= limits ? l.accepted - limits : 0;
  std::string j = "{";
  j += "\"mode\": " + quoted(lockstep ? "lockstep" : "realtime");
  j += ", \"authenticated\": " + std::string(r.authenticated ? "true" : "false");
  j += ", \"received\": " + u64(l.received) + ", \"accepted\": " + u64(accepted);
  j += ", \"rejected\": {\"total\": " + u64(rejected) + ", \"malformed\": " + u64(malformed) +
       ", \"crc\": " + u64(crc) + ", \"auth\": " + u64(auth) + ", \"foreign\": " + u64(foreign) +
       ", \"stale\": " + u64(stale) + ", \"replay\": " + u64(replay) +
       ", \"window\": " + u64(window) + ", \"limits\": " + u64(limits) + ", \"by_reason\": {" +
       by_reason + "}}";
  j += ", \"limits\": {\"position\": " + u64(r.limits.position) +
       ", \"velocity\": " + u64(r.limits.velocity) + ", \"step\": " + u64(r.limits.step) + "}";
  j += ", \"sessions_started\": " + u64(l.sessions_started) +
       ", \"sessions_ended\": " + u64(l.sessions_ended) +
       ", \"link_starts\": " + u64(l.link_starts);
  j += ", \"watchdog\": {\"holds\": " + u64(r.watchdog_hold_trips) +
       ", \"hold_periods\": " + u64(r.watchdog_holds) + ", \"brakes\": " + u64(r.watchdog_brakes) +
       "}";
  j += ", \"periods\": " + u64(r.periods) + ", \"commands\": " + u64(r.commands);
  j += ", \"watchdog_holds\": " + u64(r.watchdog_holds) +
       ", \"watchdog_brakes\": " + u64(r.watchdog_brakes);
  j += ", \"withheld_states\": " + u64(r.withheld_states);
  j += ", \"deadline_misses\": " + u64(r.deadline_misses) +
       ", \"skipped_periods\": " + u64(r.skipped_periods);
  j += ", \"deadline_miss_ratio\": " +
       num(r.periods ? static_cast<double>(r.deadline_misses) / static_cast<double>(r.periods)
                     : 0.0);
  j += ", \"jitter_us\": {\"p50\": " + num(r.jitter_us.p50) + ", \"p99\": " + num(r.jitter_us.p99) +
       ", \"max\": " + num(r.jitter_us.max) + "}";
  if (!lockstep) {
    j += ", \"policy\": {\"scheduler\": " + quoted(r.policy.scheduler()) +
         ", \"priority\": " + std::to_string(r.policy.priority) +
         ", \"memory_locked\": " + (r.policy.memory_locked ? "true" : "false") +
         ", \"cpu\": " + std::to_string(r.policy.cpu) +
         ", \"spin_us\": " + std::to_string(r.policy.spin_us) +
         ", \"notes\": " + quoted(r.policy.notes) + "}";
  }
  j += ", \"link\": {\"received\": " + u64(l.received) + ", \"accepted\": " + u64(l.accepted) +
       ", \"link_starts\": " + u64(l.link_starts) + ", \"lost\": " + u64(l.lost) +
       ", \"rejected\": " + u64(l.rejected.total()) + ", \"sent\": " + u64(l.sent) +
       ", \"send_failures\": " + u64(l.send_failures) + "}";
  j += ", \"error\": " + quoted(r.error) + "}";
  return j;
}

}  // namespace remedi::sim
