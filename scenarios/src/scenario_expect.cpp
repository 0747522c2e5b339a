// expect: the checks judged at the end of a run (expectation.hpp evaluates them).
#include <limits>

#include "remedi/scenarios/runner_state.hpp"
#include "remedi/scenarios/scenario_parse.hpp"
#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string signalList() {
  return "following_error, q, qd, tau (per joint, with joints), state, fault, or a numeric "
         "column of log.csv (t, q1..q7, qd1..qd7, tau1..tau7, tip_x..tip_qz, ref_x..ref_qz, "
         "sd_x..sd_qz, f_x..m_z, fc_x..fc_z, indent, pedal, coupled, estop, arm_secured, "
         "drives, brakes)";
}

std::string jointsText(JointMask m) {
  if (m == kAllJoints) return "[all]";
  std::string out;
  for (int j = 0; j < kNumJoints; ++j) {
    if (m & (1u << j)) out += (out.empty() ? "" : ",") + std::to_string(j + 1);
  }
  return "[" + out + "]";
}

std::string defaultName(const ExpectationSpec& e) {
  std::string s = e.signal + (e.joints ? jointsText(e.joints) : "");
  if (e.stat == Stat::kAt || e.stat == Stat::kTextAt) {
    s += " at " + formatNumber(e.at_s) + " s";
  } else {
    s += std::string(" ") + toString(e.stat) + " over [" + formatNumber(e.from_s) + ", " +
         formatNumber(e.to_s) + "] s";
  }
  if (e.text) return s + " '" + e.text_value + "'";
  s += std::string(" ") + toString(e.compare) + " " + formatNumber(e.limit);
  if (siSuffix(e.dim)[0]) s += std::string(" ") + siSuffix(e.dim);
  if (e.compare == Compare::kEquals && e.tolerance > 0) {
    s += " +- " + formatNumber(e.tolerance);
  }
  return s;
}

ExpectationSpec parseOne(const Source& src, const YAML::Node& node, const std::string& path,
                         const Scenario& sc) {
  const MapReader r(src, node, path,
                    {"name", "signal", "joints", "stat", "at", "from", "to", "below@any",
                     "above@any", "equals@any", "tolerance@any"});
  ExpectationSpec e;
  if (!r.has("signal")) r.failMissing("signal", signalList());
  e.signal = r.string("signal");
  e.text = e.signal == "state" || e.signal == "fault";
  const bool per_joint = isPerJointSignal(e.signal);
  if (per_joint) {
    e.joints = parseJoints(r, "joints");
    e.dim = e.signal == "tau" ? Dimension::kTorque : Dimension::kAngle;
  } else if (!e.text) {
    const int c = findNumericColumn(e.signal);
    if (c < 0) r.fail("signal", signalList(), describe(r.get("signal")));
    e.dim = numericColumns()[c].dim;
  }
  if (!per_joint && r.has("joints")) {
    r.fail("joints", "no joints for signal '" + e.signal + "' (only following_error, q, qd, tau)",
           describe(r.get("joints")));
  }

  if (!r.has("stat")) {
    r.failMissing("stat", e.text ? "visits, reaches, never, always or at"
                                 : "max, min, max_abs, mean, rms, final or at");
  }
  if (e.text) {
    const std::string s = r.choice("stat", {"visits", "reaches", "never", "always", "at"});
    e.stat = s == "visits"    ? Stat::kVisits
             : s == "reaches" ? Stat::kReaches
             : s == "never"   ? Stat::kNever
             : s == "always"  ? Stat::kAlways
                              : Stat::kTextAt;
  } else {
    const std::string s = r.choice("stat", {"max", "min", "max_abs", "mean", "rms", "final", "at"});
    e.stat = s == "max"       ? Stat::kMax
             : s == "min"     ? Stat::kMin
             : s == "max_abs" ? Stat::kMaxAbs
             : s == "mean"    ? Stat::kMean
             : s == "rms"     ? Stat::kRms
             : s == "final"   ? Stat::kFinal
                              : Stat::kAt;
  }
  const bool at = e.stat == Stat::kAt || e.stat == Stat::kTextAt;
  e.at_tick = -1;
  if (at) {
    if (!r.has("at")) r.failMissing("at", "the time in s at which to look (with stat: at)");
    for (const char* k : {"from", "to"}) {
      if (r.has(k)) r.fail(k, "no window with stat: at", describe(r.get(k)));
    }
    e.at_s = readTime(r, "at", 0.0, sc.duration_s, e.at_tick);
    e.from_s = e.to_s = e.at_s;
    e.from_tick = e.to_tick = e.at_tick;
  } else {
    if (r.has("at")) r.fail("at", "no 'at' unless stat: at", describe(r.get("at")));
    e.from_s = readTimeOr(r, "from", 0.0, 0.0, sc.duration_s, e.from_tick);
    e.to_s = readTimeOr(r, "to", sc.duration_s, 0.0, sc.duration_s, e.to_tick);
    if (e.to_s < e.from_s) {
      r.fail("to", "a window end >= from (" + formatNumber(e.from_s) + " s)",
             describe(r.get("to")));
    }
  }

  if (e.text) {
    for (const char* k : {"below", "above", "tolerance"}) {
      if (r.has(k)) {
        r.fail(r.quantityKey(k), "equals: <name> for signal " + e.signal,
               "'" + r.quantityKey(k) + "'");
      }
    }
    if (!r.has("equals")) r.failMissing("equals", "the " + e.signal + " name to look for");
    if (r.quantityKey("equals") != "equals") {
      r.fail(r.quantityKey("equals"), "'equals' (a name has no unit)", "a unit suffix");
    }
    const YAML::Node v = r.node()["equals"];
    if (!v.IsScalar()) src.fail(v, r.keyPath("equals"), "a name", describe(v));
    e.text_value = v.Scalar();
    if (e.signal == "state" && !isStateName(e.text_value)) {
      std::string names;
      for (const char* n : kStateNames) names += (names.empty() ? "" : ", ") + std::string(n);
      src.fail(v, r.keyPath("equals"), "a state name: " + names, describe(v));
    }
  } else {
    int n = 0;
    for (const char* k : {"below", "above", "equals"}) n += r.has(k);
    if (n != 1) {
      if (n == 0) r.failMissing("below", "exactly one of below, above or equals (with a unit)");
      r.fail(r.has("below") ? r.quantityKey("below") : r.quantityKey("above"),
             "exactly one of below, above or equals", "more than one");
    }
    const char* which = r.has("below") ? "below" : r.has("above") ? "above" : "equals";
    e.compare = r.has("below")   ? Compare::kBelow
                : r.has("above") ? Compare::kAbove
                                 : Compare::kEquals;
    e.limit = r.quantityAs(which, e.dim, -kInf, kInf);
    if (r.has("tolerance")) {
      if (e.compare != Compare::kEquals) {
        r.fail(r.quantityKey("tolerance"), "a tolerance only with equals",
               "one with " + std::string(which));
      }
      e.tolerance = r.quantityAs("tolerance", e.dim, 0.0, kInf);
    }
  }
  e.name = r.has("name") ? r.string("name") : defaultName(e);
  return e;
}

}  // namespace

std::vector<ExpectationSpec> parseExpectations(const Source& src, const YAML::Node& node,
                                               const Scenario& sc) {
  std::vector<ExpectationSpec> out;
  if (!node.IsDefined() || node.IsNull()) return out;
  if (!node.IsSequence()) src.fail(node, "expect", "a list of expectations", describe(node));
  for (std::size_t i = 0; i < node.size(); ++i) {
    out.push_back(parseOne(src, node[i], "expect[" + std::to_string(i) + "]", sc));
  }
  return out;
}

}  // namespace remedi::scenarios::detail
