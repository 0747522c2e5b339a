// Where in time an expectation is to be looked at: the instant the report's cursor goes to
// when its row is picked, and for a failed one the instant it failed (the first tick its
// condition broke, or the extreme that broke it). Recomputed from log.csv, which holds
// every signal an expectation reads (docs/scenarios.md "Expectations"), in one streaming
// pass with the rest of the report.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "remedi/report/run_log.hpp"

namespace remedi::report::detail {

/// A scalar signal of a log row: a column, |G| or |G - H| of column triples, qd_i - q_i.
struct ScalarSignal {
  enum class Kind { kColumn, kNorm, kDistance, kFollowing } kind = Kind::kColumn;
  int a = -1, b = -1;  ///< first column of each triple, or the column (q column for kFollowing)
  double value(const RunLogReader& log) const;
};

/// A condition "signal below/above/equals limit" (or a text column equals a name).
struct RowCondition {
  bool valid = false;
  bool text = false;
  int text_col = -1;
  std::string text_value;
  std::vector<ScalarSignal> signals;  ///< per-joint signals: one per joint, "any" breaks
  enum class Compare { kBelow, kAbove, kEquals } compare = Compare::kBelow;
  double limit = 0.0, tolerance = 0.0;
  /// The condition at this row (every joint's, for per-joint signals).
  bool holds(const RunLogReader& log) const;
};

/// One expectation of scenario.yaml with its verdict from summary.json.
class FocusFinder {
 public:
  /// `spec` is the expectation's mapping in the resolved scenario.yaml, `duration` [s].
  FocusFinder(const YAML::Node& spec, const RunLogReader& log, bool passed, double duration);
  void feed(const RunLogReader& log);
  /// The instant [s] to show, nan for a summary expectation (it has no time).
  double focus() const;
  /// "from 1 s to 10 s", "at 11.5 s", "since 0.5 s, within 2 ms", "after the run".
  const std::string& windowText() const { return window_text_; }
  double from() const { return from_; }
  double to() const { return to_; }

 private:
  enum class Mode {
    kNone,        ///< summary value: no instant
    kFixed,       ///< a fixed instant (at, from, to)
    kFirstBreak,  ///< first tick where the condition does not hold, else kFixed
    kFirstHold,   ///< first tick where the condition holds (never, visits), else kFixed
    kArgMax,      ///< tick of the largest value (max, max_abs, p2p)
    kArgMin,      ///< tick of the smallest value (min)
    kFirstBreakElseArgMax,
    kFirstBreakElseArgMin,
    kTrigger,  ///< latency: the trigger (a condition's first tick in the window)
  } mode_ = Mode::kNone;
  double from_ = 0.0, to_ = 0.0;
  double fixed_ = std::numeric_limits<double>::quiet_NaN();
  RowCondition cond_;
  RowCondition trigger_;
  bool abs_ = false;
  double best_ = std::numeric_limits<double>::quiet_NaN();
  double best_t_ = std::numeric_limits<double>::quiet_NaN();
  double found_t_ = std::numeric_limits<double>::quiet_NaN();
  std::string window_text_;
};

/// Formats seconds compactly: "1.25 s", "2 ms".
std::string secondsText(double s);

}  // namespace remedi::report::detail
