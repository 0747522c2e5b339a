#include "remedi/sim/board_emulator.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>
#include <vector>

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

}  // namespace

BoardEmulator::BoardEmulator(SimJointsController& board, const EmulatorOptions& options)
    : board_(board), options_(options), watchdog_(options.hold_after_ms, options.brake_after_ms) {
  last_.c_js = JointSpaceCommand::kDrivesOff;
}

void BoardEmulator::applyCommand(const hal::JointsCommand& cmd) {
  board_.write(cmd);  // one 1 ms board period
  ++report_.periods;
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

EmulatorReport BoardEmulator::run() {
  report_ = EmulatorReport{};
  if (!endpoint_.open(options_.endpoint)) {
    report_.error = std::string(endpoint_.lastError());
    return report_;
  }
  if (options_.on_listening) options_.on_listening(endpoint_.localAddress().port, options_.user);
  board_.configure();
  board_.activate();
  EmulatorReport r = options_.lockstep ? runLockstep() : runRealtime();
  r.link = endpoint_.stats();
  return r;
}

EmulatorReport BoardEmulator::runLockstep() {
  const Clock::time_point start = Clock::now();
  hal::ReceivedCommand rx;
  while (!stopRequested(options_, start)) {
    const auto poll = endpoint_.poll(rx, std::chrono::microseconds(2000));
    if (poll == hal::UdpBoardEndpoint::Poll::kError) {
      report_.error = std::string(endpoint_.lastError());
      break;
    }
    if (poll == hal::UdpBoardEndpoint::Poll::kCommand) {
      if (rx.link_start) {
        answer(true);  // the state as it is: the PC adopts it before its first command
        continue;
      }
      last_ = rx.command;
      applyCommand(rx.command);
      ++report_.commands;
      answer(false);
    }
    // Nothing arrived: in lockstep simulated time stands still until the PC speaks, so the
    // arm cannot move; the wall-clock watchdog belongs to the realtime mode. (Running it here
    // would make a slow PC change the log.)
  }
  return report_;
}

EmulatorReport BoardEmulator::runRealtime() {
  const Clock::time_point start = Clock::now();
  std::vector<double> lateness_us;
  lateness_us.reserve(1 << 20);
  hal::ReceivedCommand rx;
  bool brake_applied = false;
  Clock::time_point deadline = start;
  for (std::uint64_t k = 0; !stopRequested(options_, start); ++k) {
    deadline = start + kTickPeriod * static_cast<std::int64_t>(k);
    std::this_thread::sleep_until(deadline);
    const double late = std::chrono::duration<double, std::micro>(Clock::now() - deadline).count();
    if (lateness_us.size() < lateness_us.capacity()) lateness_us.push_back(late);

    // The newest valid command of this period (older ones are superseded).
    bool fresh = false, link_start = false;
    for (;;) {
      const auto poll = endpoint_.poll(rx);
      if (poll != hal::UdpBoardEndpoint::Poll::kCommand) break;
      if (rx.link_start) {
        link_start = true;
        last_.c_js = JointSpaceCommand::kHold;
        last_.q_sd = state_.q_s;
      } else {
        last_ = rx.command;
        fresh = true;
      }
    }
    hal::JointsCommand cmd = last_;
    if (fresh) {
      ++report_.commands;
      brake_applied = false;
    } else if (endpoint_.sessionActive() || brake_applied) {
      const hal::WatchdogAction action = watchdog_.action(endpoint_.msSinceLastValidCommand());
      if (action == hal::WatchdogAction::kHold) {
        cmd.c_js =
            (last_.c_js == JointSpaceCommand::kRelax || last_.c_js == JointSpaceCommand::kDrivesOff)
                ? JointSpaceCommand::kDrivesOff
                : JointSpaceCommand::kHold;
        ++report_.watchdog_holds;
      } else if (action == hal::WatchdogAction::kBrake) {
        cmd.c_js = JointSpaceCommand::kDrivesOff;
        if (!brake_applied) {
          ++report_.watchdog_brakes;
          endpoint_.endSession();
          brake_applied = true;
        }
      }
    }
    applyCommand(cmd);
    answer(link_start);
    if (Clock::now() > deadline + kTickPeriod) ++report_.deadline_misses;
  }
  if (!lateness_us.empty()) {
    std::sort(lateness_us.begin(), lateness_us.end());
    const auto at = [&](double q) {
      return lateness_us[std::min(
          lateness_us.size() - 1,
          static_cast<std::size_t>(q * static_cast<double>(lateness_us.size())))];
    };
    report_.jitter_us = {at(0.5), at(0.99), lateness_us.back()};
  }
  return report_;
}

std::string emulatorReportJson(const EmulatorReport& r, bool lockstep) {
  char buf[1024];
  std::snprintf(
      buf, sizeof buf,
      "{\"mode\": \"%s\", \"periods\": %llu, \"commands\": %llu, \"watchdog_holds\": %llu, "
      "\"watchdog_brakes\": %llu, \"deadline_misses\": %llu, \"withheld_states\": %llu, "
      "\"deadline_miss_ratio\": %.6g, \"jitter_us\": {\"p50\": %.3f, \"p99\": %.3f, "
      "\"max\": %.3f}, \"link\": {\"received\": %llu, \"accepted\": %llu, "
      "\"link_starts\": %llu, \"lost\": %llu, \"rejected\": %llu, \"sent\": %llu}, "
      "\"error\": \"%s\"}",
      lockstep ? "lockstep" : "realtime", static_cast<unsigned long long>(r.periods),
      static_cast<unsigned long long>(r.commands),
      static_cast<unsigned long long>(r.watchdog_holds),
      static_cast<unsigned long long>(r.watchdog_brakes),
      static_cast<unsigned long long>(r.deadline_misses),
      static_cast<unsigned long long>(r.withheld_states),
      r.periods ? static_cast<double>(r.deadline_misses) / static_cast<double>(r.periods) : 0.0,
      r.jitter_us.p50, r.jitter_us.p99, r.jitter_us.max,
      static_cast<unsigned long long>(r.link.received),
      static_cast<unsigned long long>(r.link.accepted),
      static_cast<unsigned long long>(r.link.link_starts),
      static_cast<unsigned long long>(r.link.lost),
      static_cast<unsigned long long>(r.link.rejected.total()),
      static_cast<unsigned long long>(r.link.sent), r.error.c_str());
  return buf;
}

}  // namespace remedi::sim
