// Expectations of a scenario, as read: a statistic of a logged signal over a time window
// compared with a limit, a condition on a text column (the decision maker's state, the
// fault), or a value of summary.json. Plain data of the scenario format, signal names already
// resolved to log columns (log_columns.hpp) and text values to codes; expectation.hpp
// evaluates them.
#pragma once

#include <cstdint>
#include <iterator>
#include <string>
#include <vector>

#include "remedi/scenarios/log_columns.hpp"
#include "remedi/scenarios/scenario_reader.hpp"

namespace remedi::scenarios {

enum class Stat : std::uint8_t {
  // numeric signals
  kMax,
  kMin,
  kMaxAbs,
  kP2p,  ///< max - min over the window (an oscillation's peak-to-peak)
  kMean,
  kRms,
  kFinal,
  kAt,
  // text signals
  kVisits,
  kReaches,
  kNever,
  kAlways,
  kTextAt,
  // either kind of signal, on its condition (below/above/equals for numbers, equals for text)
  kLatency,         ///< time from the `since` trigger to the first tick the condition holds
  kStays,           ///< the condition holds at some tick and at every tick after it
  kEntersOnlyWhen,  ///< every tick the condition becomes true, the `when` condition holds too
  // text signals
  kInOrder,  ///< the names of `equals: [a, b, ...]` are reached in this order
  // either kind of signal, on its condition
  kHoldsFor,  ///< the condition holds for at least `for` s without a break in the window
};
const char* toString(Stat s);

/// The stats, declared once: name, and the kinds of signal they apply to. A condition stat
/// judges a condition tick by tick (below, above, equals) rather than a value's statistic.
struct StatInfo {
  Stat stat;
  const char* name;
  bool numeric, text, condition;
};
inline constexpr StatInfo kStats[] = {
    {Stat::kMax, "max", true, false, false},
    {Stat::kMin, "min", true, false, false},
    {Stat::kMaxAbs, "max_abs", true, false, false},
    {Stat::kP2p, "p2p", true, false, false},
    {Stat::kMean, "mean", true, false, false},
    {Stat::kRms, "rms", true, false, false},
    {Stat::kFinal, "final", true, false, false},
    {Stat::kAt, "at", true, false, false},
    {Stat::kVisits, "visits", false, true, false},
    {Stat::kReaches, "reaches", false, true, false},
    {Stat::kNever, "never", false, true, false},
    {Stat::kAlways, "always", false, true, false},
    {Stat::kTextAt, "at", false, true, false},
    {Stat::kLatency, "latency", true, true, true},
    {Stat::kStays, "stays", true, true, true},
    {Stat::kEntersOnlyWhen, "enters_only_when", true, true, true},
    {Stat::kInOrder, "in_order", false, true, true},
    {Stat::kHoldsFor, "holds_for", true, true, true},
};
static_assert(
    [] {
      for (std::size_t i = 0; i < std::size(kStats); ++i) {
        if (static_cast<std::size_t>(kStats[i].stat) != i) return false;
      }
      return true;
    }(),
    "kStats lists the stats in the enum's order");
inline constexpr const StatInfo& statInfo(Stat s) {
  return kStats[static_cast<int>(s)];
}
inline constexpr bool isConditionStat(Stat s) {
  return statInfo(s).condition;
}

enum class Compare : std::uint8_t { kBelow, kAbove, kEquals };
const char* toString(Compare c);

/// Where a scalar signal comes from in a log row.
struct SignalRef {
  enum class Kind : std::uint8_t {
    kColumn,     ///< v[a]
    kFollowing,  ///< v[a + 7] - v[a]: qd - q of one joint (a = its q column)
    kNorm,       ///< |(v[a], v[a+1], v[a+2])|: norm(fc), norm(f) ...
    kDistance,   ///< |v[a..a+2] - v[b..b+2]|: distance(tip, sd) ...
    kState,      ///< the state column (text)
    kFault,      ///< the fault column (text)
  } kind = Kind::kColumn;
  int a = -1, b = -1;
  bool text() const { return kind == Kind::kState || kind == Kind::kFault; }
};

/// "signal below/above/equals limit" on a scalar signal, or "signal equals name" on a text one.
struct Condition {
  std::string signal;  ///< as written
  SignalRef ref;
  Dimension dim = Dimension::kNone;
  Compare compare = Compare::kBelow;
  double limit = 0.0, tolerance = 0.0;  ///< [SI]
  std::string text_value;               ///< as written
  int text_code = kNoStateCode;         ///< text_value's code: stateCode() or faultCode()
};

/// The bound of a `summary:` expectation, inclusive: value <= max, >= min, or within the
/// tolerance of equals.
enum class SummaryBound : std::uint8_t { kMax, kMin, kEquals };
const char* toString(SummaryBound b);

/// One expectation, resolved: SI units, ticks computed.
struct ExpectationSpec {
  std::string name;
  /// The `summary:` kind: a summary.json value by path ("rccs.refused",
  /// "teleop.forward_link.lost", "metrics.tau_max_abs_Nm[2]"), judged after the run against
  /// summary_bound with limit (and tolerance); empty for the log's signals.
  std::string summary;
  SummaryBound summary_bound = SummaryBound::kMax;
  std::string signal;       ///< as written: following_error, q, qd, tau, a column, state, fault
  std::uint8_t joints = 0;  ///< per-joint signals: bit i = joint i+1; 0 otherwise
  bool text = false;        ///< state or fault
  Dimension dim = Dimension::kNone;
  Stat stat = Stat::kMax;
  Compare compare = Compare::kBelow;
  double limit = 0.0;                                    ///< [SI unit of the signal]
  double tolerance = 0.0;                                ///< with kEquals [SI unit of the signal]
  std::string text_value;                                ///< text signals: the state or fault name
  int text_code = kNoStateCode;                          ///< text_value's code (log_columns.hpp)
  double from_s = 0.0, to_s = 0.0, at_s = 0.0;           ///< window and instant [s]
  std::int64_t from_tick = 0, to_tick = 0, at_tick = 0;  ///< the same in ticks, inclusive
  /// Where the signal is in a row; for a per-joint signal, its first joint's column (kColumn
  /// of q1, qd1 or tau1, or kFollowing at q1), to which the checker adds the joint's index.
  SignalRef ref;

  // kLatency: the trigger, a time or the first tick in the window a condition holds.
  bool since_is_condition = false;
  double since_s = 0.0;
  std::int64_t since_tick = 0;
  Condition since;
  double within_s = 0.0;              ///< the latency's limit [s]
  Condition when;                     ///< kEntersOnlyWhen's guard
  double for_s = 0.0;                 ///< kHoldsFor: the shortest unbroken stretch [s]
  std::vector<std::string> sequence;  ///< kInOrder's names
  std::vector<int> sequence_codes;    ///< their codes
};

/// The numeric condition of a spec, or the text one (equals) as a Condition.
Condition mainCondition(const ExpectationSpec& spec);

/// Per-joint signals: following_error (qd - q, in the same row), q, qd, tau.
bool isPerJointSignal(const std::string& signal);

struct ExpectationResult {
  std::string name;
  bool passed = false;
  double value = 0.0;      ///< the statistic [SI]; nan when it could not be computed
  double limit = 0.0;      ///< [SI]
  std::string unit;        ///< SI unit of value and limit ("" dimensionless)
  bool text = false;       ///< the limit is a name (text_limit), not a number
  std::string text_limit;  ///< text signals: the name looked for
  std::string detail;      ///< e.g. "worst joint 3"
};

}  // namespace remedi::scenarios
