// Real time on an ordinary Linux machine, for the 1 kHz loops that run on the wall clock
// (`remedi run --realtime`, `remedi emulate --realtime`): what the kernel allows of a
// real-time policy (SCHED_FIFO, mlockall, CPU pinning), and a periodic pacer that sleeps
// with clock_nanosleep to just before each deadline and spins the rest, counts the loop's
// own overruns (a period whose work ended after the next deadline) and skips the periods
// an overrun swallowed instead of running them back to back. Its figures go into
// summary.json "realtime" (docs/jointscontroller-protocol.md §9).
#pragma once

#include <chrono>
#include <cstdint>
#include <string>

#include "remedi/controller/tick.hpp"
#include "remedi/hal/udp_link_stats.hpp"

namespace remedi::hal {

struct RealtimeOptions {
  int fifo_priority = 80;   ///< SCHED_FIFO priority (1..99) when permitted; 0 = SCHED_OTHER
  bool lock_memory = true;  ///< mlockall(MCL_CURRENT | MCL_FUTURE) when permitted
  int cpu = -1;             ///< pin the calling thread to this CPU; -1 = no pinning
  int spin_us = 50;         ///< wake this long before each deadline and spin to it [us]
};

/// What was granted (each request may be refused: no CAP_SYS_NICE, RLIMIT_RTPRIO,
/// RLIMIT_MEMLOCK, a CPU outside the affinity mask).
struct RealtimePolicy {
  bool fifo = false;
  int priority = 0;  ///< the SCHED_FIFO priority when fifo
  bool memory_locked = false;
  int cpu = -1;  ///< the CPU pinned to, -1 when not pinned
  int spin_us = 0;
  std::string notes;  ///< what was asked and not granted, and why ("" when all was)
  const char* scheduler() const { return fifo ? "SCHED_FIFO" : "SCHED_OTHER"; }
};

/// CPUs the calling process may run on (its affinity mask: taskset, a container's cpuset);
/// 0 when the kernel does not say.
int usableCpus();

/// Applies `options` to the calling thread (scheduler, CPU) and the process (memory). Once,
/// before the loop (it may allocate); a refusal is noted, never fatal.
RealtimePolicy applyRealtimePolicy(const RealtimeOptions& options);

/// The loop's timing, since start().
struct RealtimeFigures {
  std::int64_t period_ns = 1000000;
  std::uint64_t periods = 0;          ///< waits
  std::uint64_t deadline_misses = 0;  ///< periods whose work ended after the next deadline
  std::uint64_t skipped_periods = 0;  ///< deadlines an overrun swallowed (not run late)
  RttHistogram lateness;              ///< wake-up time - deadline, every period [ns bins]
  double longest_period_s = 0.0;      ///< the longest time between two wake-ups [s]
};

class PeriodicPacer {
 public:
  explicit PeriodicPacer(
      std::int64_t period_ns =
          std::chrono::duration_cast<std::chrono::nanoseconds>(kTickPeriod).count(),
      int spin_us = 50);
  /// The grid starts now: the first wait() returns at once.
  void start();
  /// Waits for the next deadline (starts the grid on the first call). A deadline that has
  /// already passed counts a miss (the last period overran); when more than a whole period
  /// has passed, the swallowed deadlines are skipped. Allocation-free; never throws.
  void wait();
  const RealtimeFigures& figures() const { return figures_; }
  void setPolicy(const RealtimePolicy& policy) { policy_ = policy; }
  const RealtimePolicy& policy() const { return policy_; }

 private:
  RealtimeFigures figures_;
  RealtimePolicy policy_;
  std::int64_t period_ns_;
  std::int64_t spin_ns_;
  std::int64_t next_ns_ = 0;       // the next deadline (CLOCK_MONOTONIC) [ns]
  std::int64_t last_wake_ns_ = 0;  // [ns]
  bool started_ = false;
};

/// CLOCK_MONOTONIC [ns] (std::chrono::steady_clock on Linux).
std::int64_t monotonicNs();

}  // namespace remedi::hal
