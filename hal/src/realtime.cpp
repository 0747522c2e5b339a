#include "remedi/hal/realtime.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace remedi::hal {
namespace {

void note(std::string& notes, const std::string& text) {
  notes += (notes.empty() ? "" : "; ") + text;
}

void cpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

}  // namespace

std::int64_t monotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

int usableCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return 0;
  return CPU_COUNT(&set);
}

RealtimePolicy applyRealtimePolicy(const RealtimeOptions& o) {
  RealtimePolicy p;
  p.spin_us = std::max(0, o.spin_us);
  if (o.cpu >= 0) {
    cpu_set_t set;
    CPU_ZERO(&set);
    if (o.cpu < CPU_SETSIZE) CPU_SET(static_cast<std::size_t>(o.cpu), &set);
    const int rc =
        o.cpu < CPU_SETSIZE ? pthread_setaffinity_np(pthread_self(), sizeof set, &set) : EINVAL;
    if (rc == 0) {
      p.cpu = o.cpu;
    } else {
      note(p.notes, "cpu " + std::to_string(o.cpu) + ": " + std::strerror(rc));
    }
  }
  if (o.fifo_priority > 0) {
    const int lo = sched_get_priority_min(SCHED_FIFO), hi = sched_get_priority_max(SCHED_FIFO);
    const int prio = std::clamp(o.fifo_priority, lo, hi);
    sched_param sp{};
    sp.sched_priority = prio;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    if (rc == 0) {
      p.fifo = true;
      p.priority = prio;
    } else {
      note(p.notes, std::string("SCHED_FIFO ") + std::to_string(prio) + ": " + std::strerror(rc) +
                        " (needs CAP_SYS_NICE or RLIMIT_RTPRIO)");
    }
  }
  if (o.lock_memory) {
    // MCL_FUTURE under a finite RLIMIT_MEMLOCK could make later allocations fail: only
    // when the limit does not apply (root / CAP_IPC_LOCK) or is unlimited.
    rlimit lim{};
    getrlimit(RLIMIT_MEMLOCK, &lim);
    if (geteuid() != 0 && lim.rlim_cur != RLIM_INFINITY) {
      note(p.notes, "mlockall: RLIMIT_MEMLOCK is " + std::to_string(lim.rlim_cur / 1024) +
                        " kB (needs CAP_IPC_LOCK or an unlimited limit)");
    } else if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      p.memory_locked = true;
    } else {
      note(p.notes, std::string("mlockall: ") + std::strerror(errno));
    }
  }
  return p;
}

PeriodicPacer::PeriodicPacer(std::int64_t period_ns, int spin_us)
    : period_ns_(std::max<std::int64_t>(period_ns, 1000)),
      spin_ns_(std::clamp<std::int64_t>(std::int64_t{spin_us} * 1000, 0, period_ns_ / 2)) {
  figures_.period_ns = period_ns_;
}

void PeriodicPacer::start() {
  figures_ = RealtimeFigures();
  figures_.period_ns = period_ns_;
  next_ns_ = monotonicNs();
  last_wake_ns_ = 0;
  started_ = true;
}

void PeriodicPacer::wait() {
  if (!started_) start();
  std::int64_t now = monotonicNs();
  if (figures_.periods > 0 && now > next_ns_) {
    // The last period's work ran past this deadline: the loop's own overrun.
    ++figures_.deadline_misses;
    if (now - next_ns_ >= period_ns_) {
      const std::int64_t swallowed = (now - next_ns_) / period_ns_;
      figures_.skipped_periods += static_cast<std::uint64_t>(swallowed);
      next_ns_ += swallowed * period_ns_;
    }
  }
  const std::int64_t wake_at = next_ns_ - spin_ns_;
  if (now < wake_at) {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(wake_at / 1000000000);
    ts.tv_nsec = static_cast<long>(wake_at % 1000000000);
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
  for (now = monotonicNs(); now < next_ns_; now = monotonicNs()) cpuRelax();
  figures_.lateness.add(now - next_ns_);
  if (last_wake_ns_ != 0) {
    figures_.longest_period_s =
        std::max(figures_.longest_period_s, static_cast<double>(now - last_wake_ns_) * 1e-9);
  }
  last_wake_ns_ = now;
  ++figures_.periods;
  next_ns_ += period_ns_;
}

}  // namespace remedi::hal
