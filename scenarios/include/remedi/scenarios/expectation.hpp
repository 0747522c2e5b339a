// Expectations of a scenario (expectation_spec.hpp), evaluated: accumulated tick by tick at
// the full 1 kHz (whatever the log's decimation), with fixed storage, and judged once at the
// end. Names were resolved to columns and codes when the scenario was read: a tick compares
// numbers only.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "remedi/controller/types.hpp"
#include "remedi/scenarios/expectation_spec.hpp"
#include "remedi/scenarios/log.hpp"

namespace remedi::scenarios {

/// The value of a scalar signal in a row (nan for a text signal).
double signalValue(const SignalRef& ref, const LogRow& row);
/// The code of a text signal in a row (LogRow::state_code or fault_code).
int signalCode(const SignalRef& ref, const LogRow& row);
/// Whether the condition holds in a row.
bool conditionHolds(const Condition& c, const LogRow& row);
/// Whether the expectation reads the simulated plant's ground truth (fc, indent, us_*: its
/// signal or one of its conditions), which a run without the plant (a board behind --hal)
/// logs as nan.
bool readsPlantGroundTruth(const ExpectationSpec& spec);

/// Accumulates every expectation of a scenario over the run.
class ExpectationChecker {
 public:
  explicit ExpectationChecker(const std::vector<ExpectationSpec>& specs);
  /// One row at tick `tick`. Allocation-free.
  void update(std::int64_t tick, const LogRow& row);
  std::vector<ExpectationResult> results() const;

 private:
  struct Channel {  // one scalar signal (one joint of a per-joint signal)
    SignalRef ref;
    double max = -std::numeric_limits<double>::infinity();
    double min = std::numeric_limits<double>::infinity();
    double max_abs = 0.0, sum = 0.0, sum_sq = 0.0;
    double final = std::numeric_limits<double>::quiet_NaN();
    double at = std::numeric_limits<double>::quiet_NaN();
    std::int64_t n = 0;
    std::int64_t first_nan = -1;  // the window's first tick with a nan value
  };
  struct Acc {
    std::vector<Channel> channels;  // sized at construction, never in update()
    std::int64_t text_rows = 0, text_hits = 0, first_hit = -1;
    bool last_hit = false, at_hit = false, at_seen = false;
    // the condition stats
    Condition cond;
    std::int64_t trigger = -1, reached = -1, broken = -1, entries = 0, bad = 0, first_bad = -1;
    bool prev = false;
    std::size_t next = 0;  // kInOrder: index of the next name
    int last_code = 0;     // kInOrder: the value's code at the previous tick
    std::int64_t run_start = -1, longest = 0, longest_end = -1;  // kHoldsFor [ticks]
  };
  void updateCondition(const ExpectationSpec& s, Acc& a, std::int64_t tick, const LogRow& row,
                       bool in_window);
  const std::vector<ExpectationSpec>& specs_;
  std::vector<Acc> acc_;
};

}  // namespace remedi::scenarios
