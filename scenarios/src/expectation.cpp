#include "remedi/scenarios/expectation.hpp"

#include <cmath>

#include "remedi/controller/tick.hpp"

namespace remedi::scenarios {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kTick = kTickPeriod_s;  // [s]

bool compareHolds(Compare c, double value, double limit, double tolerance) {
  switch (c) {
    case Compare::kBelow:
      return value < limit;
    case Compare::kAbove:
      return value > limit;
    case Compare::kEquals:
      return std::abs(value - limit) <= tolerance;
  }
  return false;
}

// Whether the signal reads a column in [lo, hi).
bool readsColumns(const SignalRef& ref, int lo, int hi) {
  auto in = [&](int c, int n) { return c >= 0 && c < hi && c + n > lo; };
  switch (ref.kind) {
    case SignalRef::Kind::kColumn:
      return in(ref.a, 1);
    case SignalRef::Kind::kFollowing:
      return in(ref.a, 1) || in(ref.a + (col::kQd - col::kQ), 1);
    case SignalRef::Kind::kNorm:
      return in(ref.a, 3);
    case SignalRef::Kind::kDistance:
      return in(ref.a, 3) || in(ref.b, 3);
    case SignalRef::Kind::kState:
    case SignalRef::Kind::kFault:
      break;
  }
  return false;
}

bool readsGroundTruth(const SignalRef& ref) {
  return readsColumns(ref, col::kFc, col::kFc + 3) ||
         readsColumns(ref, col::kIndent, col::kIndent + 1) ||
         readsColumns(ref, col::kUs, col::kUs + kNumUsColumns);
}

}  // namespace

double signalValue(const SignalRef& ref, const LogRow& row) {
  const auto& v = row.v;
  const int a = ref.a, b = ref.b;
  switch (ref.kind) {
    case SignalRef::Kind::kColumn:
      return v[a];
    case SignalRef::Kind::kFollowing:
      return v[a + (col::kQd - col::kQ)] - v[a];
    case SignalRef::Kind::kNorm:
      return std::sqrt(v[a] * v[a] + v[a + 1] * v[a + 1] + v[a + 2] * v[a + 2]);
    case SignalRef::Kind::kDistance: {
      const double dx = v[a] - v[b], dy = v[a + 1] - v[b + 1], dz = v[a + 2] - v[b + 2];
      return std::sqrt(dx * dx + dy * dy + dz * dz);
    }
    case SignalRef::Kind::kState:
    case SignalRef::Kind::kFault:
      break;
  }
  return kNaN;
}

int signalCode(const SignalRef& ref, const LogRow& row) {
  return ref.kind == SignalRef::Kind::kState ? row.state_code : row.fault_code;
}

bool conditionHolds(const Condition& c, const LogRow& row) {
  if (c.ref.text()) return signalCode(c.ref, row) == c.text_code;
  return compareHolds(c.compare, signalValue(c.ref, row), c.limit, c.tolerance);
}

bool readsPlantGroundTruth(const ExpectationSpec& s) {
  if (!s.summary.empty()) return false;
  // s.ref is also the main condition's signal (mainCondition()).
  return readsGroundTruth(s.ref) || (s.since_is_condition && readsGroundTruth(s.since.ref)) ||
         (s.stat == Stat::kEntersOnlyWhen && readsGroundTruth(s.when.ref));
}

ExpectationChecker::ExpectationChecker(const std::vector<ExpectationSpec>& specs)
    : specs_(specs), acc_(specs.size()) {
  for (std::size_t e = 0; e < specs.size(); ++e) {
    const ExpectationSpec& s = specs[e];
    if (!s.summary.empty()) continue;  // judged on summary.json, not on the rows
    acc_[e].cond = mainCondition(s);
    if (s.text || isConditionStat(s.stat)) continue;
    if (s.joints != 0) {  // a per-joint signal: s.ref is at its first joint
      for (int j = 0; j < kNumJoints; ++j) {
        if (!(s.joints & (1u << j))) continue;
        Channel c;
        c.ref = s.ref;
        c.ref.a = s.ref.a + j;
        acc_[e].channels.push_back(c);
      }
    } else {
      Channel c;
      c.ref = s.ref;
      acc_[e].channels.push_back(c);
    }
  }
}

void ExpectationChecker::updateCondition(const ExpectationSpec& s, Acc& a, std::int64_t tick,
                                         const LogRow& row, bool in_window) {
  const bool cond = s.stat == Stat::kInOrder ? false : conditionHolds(a.cond, row);
  switch (s.stat) {
    case Stat::kLatency:
      if (!in_window) break;
      if (a.trigger < 0) {
        const bool fire =
            s.since_is_condition ? conditionHolds(s.since, row) : tick >= s.since_tick;
        if (fire) a.trigger = tick;
      }
      if (a.trigger >= 0 && a.reached < 0 && cond) a.reached = tick;
      break;
    case Stat::kStays:
      if (!in_window) break;
      if (a.reached < 0 && cond) a.reached = tick;
      if (a.reached >= 0 && a.broken < 0 && !cond) a.broken = tick;
      break;
    case Stat::kEntersOnlyWhen:
      if (in_window && cond && !a.prev) {
        ++a.entries;
        if (a.reached < 0) a.reached = tick;
        if (!conditionHolds(s.when, row)) {
          ++a.bad;
          if (a.first_bad < 0) a.first_bad = tick;
        }
      }
      a.prev = cond;  // across the whole run: an entry is a change from the tick before
      break;
    case Stat::kHoldsFor:
      if (in_window && cond) {
        if (a.run_start < 0) a.run_start = tick;
        if (tick - a.run_start + 1 > a.longest) {
          a.longest = tick - a.run_start + 1;
          a.longest_end = tick;
        }
      } else {
        a.run_start = -1;
      }
      break;
    case Stat::kInOrder: {
      const int value = signalCode(s.ref, row);
      const bool changed = value != a.last_code || !a.prev;  // a new run, or the first tick
      if (in_window && changed && a.next < s.sequence_codes.size() &&
          value == s.sequence_codes[a.next]) {
        ++a.next;
        a.reached = tick;
      }
      a.last_code = value;
      a.prev = true;
      break;
    }
    default:
      break;
  }
}

void ExpectationChecker::update(std::int64_t tick, const LogRow& row) {
  for (std::size_t e = 0; e < specs_.size(); ++e) {
    const ExpectationSpec& s = specs_[e];
    if (!s.summary.empty()) continue;
    Acc& a = acc_[e];
    const bool at_now = tick == s.at_tick;
    const bool in_window = tick >= s.from_tick && tick <= s.to_tick;
    if (isConditionStat(s.stat)) {
      updateCondition(s, a, tick, row, in_window);
      continue;
    }
    if (!in_window && !at_now) continue;
    if (s.text) {
      const bool hit = signalCode(s.ref, row) == s.text_code;
      if (at_now) {
        a.at_seen = true;
        a.at_hit = hit;
      }
      if (!in_window) continue;
      ++a.text_rows;
      if (hit) {
        ++a.text_hits;
        if (a.first_hit < 0) a.first_hit = tick;
      }
      a.last_hit = hit;
      continue;
    }
    for (Channel& c : a.channels) {
      const double v = signalValue(c.ref, row);
      if (at_now) c.at = v;
      if (!in_window) continue;
      c.max = std::max(c.max, v);
      c.min = std::min(c.min, v);
      c.max_abs = std::max(c.max_abs, std::abs(v));
      if (std::isnan(v)) {  // nan must not pass silently
        c.max = c.min = c.max_abs = kNaN;
        if (c.first_nan < 0) c.first_nan = tick;
      }
      c.sum += v;
      c.sum_sq += v * v;
      c.final = v;
      ++c.n;
    }
  }
}

std::vector<ExpectationResult> ExpectationChecker::results() const {
  std::vector<ExpectationResult> out;
  for (std::size_t e = 0; e < specs_.size(); ++e) {
    const ExpectationSpec& s = specs_[e];
    const Acc& a = acc_[e];
    ExpectationResult r;
    r.name = s.name;
    r.unit = siSuffix(s.dim);
    if (!s.summary.empty()) {  // a placeholder: judgeSummaryExpectations() fills it in
      r.value = kNaN;
      r.limit = s.limit;
      r.unit = "";
      r.detail = "summary.json " + s.summary + ": not judged yet";
      out.push_back(r);
      continue;
    }
    if (isConditionStat(s.stat)) {
      auto secs = [](std::int64_t t) { return t >= 0 ? static_cast<double>(t) * kTick : kNaN; };
      r.unit = "s";
      r.text = s.text && s.stat != Stat::kLatency;
      r.text_limit = s.text ? s.text_value : "";
      switch (s.stat) {
        case Stat::kLatency:
          r.limit = s.within_s;
          r.value = a.trigger >= 0 && a.reached >= 0 ? secs(a.reached - a.trigger) : kNaN;
          r.passed = !std::isnan(r.value) && r.value <= s.within_s + 1e-9;
          r.text_limit.clear();  // the limit is the time
          r.detail = a.trigger < 0 ? "never triggered"
                     : a.reached < 0
                         ? "triggered at " + formatNumber(secs(a.trigger)) + " s, never reached"
                         : "triggered at " + formatNumber(secs(a.trigger)) + " s, reached at " +
                               formatNumber(secs(a.reached)) + " s";
          break;
        case Stat::kStays:
          r.value = secs(a.reached);
          r.passed = a.reached >= 0 && a.broken < 0;
          if (a.reached < 0) r.detail = "never reached";
          if (a.broken >= 0) r.detail = "left at " + formatNumber(secs(a.broken)) + " s";
          break;
        case Stat::kEntersOnlyWhen:
          r.value = secs(a.reached);
          r.passed = a.entries > 0 && a.bad == 0;
          r.detail =
              std::to_string(a.entries) + " entries, " + std::to_string(a.bad) + " without " +
              s.when.signal +
              (a.first_bad >= 0 ? " (first at " + formatNumber(secs(a.first_bad)) + " s)" : "");
          break;
        case Stat::kHoldsFor:
          // ticks held: n ticks of 1 ms are n ms of holding (a tick stands for its period)
          r.value = static_cast<double>(a.longest) * kTick;
          r.passed = r.value + 1e-9 >= s.for_s;
          r.detail = a.longest == 0
                         ? "never held"
                         : "longest from " + formatNumber(secs(a.longest_end - a.longest + 1)) +
                               " s to " + formatNumber(secs(a.longest_end)) + " s; wanted " +
                               formatNumber(s.for_s) + " s";
          break;
        case Stat::kInOrder: {
          r.passed = a.next == s.sequence.size();
          r.value = r.passed ? secs(a.reached) : kNaN;
          std::string names;
          for (const auto& n : s.sequence) names += (names.empty() ? "" : ", ") + n;
          r.text_limit = names;
          r.text = true;
          r.detail = "reached " + std::to_string(a.next) + " of " +
                     std::to_string(s.sequence.size()) +
                     (r.passed ? "" : "; next missing: '" + s.sequence[a.next] + "'");
          break;
        }
        default:
          break;
      }
      if (s.stat != Stat::kLatency && !s.text) r.limit = s.limit;
      out.push_back(r);
      continue;
    }
    if (s.text) {
      r.text = true;
      r.text_limit = s.text_value;
      r.value = a.first_hit >= 0 ? static_cast<double>(a.first_hit) * kTick : kNaN;
      r.unit = "s";
      switch (s.stat) {
        case Stat::kVisits:
          r.passed = a.text_hits > 0;
          break;
        case Stat::kReaches:
          r.passed = a.last_hit;
          break;
        case Stat::kNever:
          r.passed = a.text_rows > 0 && a.text_hits == 0;
          break;
        case Stat::kAlways:
          r.passed = a.text_rows > 0 && a.text_hits == a.text_rows;
          break;
        case Stat::kTextAt:
          r.passed = a.at_seen && a.at_hit;
          r.value = a.at_hit ? 1.0 : 0.0;
          r.unit = "";
          break;
        default:
          break;
      }
      if (a.text_rows > 0) {
        // value: when it was first seen [s]; detail: how much of the window it took
        r.detail = "'" + s.text_value + "' in " +
                   formatNumber(std::round(1000.0 * static_cast<double>(a.text_hits) /
                                           static_cast<double>(a.text_rows)) /
                                10.0) +
                   " % of the window";
      }
      out.push_back(r);
      continue;
    }
    r.limit = s.limit;
    bool all = !a.channels.empty();
    double worst = kNaN, worst_score = -std::numeric_limits<double>::infinity();
    int worst_joint = -1;
    for (const Channel& c : a.channels) {
      double v = kNaN;
      switch (s.stat) {
        case Stat::kMax:
          v = c.max;
          break;
        case Stat::kMin:
          v = c.min;
          break;
        case Stat::kMaxAbs:
          v = c.max_abs;
          break;
        case Stat::kP2p:
          v = c.n ? c.max - c.min : kNaN;
          break;
        case Stat::kMean:
          v = c.n ? c.sum / static_cast<double>(c.n) : kNaN;
          break;
        case Stat::kRms:
          v = c.n ? std::sqrt(c.sum_sq / static_cast<double>(c.n)) : kNaN;
          break;
        case Stat::kFinal:
          v = c.final;
          break;
        case Stat::kAt:
          v = c.at;
          break;
        default:
          break;
      }
      const bool ok = compareHolds(s.compare, v, s.limit, s.tolerance);
      all = all && ok;
      // The worst channel: the largest for "below", the smallest for "above", the farthest
      // for "equals"; nan is worst of all.
      const double score = std::isnan(v)                  ? std::numeric_limits<double>::max()
                           : s.compare == Compare::kBelow ? v
                           : s.compare == Compare::kAbove ? -v
                                                          : std::abs(v - s.limit);
      if (score > worst_score) {
        worst_score = score;
        worst = v;
        worst_joint = c.ref.a - s.ref.a + 1;
      }
    }
    r.passed = all;
    r.value = worst;
    if (s.joints != 0 && a.channels.size() > 1)
      r.detail = "worst joint " + std::to_string(worst_joint);
    // Where a nan came from: the first tick of the window that had one.
    std::int64_t first_nan = -1;
    for (const Channel& c : a.channels) {
      if (c.first_nan >= 0 && (first_nan < 0 || c.first_nan < first_nan)) first_nan = c.first_nan;
    }
    if (std::isnan(worst) && first_nan >= 0) {
      if (!r.detail.empty()) r.detail += "; ";
      r.detail += s.signal +
                  " is nan from t = " + formatNumber(static_cast<double>(first_nan) * kTick) + " s";
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace remedi::scenarios
