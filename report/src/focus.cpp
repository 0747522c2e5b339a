#include "focus.hpp"

#include <cmath>
#include <cstdio>

namespace remedi::report::detail {
namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// The first column of a triple named by norm()/distance(): tip -> tip_x, ftraw -> ftraw_fx.
int tripleColumn(const RunLogReader& log, const std::string& group) {
  return log.column(group == "ftraw" ? "ftraw_fx" : group + "_x");
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  const auto e = s.find_last_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

// Joint numbers 1..7 of a `joints` key: all (or missing), a number, a list.
std::vector<int> jointsOf(const YAML::Node& node) {
  std::vector<int> j;
  if (!node || (node.IsScalar() && node.as<std::string>() == "all")) {
    for (int i = 1; i <= 7; ++i) j.push_back(i);
  } else if (node.IsScalar()) {
    j.push_back(node.as<int>());
  } else if (node.IsSequence()) {
    for (const auto& n : node) j.push_back(n.as<int>());
  }
  return j;
}

// The signals of a spec's `signal` key; empty when the log cannot evaluate it.
std::vector<ScalarSignal> parseSignal(const std::string& signal, const YAML::Node& joints,
                                      const RunLogReader& log) {
  std::vector<ScalarSignal> out;
  const bool per_joint =
      signal == "following_error" || signal == "q" || signal == "qd" || signal == "tau";
  if (per_joint) {
    for (int j : jointsOf(joints)) {
      ScalarSignal s;
      if (signal == "following_error") {
        s.kind = ScalarSignal::Kind::kFollowing;
        s.a = log.column("q" + std::to_string(j));
        s.b = log.column("qd" + std::to_string(j));
        if (s.a < 0 || s.b < 0) return {};
      } else {
        s.a = log.column(signal + std::to_string(j));
        if (s.a < 0) return {};
      }
      out.push_back(s);
    }
    return out;
  }
  const auto open = signal.find('(');
  if (open != std::string::npos && signal.back() == ')') {
    const std::string fn = trim(signal.substr(0, open));
    const std::string args = signal.substr(open + 1, signal.size() - open - 2);
    ScalarSignal s;
    if (fn == "norm") {
      s.kind = ScalarSignal::Kind::kNorm;
      s.a = tripleColumn(log, trim(args));
    } else if (fn == "distance") {
      const auto comma = args.find(',');
      if (comma == std::string::npos) return {};
      s.kind = ScalarSignal::Kind::kDistance;
      s.a = tripleColumn(log, trim(args.substr(0, comma)));
      s.b = tripleColumn(log, trim(args.substr(comma + 1)));
      if (s.b < 0) return {};
    } else {
      return {};
    }
    if (s.a < 0) return {};
    out.push_back(s);
    return out;
  }
  ScalarSignal s;
  s.a = log.column(signal);
  if (s.a < 0) return {};
  out.push_back(s);
  return out;
}

// A condition from a mapping with signal and below*/above*/equals* (+ tolerance*).
RowCondition parseCondition(const YAML::Node& node, const RunLogReader& log) {
  RowCondition c;
  if (!node || !node.IsMap() || !node["signal"]) return c;
  const std::string signal = node["signal"].as<std::string>();
  if (signal == "state" || signal == "fault") {
    c.text = true;
    c.text_col = log.column(signal);
    const YAML::Node eq = node["equals"];
    if (c.text_col < 0 || !eq || !eq.IsScalar()) return c;
    c.text_value = eq.as<std::string>();
    c.valid = true;
    return c;
  }
  c.signals = parseSignal(signal, node["joints"], log);
  if (c.signals.empty()) return c;
  bool have = false;
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    auto starts = [&](const char* p) { return key.rfind(p, 0) == 0; };
    if (!kv.second.IsScalar()) continue;
    if (starts("below")) {
      c.compare = RowCondition::Compare::kBelow;
      c.limit = kv.second.as<double>();
      have = true;
    } else if (starts("above")) {
      c.compare = RowCondition::Compare::kAbove;
      c.limit = kv.second.as<double>();
      have = true;
    } else if (starts("equals")) {
      c.compare = RowCondition::Compare::kEquals;
      c.limit = kv.second.as<double>();
      have = true;
    } else if (starts("tolerance")) {
      c.tolerance = kv.second.as<double>();
    }
  }
  c.valid = have;
  return c;
}

double number(const YAML::Node& n, double fallback) {
  return n && n.IsScalar() ? n.as<double>() : fallback;
}

}  // namespace

double ScalarSignal::value(const RunLogReader& log) const {
  switch (kind) {
    case Kind::kColumn:
      return log.value(a);
    case Kind::kFollowing:
      return log.value(b) - log.value(a);
    case Kind::kNorm:
      return std::sqrt(log.value(a) * log.value(a) + log.value(a + 1) * log.value(a + 1) +
                       log.value(a + 2) * log.value(a + 2));
    case Kind::kDistance: {
      const double dx = log.value(a) - log.value(b), dy = log.value(a + 1) - log.value(b + 1),
                   dz = log.value(a + 2) - log.value(b + 2);
      return std::sqrt(dx * dx + dy * dy + dz * dz);
    }
  }
  return kNan;
}

bool RowCondition::holds(const RunLogReader& log) const {
  if (text) return log.text(text_col) == text_value;
  for (const ScalarSignal& s : signals) {
    const double v = s.value(log);
    bool ok = false;
    switch (compare) {
      case Compare::kBelow:
        ok = v < limit;
        break;
      case Compare::kAbove:
        ok = v > limit;
        break;
      case Compare::kEquals:
        ok = std::abs(v - limit) <= tolerance;
        break;
    }
    if (!ok) return false;  // nan fails, as in the runner
  }
  return true;
}

std::string secondsText(double s) {
  char buf[64];
  if (s != 0.0 && std::abs(s) < 0.1) {
    std::snprintf(buf, sizeof buf, "%.6g ms", s * 1000.0);
  } else {
    std::snprintf(buf, sizeof buf, "%.6g s", s);
  }
  return buf;
}

FocusFinder::FocusFinder(const YAML::Node& spec, const RunLogReader& log, bool passed,
                         double duration) {
  to_ = duration;
  if (!spec || !spec.IsMap()) return;
  if (spec["summary"]) {
    window_text_ = "after the run (summary.json " + spec["summary"].as<std::string>() + ")";
    return;
  }
  const std::string stat = spec["stat"] ? spec["stat"].as<std::string>() : "";
  from_ = number(spec["from"], 0.0);
  to_ = number(spec["to"], duration);
  window_text_ = secondsText(from_) + " to " + secondsText(to_);
  fixed_ = from_;
  cond_ = parseCondition(spec, log);
  if (stat == "at") {
    fixed_ = number(spec["at"], from_);
    window_text_ = "at " + secondsText(fixed_);
    mode_ = Mode::kFixed;
    return;
  }
  if (stat == "final" || stat == "reaches") {
    fixed_ = to_;
    mode_ = Mode::kFixed;
    return;
  }
  if (stat == "latency") {
    const YAML::Node since = spec["since"];
    const double within = number(spec["within"], 0.0);
    mode_ = Mode::kFixed;
    if (since && since.IsScalar()) {
      fixed_ = since.as<double>();
      window_text_ = "since " + secondsText(fixed_) + ", within " + secondsText(within);
    } else {
      trigger_ = parseCondition(since, log);
      window_text_ = "since " +
                     (since && since["signal"] ? since["signal"].as<std::string>() : "") +
                     " (first in " + window_text_ + "), within " + secondsText(within);
      if (trigger_.valid) mode_ = Mode::kTrigger;
    }
    return;
  }
  if (!cond_.valid) {
    mode_ = Mode::kFixed;
    return;
  }
  const bool below = cond_.compare == RowCondition::Compare::kBelow;
  const bool above = cond_.compare == RowCondition::Compare::kAbove;
  if (stat == "max" || stat == "max_abs" || stat == "p2p") {
    abs_ = stat == "max_abs";
    mode_ = (!passed && below && stat != "p2p") ? Mode::kFirstBreakElseArgMax : Mode::kArgMax;
  } else if (stat == "min") {
    mode_ = (!passed && above) ? Mode::kFirstBreakElseArgMin : Mode::kArgMin;
  } else if (stat == "always") {
    mode_ = passed ? Mode::kFixed : Mode::kFirstBreak;
  } else if (stat == "never" || stat == "visits") {
    mode_ = Mode::kFirstHold;
  } else {
    mode_ = Mode::kFixed;  // mean, rms, stays, in_order, enters_only_when: the window
  }
}

void FocusFinder::feed(const RunLogReader& log) {
  if (mode_ == Mode::kNone || mode_ == Mode::kFixed) return;
  const double t = log.t();
  if (t < from_ - 1e-9 || t > to_ + 1e-9) return;
  switch (mode_) {
    case Mode::kTrigger:
      if (std::isnan(found_t_) && trigger_.holds(log)) found_t_ = t;
      return;
    case Mode::kFirstBreak:
      if (std::isnan(found_t_) && !cond_.holds(log)) found_t_ = t;
      return;
    case Mode::kFirstHold:
      if (std::isnan(found_t_) && cond_.holds(log)) found_t_ = t;
      return;
    default:
      break;
  }
  // Extremes over the selected joints; a break of "below" is the first tick at or above.
  const bool want_max = mode_ == Mode::kArgMax || mode_ == Mode::kFirstBreakElseArgMax;
  if ((mode_ == Mode::kFirstBreakElseArgMax || mode_ == Mode::kFirstBreakElseArgMin) &&
      std::isnan(found_t_)) {
    for (const ScalarSignal& s : cond_.signals) {
      const double v = abs_ ? std::abs(s.value(log)) : s.value(log);
      const bool broken = want_max ? !(v < cond_.limit) : !(v > cond_.limit);
      if (broken) {
        found_t_ = t;
        break;
      }
    }
  }
  for (const ScalarSignal& s : cond_.signals) {
    const double v = abs_ ? std::abs(s.value(log)) : s.value(log);
    if (!std::isfinite(v)) continue;
    if (std::isnan(best_) || (want_max ? v > best_ : v < best_)) {
      best_ = v;
      best_t_ = t;
    }
  }
}

double FocusFinder::focus() const {
  switch (mode_) {
    case Mode::kNone:
      return kNan;
    case Mode::kFixed:
      return fixed_;
    case Mode::kArgMax:
    case Mode::kArgMin:
      return std::isnan(best_t_) ? from_ : best_t_;
    case Mode::kFirstBreakElseArgMax:
    case Mode::kFirstBreakElseArgMin:
      if (!std::isnan(found_t_)) return found_t_;
      return std::isnan(best_t_) ? from_ : best_t_;
    default:
      return std::isnan(found_t_) ? from_ : found_t_;
  }
}

}  // namespace remedi::report::detail
