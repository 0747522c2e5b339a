// `remedi emulate`: the simulated JointsController board (plant, drives, firmware twin)
// served over the UDP protocol of docs/jointscontroller-protocol.md, so that the PC side's
// UdpJointsController can be tested on loopback exactly as it would talk to the real board.
//
// Lockstep: one board period per valid command (the plant steps only when the PC speaks):
// deterministic, for CI; a silent PC freezes simulated time, so nothing moves. Realtime: a
// 1 kHz loop on the wall clock (hal::PeriodicPacer) that applies the newest command each
// period, runs the board-side watchdog (hold after N1 ms, drives off and brakes after N2
// ms) when the PC falls silent, and measures its own timing. In both, a link start never
// enables a drive, and one session follows another (the PC's link end, the watchdog's
// brake, or in lockstep an idle session taken over, end one).
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <vector>

#include "remedi/hal/realtime.hpp"
#include "remedi/hal/udp_board_endpoint.hpp"
#include "remedi/sim/sim_joints_controller.hpp"

namespace remedi::sim {

struct EmulatorOptions {
  hal::UdpBoardEndpointConfig endpoint;
  bool lockstep = true;
  double hold_after_ms = hal::BoardWatchdog::kDefaultHoldAfterMs;    ///< N1 [ms]
  double brake_after_ms = hal::BoardWatchdog::kDefaultBrakeAfterMs;  ///< N2 [ms]
  double duration_s = 0.0;  ///< stop after this much wall time; 0 = until `stop`
  /// Stop once the first session has ended (the PC's link end, a watchdog brake, a takeover).
  bool once = false;
  /// Lockstep: a session silent this long gives way to another PC's link start (the
  /// watchdog, which would end it in real time, does not run in lockstep) [ms].
  double lockstep_takeover_ms = 500.0;
  /// Realtime: the scheduling asked for (none by default: the CLI asks for SCHED_FIFO).
  hal::RealtimeOptions realtime{0, false, -1, 50};
  /// A stall on the link, for tests: the board keeps running (applies commands, steps the
  /// plant, runs its watchdog) but does not send the states of the session's periods
  /// `at` ... `at` + `count` - 1, counted from 1 = the first period after the link start
  /// (lockstep: the first command) [periods = ms]. Link-start answers are always sent.
  struct Withhold {
    std::uint64_t at = 0;
    std::uint64_t count = 0;
  };
  std::vector<Withhold> withhold_states;
  /// Called before each board period of a session with its number in the session: 0 is the
  /// period of the first command after the link start (lockstep: the PC's tick k runs period
  /// k; realtime: the periods since the link start, whatever arrived). The scenario's
  /// plant-side timeline hooks in here (`remedi emulate --scenario`). Not called before the
  /// first link start.
  void (*before_period)(std::uint64_t period, void* user) = nullptr;
  void* period_user = nullptr;
  const std::atomic<bool>* stop = nullptr;
  /// Called once the socket is bound, with its port (tests use an ephemeral port).
  void (*on_listening)(std::uint16_t port, void* user) = nullptr;
  void* user = nullptr;
};

/// Loop timing in realtime mode [us]: lateness of each period's start against its deadline.
struct TimingFigures {
  double p50 = 0.0, p99 = 0.0, max = 0.0;
};

struct EmulatorReport {
  std::uint64_t periods = 0;              ///< board periods run (plant steps)
  std::uint64_t commands = 0;             ///< valid commands applied
  std::uint64_t watchdog_holds = 0;       ///< periods run in watchdog Hold
  std::uint64_t watchdog_hold_trips = 0;  ///< times the watchdog began a hold
  std::uint64_t watchdog_brakes = 0;      ///< times the watchdog braked and ended the session
  std::uint64_t deadline_misses = 0;      ///< realtime: periods that ended after their deadline
  std::uint64_t skipped_periods = 0;      ///< realtime: deadlines an overrun swallowed
  std::uint64_t withheld_states = 0;      ///< states not sent (EmulatorOptions::withhold_states)
  TimingFigures jitter_us;                ///< realtime: period start lateness
  hal::RealtimePolicy policy;             ///< realtime: what the kernel granted
  CommandRejections limits;               ///< commands the firmware refused (limits)
  bool authenticated = false;             ///< a key was configured
  hal::BoardLinkStats link;
  std::string error;  ///< non-empty when the emulator stopped on an error
};

class BoardEmulator {
 public:
  /// `board` must outlive the emulator; it should be reset to its initial condition.
  BoardEmulator(SimJointsController& board, const EmulatorOptions& options);
  /// Runs until the duration elapses or `stop` is set. Never throws in the loop.
  EmulatorReport run();

 private:
  void applyCommand(const hal::JointsCommand& cmd);
  void answer(bool link_start);
  bool withheld(std::uint64_t session_period) const;
  bool sessionOver() const;
  EmulatorReport runLockstep();
  EmulatorReport runRealtime();

  SimJointsController& board_;
  EmulatorOptions options_;
  hal::UdpBoardEndpoint endpoint_;
  hal::BoardWatchdog watchdog_;
  hal::JointsState state_;
  hal::JointsCommand last_;
  EmulatorReport report_;
  std::uint64_t session_period_ = 0;  // periods since the last link start
  void beforePeriod();
  bool linked_ = false;                // a link start was seen
  std::uint64_t session_periods_ = 0;  // before_period's count in this session
};

/// The emulator report as JSON (printed by `remedi emulate` when it ends, and written by
/// `--stats FILE`): what it received, accepted and rejected by class and by reason, the
/// sessions, the watchdog's trips, the firmware's refusals, the real-time figures.
std::string emulatorReportJson(const EmulatorReport& r, bool lockstep);

}  // namespace remedi::sim
