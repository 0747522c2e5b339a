// expect: the checks judged at the end of a run (expectation.hpp evaluates them).
#include <limits>

#include <algorithm>
#include <regex>

#include "remedi/controller/monitoring.hpp"
#include "remedi/scenarios/imaging_columns.hpp"
#include "remedi/scenarios/run_result.hpp"
#include "remedi/scenarios/runner_state.hpp"
#include "remedi/scenarios/scenario_parse.hpp"
#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string signalList() {
  return "following_error, q, qd, tau (per joint, with joints), state, fault, a numeric "
         "column of log.csv (t, q1..q7, qd1..qd7, tau1..tau7, tip_x..tip_qz, ref_x..ref_qz, "
         "sd_x..sd_qz, f_x..m_z, fc_x..fc_z, indent, pedal, coupled, estop, arm_secured, "
         "drives, brakes, xm_x..xm_z, fm_x..fm_z, xm_qw..xm_qz, ftraw_fx..ftraw_mz, "
         "fkqd_x..fkqd_z, rccs_refused), norm(G) or distance(G, H) with G, H one of tip, ref, "
         "sd, fkqd (positions, S0), xm (M0), f, fc (forces, S0), fm (M0), ftraw (F/T frame), m "
         "(moments); or, instead of a signal, summary: a path of summary.json";
}

// Vector groups of three columns for norm() and distance().
struct Group {
  const char* name;
  int column;
  Dimension dim;
};
constexpr Group kGroups[] = {
    {"tip", col::kTip, Dimension::kLength},   {"ref", col::kRef, Dimension::kLength},
    {"sd", col::kSd, Dimension::kLength},     {"f", col::kF, Dimension::kForce},
    {"m", col::kF + 3, Dimension::kTorque},   {"fc", col::kFc, Dimension::kForce},
    {"xm", col::kXm, Dimension::kLength},     {"fm", col::kFm, Dimension::kForce},
    {"fkqd", col::kFkQd, Dimension::kLength}, {"ftraw", col::kFtRaw, Dimension::kForce},
};

const Group* findGroup(std::string name) {
  while (!name.empty() && name.front() == ' ') name.erase(0, 1);
  while (!name.empty() && name.back() == ' ') name.pop_back();
  for (const Group& g : kGroups) {
    if (name == g.name) return &g;
  }
  return nullptr;
}

// A scalar or text signal by name; false when there is none. Per-joint signals are not
// scalar and are handled by the caller.
bool resolveSignal(const std::string& name, SignalRef& ref, Dimension& dim) {
  if (name == "state" || name == "fault") {
    ref.kind = name == "state" ? SignalRef::Kind::kState : SignalRef::Kind::kFault;
    dim = Dimension::kNone;
    return true;
  }
  if (const int u = usColumn(name); u >= 0) {  // imaging_columns.hpp: a fraction, 0..1
    ref.kind = SignalRef::Kind::kColumn;
    ref.a = col::kUs + u;
    dim = Dimension::kNone;
    return true;
  }
  const int c = findNumericColumn(name);
  if (c >= 0) {
    ref.kind = SignalRef::Kind::kColumn;
    ref.a = c;
    dim = numericColumns()[c].dim;
    return true;
  }
  const auto open = name.find('('), close = name.rfind(')');
  if (open == std::string::npos || close != name.size() - 1) return false;
  const std::string fn = name.substr(0, open), args = name.substr(open + 1, close - open - 1);
  if (fn == "norm") {
    const Group* g = findGroup(args);
    if (!g) return false;
    ref.kind = SignalRef::Kind::kNorm;
    ref.a = g->column;
    dim = g->dim;
    return true;
  }
  if (fn == "distance") {
    const auto comma = args.find(',');
    if (comma == std::string::npos) return false;
    const Group* g = findGroup(args.substr(0, comma));
    const Group* h = findGroup(args.substr(comma + 1));
    if (!g || !h || g->dim != h->dim) return false;
    ref.kind = SignalRef::Kind::kDistance;
    ref.a = g->column;
    ref.b = h->column;
    dim = g->dim;
    return true;
  }
  return false;
}

std::string jointsText(JointMask m) {
  if (m == kAllJoints) return "[all]";
  std::string out;
  for (int j = 0; j < kNumJoints; ++j) {
    if (m & (1u << j)) out += (out.empty() ? "" : ",") + std::to_string(j + 1);
  }
  return "[" + out + "]";
}

std::string conditionText(const Condition& c) {
  if (c.ref.text()) return c.signal + " '" + c.text_value + "'";
  std::string s = c.signal + " " + toString(c.compare) + " " + formatNumber(c.limit);
  if (siSuffix(c.dim)[0]) s += std::string(" ") + siSuffix(c.dim);
  return s;
}

std::string defaultName(const ExpectationSpec& e) {
  std::string s = e.signal + (e.joints ? jointsText(e.joints) : "");
  if (e.stat == Stat::kAt || e.stat == Stat::kTextAt) {
    s += " at " + formatNumber(e.at_s) + " s";
  } else {
    s += std::string(" ") + toString(e.stat) + " over [" + formatNumber(e.from_s) + ", " +
         formatNumber(e.to_s) + "] s";
  }
  if (e.stat == Stat::kInOrder) {
    std::string names;
    for (const auto& n : e.sequence) names += (names.empty() ? "" : ", ") + n;
    return s + " [" + names + "]";
  }
  if (e.text) {
    s += " '" + e.text_value + "'";
  } else {
    s += std::string(" ") + toString(e.compare) + " " + formatNumber(e.limit);
    if (siSuffix(e.dim)[0]) s += std::string(" ") + siSuffix(e.dim);
    if (e.compare == Compare::kEquals && e.tolerance > 0) {
      s += " +- " + formatNumber(e.tolerance);
    }
  }
  if (e.stat == Stat::kLatency) {
    s += " within " + formatNumber(e.within_s) + " s of " +
         (e.since_is_condition ? conditionText(e.since) : "t = " + formatNumber(e.since_s) + " s");
  }
  if (e.stat == Stat::kEntersOnlyWhen) s += " only when " + conditionText(e.when);
  if (e.stat == Stat::kHoldsFor) s += " for " + formatNumber(e.for_s) + " s";
  return s;
}

// The names a text value may take: the PC side's states, or a fault code with its joint.
// Returns the name's code (log_columns.hpp), which the log rows are compared with.
int textCode(const Source& src, const YAML::Node& v, const std::string& key,
             const std::string& signal, const Scenario& sc) {
  const std::string& name = v.Scalar();
  if (signal == "state") {
    if (isStateName(name, sc.pc_side)) {
      if (sc.pc_side == PcSide::kJointLevel) return kJointLevelStateCode;
      for (int i = 0; i < kNumArmStates; ++i) {
        if (name == stateName(static_cast<ArmState>(i))) return stateCode(static_cast<ArmState>(i));
      }
    }
    std::string names;
    for (const char* n : stateNames(sc.pc_side))
      names += (names.empty() ? "" : ", ") + std::string(n);
    src.fail(v, key, "a state name of pc_side " + std::string(toString(sc.pc_side)) + ": " + names,
             describe(v));
  }
  if (name.empty()) return kNoFaultCode;  // no fault
  const auto colon = name.find(':');
  const std::string code = name.substr(0, colon);
  int known = -1;
  for (int i = 1; i < kNumFaultCodes; ++i) {
    if (code == toString(static_cast<FaultCode>(i))) known = i;
  }
  const bool joint_ok =
      colon == std::string::npos || (name.size() == colon + 3 && name[colon + 1] == 'j' &&
                                     name[colon + 2] >= '1' && name[colon + 2] <= '7');
  if (known < 0 || !joint_ok) {
    std::string codes;
    for (int i = 1; i < kNumFaultCodes; ++i) {
      codes += (codes.empty() ? "" : ", ") + std::string(toString(static_cast<FaultCode>(i)));
    }
    src.fail(v, key, "'' (no fault) or a fault code, ':jN' (N = 1..7) for a joint's: " + codes,
             describe(v));
  }
  const int joint = colon == std::string::npos ? -1 : name[colon + 2] - '1';
  return faultCode(static_cast<FaultCode>(known), joint);
}

// below/above/equals (+ tolerance) of a numeric signal, or equals of a text one, into `c`.
void readCondition(const MapReader& r, Condition& c, const Scenario& sc) {
  const bool text = c.ref.text();
  if (text) {
    for (const char* k : {"below", "above", "tolerance"}) {
      if (r.has(k)) {
        r.fail(r.quantityKey(k), "equals: <name> for signal " + c.signal,
               "'" + r.quantityKey(k) + "'");
      }
    }
    if (!r.has("equals")) r.failMissing("equals", "the " + c.signal + " name to look for");
    if (r.quantityKey("equals") != "equals") {
      r.fail(r.quantityKey("equals"), "'equals' (a name has no unit)", "a unit suffix");
    }
    const YAML::Node v = r.node()["equals"];
    if (!v.IsScalar()) r.source().fail(v, r.keyPath("equals"), "a name", describe(v));
    c.text_code = textCode(r.source(), v, r.keyPath("equals"), c.signal, sc);
    c.text_value = v.Scalar();
    return;
  }
  int n = 0;
  for (const char* k : {"below", "above", "equals"}) n += r.has(k);
  if (n != 1) {
    if (n == 0) r.failMissing("below", "exactly one of below, above or equals (with a unit)");
    r.fail(r.has("below") ? r.quantityKey("below") : r.quantityKey("above"),
           "exactly one of below, above or equals", "more than one");
  }
  const char* which = r.has("below") ? "below" : r.has("above") ? "above" : "equals";
  c.compare = r.has("below")   ? Compare::kBelow
              : r.has("above") ? Compare::kAbove
                               : Compare::kEquals;
  c.limit = r.quantityAs(which, c.dim, -kInf, kInf);
  if (r.has("tolerance")) {
    if (c.compare != Compare::kEquals) {
      r.fail(r.quantityKey("tolerance"), "a tolerance only with equals",
             "one with " + std::string(which));
    }
    c.tolerance = r.quantityAs("tolerance", c.dim, 0.0, kInf);
  }
}

// `since: {signal: ..., above: ...}` or `when: {...}`: a condition on a scalar or text signal.
Condition parseSubCondition(const Source& src, const YAML::Node& node, const std::string& path,
                            const Scenario& sc) {
  const MapReader r(src, node, path, specsOf(conditionKeys()));
  Condition c;
  if (!r.has("signal")) r.failMissing("signal", "a scalar or text signal");
  c.signal = r.string("signal");
  if (isPerJointSignal(c.signal) || !resolveSignal(c.signal, c.ref, c.dim)) {
    r.fail("signal",
           "a scalar or text signal (" + std::string("state, fault, a numeric column, norm(G), "
                                                     "distance(G, H); not a per-joint signal)"),
           describe(r.get("signal")));
  }
  readCondition(r, c, sc);
  return c;
}

// `stat:` one of `names` (the stats of the signal's kind) as its Stat.
Stat statFrom(const MapReader& r, const std::vector<const char*>& names, bool text) {
  std::string list;
  for (const char* n : names) list += (list.empty() ? "" : ", ") + std::string(n);
  const YAML::Node n = r.get("stat");
  if (n.IsScalar()) {
    for (const StatInfo& st : kStats) {
      if ((text ? st.text : st.numeric) && n.Scalar() == st.name) return st.stat;
    }
  }
  r.fail("stat", "one of: " + list, describe(n));
}

// The keys, declared once for the reader (MapReader) and the docs.
constexpr KeyDoc kExpectationKeys[] = {
    {"name", nullptr, "string", "generated from the other keys",
     "shown in the report and summary.json"},
    {"signal", nullptr, "see below", "required", "what is checked"},
    {"joints", nullptr, "joints", "`all`", "only for per-joint signals"},
    {"stat", nullptr, "see below", "required", "the statistic"},
    {"at", nullptr, "s", "required with `stat: at`", "the instant"},
    {"from", nullptr, "s", "0", "the window's start, included (not with `stat: at`)"},
    {"to", nullptr, "s", "duration", "the window's end, included (not with `stat: at`)"},
    {"below@any", "`below_<unit>`", "number",
     "exactly one of below, above, equals for "
     "numeric signals",
     "value < limit"},
    {"above@any", "`above_<unit>`", "number", "—", "value > limit"},
    {"equals@any", "`equals_<unit>`, `equals`", "number; a name for text signals",
     "required for text signals",
     "\\|value − limit\\| ≤ tolerance; the state or fault looked for (a list of names with "
     "`in_order`)"},
    {"tolerance@any", "`tolerance_<unit>`", "number ≥ 0", "0", "only with `equals`"},
    {"since", nullptr, "s, or a condition", "required with `latency`",
     "the trigger: a time, or the first tick in the window at which a condition holds"},
    {"within", nullptr, "s", "required with `latency`", "the largest latency allowed"},
    {"when", nullptr, "a condition", "required with `enters_only_when`", "the guard"},
    {"for", nullptr, "s", "required with `holds_for`",
     "the shortest unbroken stretch the condition must hold"},
};
constexpr KeyDoc kSummaryExpectationKeys[] = {
    {"name", nullptr, "string", "`summary PATH max N`", "as above"},
    {"summary", nullptr, "path", "required",
     "keys joined by dots, array elements by `[i]` from 0: `rccs.refused`, "
     "`metrics.hal_errors`, `teleop.couplings`, `teleop.forward_link.lost`, "
     "`teleop.feedback_saturated_ticks`, `metrics.tau_max_abs_Nm[2]`, `link.timeouts`"},
    {"max", nullptr, "number", "exactly one of max, min, equals",
     "value ≤ max (inclusive: counters)"},
    {"min", nullptr, "number", "—", "value ≥ min"},
    {"equals", nullptr, "number", "—", "\\|value − equals\\| ≤ tolerance"},
    {"tolerance", nullptr, "number ≥ 0", "0", "only with `equals`"},
};
constexpr KeyDoc kConditionKeys[] = {
    {"signal", nullptr, "a scalar or text signal", "required",
     "not a per-joint one (name a joint's column: `q3`)"},
    {"below@any", "`below_<unit>`", "number", "exactly one of below, above, equals",
     "value < limit"},
    {"above@any", "`above_<unit>`", "number", "—", "value > limit"},
    {"equals@any", "`equals_<unit>`, `equals`", "number; a name for text signals", "—",
     "\\|value − limit\\| ≤ tolerance; the state or fault"},
    {"tolerance@any", "`tolerance_<unit>`", "number ≥ 0", "0", "only with `equals`"},
};

// `summary: PATH` with exactly one of max, min, equals (+ tolerance), inclusive, in the units
// the summary's key names (counts, _s, _N, _mm ...): a value of summary.json after the run.
ExpectationSpec parseSummary(const Source& src, const YAML::Node& node, const std::string& path,
                             const Scenario& sc) {
  const MapReader r(src, node, path, specsOf(summaryExpectationKeys()));
  ExpectationSpec e;
  const YAML::Node p = r.get("summary");
  if (!p.IsScalar() || p.Scalar().empty()) {
    r.fail("summary", "a path of summary.json (rccs.refused, teleop.forward_link.lost ...)",
           describe(p));
  }
  e.summary = p.Scalar();
  const std::vector<std::string> paths = summaryValuePaths(sc);
  if (std::find(paths.begin(), paths.end(), e.summary) == paths.end()) {
    // The list, arrays folded: metrics.tau_max_abs_Nm[i] for [0] .. [6].
    std::vector<std::string> names;
    const std::regex index(R"(\[[0-9]+\])");
    for (const std::string& q : paths) {
      std::string folded = std::regex_replace(q, index, "[i]");
      if (std::find(names.begin(), names.end(), folded) == names.end()) names.push_back(folded);
    }
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    r.fail("summary",
           "a number of this scenario's summary.json by path (arrays from [0]; link only with "
           "--hal): " +
               list,
           "'" + e.summary + "'");
  }
  const int n = r.has("max") + r.has("min") + r.has("equals");
  if (n != 1) {
    if (n == 0) r.failMissing("max", "exactly one of max, min or equals");
    r.fail(r.has("max") ? "max" : "min", "exactly one of max, min or equals", "more than one");
  }
  const char* which = r.has("max") ? "max" : r.has("min") ? "min" : "equals";
  e.summary_bound = r.has("max")   ? SummaryBound::kMax
                    : r.has("min") ? SummaryBound::kMin
                                   : SummaryBound::kEquals;
  e.limit = r.number(which, -kInf, kInf);
  if (r.has("tolerance")) {
    if (e.summary_bound != SummaryBound::kEquals) {
      r.fail("tolerance", "a tolerance only with equals", "one with " + std::string(which));
    }
    e.tolerance = r.number("tolerance", 0.0, kInf);
  }
  e.signal = "summary";
  e.from_s = 0.0;
  e.to_s = sc.duration_s;
  e.from_tick = e.to_tick = e.at_tick = -1;  // never accumulated
  std::string name = "summary " + e.summary + " " + which + " " + formatNumber(e.limit);
  if (e.tolerance > 0.0) name += " +- " + formatNumber(e.tolerance);
  e.name = r.has("name") ? r.string("name") : name;
  return e;
}

ExpectationSpec parseOne(const Source& src, const YAML::Node& node, const std::string& path,
                         const Scenario& sc) {
  if (node.IsMap() && node["summary"].IsDefined()) return parseSummary(src, node, path, sc);
  const MapReader r(src, node, path, specsOf(expectationKeys()));
  ExpectationSpec e;
  if (!r.has("signal")) r.failMissing("signal", signalList());
  e.signal = r.string("signal");
  e.text = e.signal == "state" || e.signal == "fault";
  const bool per_joint = isPerJointSignal(e.signal);
  if (per_joint) {
    e.joints = parseJoints(r, "joints");
    e.dim = e.signal == "tau" ? Dimension::kTorque : Dimension::kAngle;
    // The first joint's column; the checker adds the joint's index.
    e.ref.kind =
        e.signal == "following_error" ? SignalRef::Kind::kFollowing : SignalRef::Kind::kColumn;
    e.ref.a = e.signal == "qd" ? col::kQd : e.signal == "tau" ? col::kTau : col::kQ;
  } else if (!resolveSignal(e.signal, e.ref, e.dim)) {
    r.fail("signal", signalList(), describe(r.get("signal")));
  }
  if (!per_joint && r.has("joints")) {
    r.fail("joints", "no joints for signal '" + e.signal + "' (only following_error, q, qd, tau)",
           describe(r.get("joints")));
  }

  // The stats of the signal's kind, from the table of stats (expectation_spec.hpp).
  std::vector<const char*> stats;
  for (const StatInfo& st : kStats) {
    if (e.text ? st.text : st.numeric) stats.push_back(st.name);
  }
  if (!r.has("stat")) {
    std::string list;
    for (std::size_t i = 0; i < stats.size(); ++i) {
      list += (i == 0 ? "" : i + 1 == stats.size() ? " or " : ", ") + std::string(stats[i]);
    }
    r.failMissing("stat", list);
  }
  e.stat = statFrom(r, stats, e.text);
  if (per_joint && isConditionStat(e.stat)) {
    r.fail("stat",
           "max, min, max_abs, p2p, mean, rms, final or at for a per-joint signal (name one "
           "joint's column, e.g. q3, for " +
               std::string(toString(e.stat)) + ")",
           describe(r.get("stat")));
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

  // since/within belong to latency, when to enters_only_when.
  for (const char* k : {"since", "within"}) {
    if (r.has(k) && e.stat != Stat::kLatency) {
      r.fail(k, std::string("no '") + k + "' unless stat: latency", describe(r.get(k)));
    }
  }
  if (r.has("when") && e.stat != Stat::kEntersOnlyWhen) {
    r.fail("when", "no 'when' unless stat: enters_only_when", describe(r.get("when")));
  }
  if (e.stat == Stat::kLatency) {
    if (!r.has("since")) {
      r.failMissing("since", "the trigger: a time in s, or a condition {signal: ..., above: ...}");
    }
    if (r.get("since").IsMap()) {
      e.since_is_condition = true;
      e.since = parseSubCondition(src, r.get("since"), r.keyPath("since"), sc);
    } else {
      e.since_s = readTime(r, "since", 0.0, sc.duration_s, e.since_tick);
    }
    if (!r.has("within")) r.failMissing("within", "the largest latency allowed, in s");
    std::int64_t ticks = 0;
    e.within_s = readTime(r, "within", 0.0, sc.duration_s, ticks);
  }
  if (r.has("for") && e.stat != Stat::kHoldsFor) {
    r.fail("for", "no 'for' unless stat: holds_for", describe(r.get("for")));
  }
  if (e.stat == Stat::kHoldsFor) {
    if (!r.has("for")) r.failMissing("for", "the shortest stretch the condition must hold, in s");
    std::int64_t ticks = 0;
    e.for_s = readTime(r, "for", 0.0, sc.duration_s, ticks);
  }
  if (e.stat == Stat::kEntersOnlyWhen) {
    if (!r.has("when")) r.failMissing("when", "the guard: a condition {signal: ..., equals: ...}");
    e.when = parseSubCondition(src, r.get("when"), r.keyPath("when"), sc);
  }

  if (e.stat == Stat::kInOrder) {
    for (const char* k : {"below", "above", "tolerance"}) {
      if (r.has(k)) {
        r.fail(r.quantityKey(k), "equals: [names] for stat in_order", "'" + r.quantityKey(k) + "'");
      }
    }
    if (!r.has("equals")) r.failMissing("equals", "the list of " + e.signal + " names, in order");
    if (r.quantityKey("equals") != "equals") {
      r.fail(r.quantityKey("equals"), "'equals' (a name has no unit)", "a unit suffix");
    }
    const YAML::Node v = r.node()["equals"];
    if (!v.IsSequence() || v.size() == 0) {
      src.fail(v, r.keyPath("equals"), "a list of " + e.signal + " names", describe(v));
    }
    for (std::size_t i = 0; i < v.size(); ++i) {
      const std::string key = r.keyPath("equals") + "[" + std::to_string(i) + "]";
      if (!v[i].IsScalar()) src.fail(v[i], key, "a name", describe(v[i]));
      e.sequence_codes.push_back(textCode(src, v[i], key, e.signal, sc));
      e.sequence.push_back(v[i].Scalar());
    }
  } else {
    Condition c;
    c.signal = e.signal;
    c.ref = e.ref;
    c.dim = e.dim;
    readCondition(r, c, sc);
    e.compare = c.compare;
    e.limit = c.limit;
    e.tolerance = c.tolerance;
    e.text_value = c.text_value;
    e.text_code = c.text_code;
  }
  e.name = r.has("name") ? r.string("name") : defaultName(e);
  return e;
}

}  // namespace

std::span<const KeyDoc> expectationKeys() {
  return kExpectationKeys;
}
std::span<const KeyDoc> summaryExpectationKeys() {
  return kSummaryExpectationKeys;
}
std::span<const KeyDoc> conditionKeys() {
  return kConditionKeys;
}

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
