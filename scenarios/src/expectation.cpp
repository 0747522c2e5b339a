#include "remedi/scenarios/expectation.hpp"

#include <cmath>
#include <cstring>

namespace remedi::scenarios {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kTick = 0.001;  // [s]

bool holds(Compare c, double value, double limit, double tolerance) {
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

}  // namespace

const char* toString(Stat s) {
  switch (s) {
    case Stat::kMax:
      return "max";
    case Stat::kMin:
      return "min";
    case Stat::kMaxAbs:
      return "max_abs";
    case Stat::kMean:
      return "mean";
    case Stat::kRms:
      return "rms";
    case Stat::kFinal:
      return "final";
    case Stat::kAt:
      return "at";
    case Stat::kVisits:
      return "visits";
    case Stat::kReaches:
      return "reaches";
    case Stat::kNever:
      return "never";
    case Stat::kAlways:
      return "always";
    case Stat::kTextAt:
      return "at";
  }
  return "?";
}

const char* toString(Compare c) {
  switch (c) {
    case Compare::kBelow:
      return "below";
    case Compare::kAbove:
      return "above";
    case Compare::kEquals:
      return "equals";
  }
  return "?";
}

bool isPerJointSignal(const std::string& signal) {
  return signal == "following_error" || signal == "q" || signal == "qd" || signal == "tau";
}

ExpectationChecker::ExpectationChecker(const std::vector<ExpectationSpec>& specs)
    : specs_(specs), acc_(specs.size()) {
  for (std::size_t e = 0; e < specs.size(); ++e) {
    const ExpectationSpec& s = specs[e];
    if (s.text) continue;
    if (isPerJointSignal(s.signal)) {
      const int base = s.signal == "qd" ? col::kQd : s.signal == "tau" ? col::kTau : col::kQ;
      for (int j = 0; j < kNumJoints; ++j) {
        if (!(s.joints & (1u << j))) continue;
        Channel c;
        c.column = base + j;
        c.following = s.signal == "following_error";
        acc_[e].channels.push_back(c);
      }
    } else {
      Channel c;
      c.column = findNumericColumn(s.signal);
      acc_[e].channels.push_back(c);
    }
  }
}

void ExpectationChecker::update(std::int64_t tick, const LogRow& row) {
  for (std::size_t e = 0; e < specs_.size(); ++e) {
    const ExpectationSpec& s = specs_[e];
    Acc& a = acc_[e];
    const bool at_now = tick == s.at_tick;
    const bool in_window = tick >= s.from_tick && tick <= s.to_tick;
    if (!in_window && !at_now) continue;
    if (s.text) {
      const char* value = s.signal == "state" ? row.state : row.fault;
      const bool hit = std::strcmp(value, s.text_value.c_str()) == 0;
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
      const double v =
          c.following ? row.v[c.column + (col::kQd - col::kQ)] - row.v[c.column] : row.v[c.column];
      if (at_now) c.at = v;
      if (!in_window) continue;
      c.max = std::max(c.max, v);
      c.min = std::min(c.min, v);
      c.max_abs = std::max(c.max_abs, std::abs(v));
      if (std::isnan(v)) c.max = c.min = c.max_abs = kNaN;  // nan must not pass silently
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
    if (s.text) {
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
      const bool ok = holds(s.compare, v, s.limit, s.tolerance);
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
        worst_joint = c.column -
                      (s.signal == "qd"    ? col::kQd
                       : s.signal == "tau" ? col::kTau
                                           : col::kQ) +
                      1;
      }
    }
    r.passed = all;
    r.value = worst;
    if (s.joints != 0 && a.channels.size() > 1)
      r.detail = "worst joint " + std::to_string(worst_joint);
    out.push_back(r);
  }
  return out;
}

}  // namespace remedi::scenarios
