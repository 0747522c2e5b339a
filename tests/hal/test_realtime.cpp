// The real-time pacer (hal/realtime.hpp): the loop's own overruns are counted and the
// deadlines they swallowed skipped, not run back to back. No speed is asserted: an overrun
// is made by sleeping several periods, which no scheduler can make shorter.
#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include "remedi/hal/realtime.hpp"
#include "support/alloc_counter.hpp"

using namespace remedi::hal;

TEST_CASE("Pacer: an overrun of several periods is one miss - its deadlines are skipped",
          "[realtime]") {
  PeriodicPacer pacer(1000000, 50);  // 1 ms
  pacer.start();
  pacer.wait();  // deadline 0: at once
  pacer.wait();  // deadline 1 (a loaded machine may make this one late too: counted apart)
  const RealtimeFigures& f = pacer.figures();
  const std::uint64_t misses = f.deadline_misses, skipped = f.skipped_periods;
  std::this_thread::sleep_for(std::chrono::microseconds(4500));  // the work of one period
  pacer.wait();  // deadline 2 passed long ago: runs at once, on the next grid point
  CHECK(f.periods == 3);
  CHECK(f.deadline_misses == misses + 1);
  CHECK(f.skipped_periods >= skipped + 2);  // 4.5 ms late: deadlines 3 and 4 were swallowed
  CHECK(f.longest_period_s >= 4.5e-3);
  CHECK(f.lateness.count() == 3);
  CHECK(f.lateness.minSeconds() >= 0.0);
}

TEST_CASE("Pacer: waiting allocates nothing", "[realtime]") {
  PeriodicPacer pacer(200000, 20);  // 0.2 ms, to keep the test short
  pacer.start();
  remedi::test::AllocationCounter counter;
  for (int i = 0; i < 50; ++i) pacer.wait();
  CHECK(counter.count() == 0);
}

TEST_CASE("Real-time policy: what is not asked for is not granted, and nothing is noted",
          "[realtime]") {
  RealtimeOptions none;
  none.fifo_priority = 0;
  none.lock_memory = false;
  none.cpu = -1;
  none.spin_us = 10;
  const RealtimePolicy p = applyRealtimePolicy(none);
  CHECK_FALSE(p.fifo);
  CHECK_FALSE(p.memory_locked);
  CHECK(p.cpu == -1);
  CHECK(p.spin_us == 10);
  CHECK(p.notes.empty());
  CHECK(std::string(p.scheduler()) == "SCHED_OTHER");
  // A CPU that does not exist is refused and noted, not fatal.
  RealtimeOptions far = none;
  far.cpu = 100000;
  const RealtimePolicy q = applyRealtimePolicy(far);
  CHECK(q.cpu == -1);
  CHECK(q.notes.find("cpu 100000") != std::string::npos);
}
