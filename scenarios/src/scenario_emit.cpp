// resolvedScenarioYaml(): the scenario as it ran, in the same format it was read in, with
// every default written out and SI units, so that `remedi run DIR/scenario.yaml` replays it.
// Numbers are written in their shortest form that reads back to the same double.
#include <algorithm>
#include <cmath>
#include <span>
#include <tuple>
#include <type_traits>
#include <vector>

#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/scenario_reader.hpp"

namespace remedi::scenarios {
namespace {

std::string num(double v) {
  return formatNumber(v);
}

void emitJoints(YAML::Emitter& out, JointMask m) {
  out << YAML::Key << "joints" << YAML::Value;
  if (m == kAllJoints) {
    out << "all";
    return;
  }
  out << YAML::Flow << YAML::BeginSeq;
  for (int j = 0; j < kNumJoints; ++j) {
    if (m & (1u << j)) out << j + 1;
  }
  out << YAML::EndSeq;
}

// One value per selected joint, in joint order.
void emitPerJoint(YAML::Emitter& out, const std::string& key, const Vector7d& v, JointMask m) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq;
  for (int j = 0; j < kNumJoints; ++j) {
    if (m & (1u << j)) out << num(v[j]);
  }
  out << YAML::EndSeq;
}

void emitFlag(YAML::Emitter& out, const char* key, std::int8_t flag) {
  if (flag >= 0) out << YAML::Key << key << YAML::Value << (flag ? "true" : "false");
}

void emitVector(YAML::Emitter& out, const std::string& key, const Vector3d& v) {
  out << YAML::Key << key << YAML::Value << YAML::Flow << YAML::BeginSeq << num(v.x()) << num(v.y())
      << num(v.z()) << YAML::EndSeq;
}

void emitNumber(YAML::Emitter& out, const char* key, double v) {
  if (!std::isnan(v)) out << YAML::Key << key << YAML::Value << num(v);
}

void emitLink(YAML::Emitter& out, const LinkProfile& p) {
  emitNumber(out, "latency_ms", p.latency * 1e3);
  emitNumber(out, "jitter_ms", p.jitter * 1e3);
  emitNumber(out, "loss", p.loss);
}

void emitMaster(YAML::Emitter& out, const MasterSpec& spec) {
  if (!spec.enabled) return;
  out << YAML::Key << "master" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "orientation_method" << YAML::Value << toString(spec.setpoint.method);
  emitFlag(out, "eq18_as_printed", spec.setpoint.eq18_as_printed);
  emitNumber(out, "motion_scale", spec.setpoint.motion_scale);
  emitNumber(out, "sync_tolerance_rad", spec.setpoint.sync_tolerance);
  out << YAML::Key << "channel" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "mode" << YAML::Value
      << (spec.channel.mode == ChannelMode::kWave ? "wave" : "direct");
  emitLink(out, spec.channel.forward);
  out << YAML::Key << "backward" << YAML::Value << YAML::Flow << YAML::BeginMap;
  emitLink(out, spec.channel.backward);
  out << YAML::EndMap;
  emitNumber(out, "wave_impedance_Ns_m", spec.channel.wave_impedance);
  emitNumber(out, "drift_gain_per_s", spec.channel.drift_gain);
  out << YAML::EndMap;
  out << YAML::Key << "feedback" << YAML::Value << YAML::Flow << YAML::BeginMap;
  emitNumber(out, "scale", spec.feedback.scale);
  emitNumber(out, "max_force_N", spec.feedback.max_force);
  out << YAML::EndMap;
  out << YAML::Key << "hand" << YAML::Value << YAML::BeginSeq;
  for (const HandKeyframe& h : spec.keyframes) {
    out << YAML::Flow << YAML::BeginMap;
    emitNumber(out, "t", h.t);
    emitVector(out, "position_m", h.x_m);
    emitVector(out, "euler_rad", h.phi_m);
    emitFlag(out, "pedal", h.pedal);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  if (spec.regulate_force) {
    const ForceRegulatingHandParams& p = spec.regulation;
    out << YAML::Key << "regulate_force" << YAML::Value << YAML::Flow << YAML::BeginMap;
    emitNumber(out, "target_N", p.target_force);
    emitVector(out, "direction", p.push_dir_M0);
    emitNumber(out, "kp_m_per_N", p.kp);
    emitNumber(out, "ki_m_per_Ns", p.ki);
    emitNumber(out, "max_offset_m", p.max_offset);
    emitNumber(out, "motor_lag_s", p.motor_lag);
    emitNumber(out, "from_s", p.start_time);
    emitNumber(out, "until_s", p.stop_time);
    out << YAML::EndMap;
  }
  out << YAML::Key << "metrics_window_s" << YAML::Value << YAML::Flow << YAML::BeginSeq
      << num(spec.metrics_from) << num(spec.metrics_until) << YAML::EndSeq;
  out << YAML::EndMap;
}

// Writes the fields a struct's serialize() declares, SI units in the keys' suffixes.
class EventWriter {
 public:
  explicit EventWriter(YAML::Emitter& out) : out_(out) {}

  void joints(const Key&, JointMask m) { emitJoints(out_, m); }
  void perJoint(const Key& k, const Vector7d& v, JointMask joints) {
    emitPerJoint(out_, siKey(k), v, joints);
  }
  void boolean(const Key& k, bool b) {
    out_ << YAML::Key << k.name << YAML::Value << (b ? "true" : "false");
  }
  void flag(const Key& k, std::int8_t f) { emitFlag(out_, k.name, f); }
  void number(const Key& k, double v) { emitNumber(out_, k.name, v); }
  void time(const Key& k, double v) {
    if (k.presence == Presence::kOptional && !(v > 0.0)) return;
    out_ << YAML::Key << k.name << YAML::Value << num(v);
  }
  void quantity(const Key& k, double v) {
    if (k.presence == Presence::kOptional && v == 0.0) return;
    out_ << YAML::Key << siKey(k) << YAML::Value << num(v);
  }
  void jointNumber(const Key& k, int joint) {
    if (joint >= 0) out_ << YAML::Key << k.name << YAML::Value << joint + 1;
  }
  void vector3(const Key& k, const Vector3d& v) { emitVector(out_, siKey(k), v); }
  void quaternion(const Key& k, const Eigen::Quaterniond& q) {
    out_ << YAML::Key << k.name << YAML::Value << YAML::Flow << YAML::BeginSeq << num(q.w())
         << num(q.x()) << num(q.y()) << num(q.z()) << YAML::EndSeq;
  }
  template <class T>
  void choice(const Key& k, const T& v, std::span<const Named<T>> choices) {
    for (const auto& c : choices) {
      if (c.value == v) {
        out_ << YAML::Key << k.name << YAML::Value << c.name;
        return;
      }
    }
  }
  template <class M, class F>
  void when(const M& mode, M value, F&& fields) {
    if (mode == value) fields();
  }
  template <class F>
  void writtenIf(bool written, F&& fields) {
    if (written) fields();
  }
  template <class F>
  void onlyIf(bool there, F&& fields) {
    if (there) fields();
  }
  void exclusive(const char*, const char*, const char*) {}

 private:
  // The key with the SI unit's suffix ("q_rad"); a bare key without a dimension.
  static std::string siKey(const Key& k) {
    return k.dim == Dimension::kNone || k.dim == Dimension::kTime
               ? std::string(k.name)
               : std::string(k.name) + "_" + siSuffix(k.dim);
  }
  YAML::Emitter& out_;
};

void emitAction(YAML::Emitter& out, const EventAction& action) {
  out << YAML::Key << "event" << YAML::Value << eventName(action);
  std::visit(
      [&out](const auto& e) {
        EventWriter w(out);
        auto copy = e;  // serialize() takes its fields by reference
        copy.serialize(w);
      },
      action);
}

// equals: name, or below/above/equals with the SI unit (and the tolerance with equals).
void emitCompare(YAML::Emitter& out, bool text, Dimension dim, Compare compare, double limit,
                 double tolerance, const std::string& text_value) {
  if (text) {
    out << YAML::Key << "equals" << YAML::Value << YAML::DoubleQuoted << text_value;
    return;
  }
  // Dimensionless and time values take a bare key; the others their SI suffix.
  const std::string unit =
      (dim == Dimension::kNone || dim == Dimension::kTime) ? "" : "_" + std::string(siSuffix(dim));
  out << YAML::Key << std::string(toString(compare)) + unit << YAML::Value << num(limit);
  if (compare == Compare::kEquals) {
    out << YAML::Key << "tolerance" + unit << YAML::Value << num(tolerance);
  }
}

void emitCondition(YAML::Emitter& out, const Condition& c) {
  out << YAML::Flow << YAML::BeginMap << YAML::Key << "signal" << YAML::Value << c.signal;
  emitCompare(out, c.ref.text(), c.dim, c.compare, c.limit, c.tolerance, c.text_value);
  out << YAML::EndMap;
}

void emitExpectation(YAML::Emitter& out, const ExpectationSpec& e) {
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << e.name;
  if (!e.summary.empty()) {  // summary: PATH, its bound, the tolerance with equals
    out << YAML::Key << "summary" << YAML::Value << e.summary;
    out << YAML::Key << toString(e.summary_bound) << YAML::Value << num(e.limit);
    if (e.summary_bound == SummaryBound::kEquals) {
      out << YAML::Key << "tolerance" << YAML::Value << num(e.tolerance);
    }
    out << YAML::EndMap;
    return;
  }
  out << YAML::Key << "signal" << YAML::Value << e.signal;
  if (e.joints) emitJoints(out, e.joints);
  out << YAML::Key << "stat" << YAML::Value << toString(e.stat);
  if (e.stat == Stat::kAt || e.stat == Stat::kTextAt) {
    out << YAML::Key << "at" << YAML::Value << num(e.at_s);
  } else {
    out << YAML::Key << "from" << YAML::Value << num(e.from_s);
    out << YAML::Key << "to" << YAML::Value << num(e.to_s);
  }
  if (e.stat == Stat::kInOrder) {
    out << YAML::Key << "equals" << YAML::Value << YAML::Flow << YAML::BeginSeq;
    for (const auto& n : e.sequence) out << n;
    out << YAML::EndSeq;
  } else {
    emitCompare(out, e.text, e.dim, e.compare, e.limit, e.tolerance, e.text_value);
  }
  if (e.stat == Stat::kLatency) {
    out << YAML::Key << "since" << YAML::Value;
    if (e.since_is_condition) {
      emitCondition(out, e.since);
    } else {
      out << num(e.since_s);
    }
    out << YAML::Key << "within" << YAML::Value << num(e.within_s);
  }
  if (e.stat == Stat::kEntersOnlyWhen) {
    out << YAML::Key << "when" << YAML::Value;
    emitCondition(out, e.when);
  }
  if (e.stat == Stat::kHoldsFor) out << YAML::Key << "for" << YAML::Value << num(e.for_s);
  out << YAML::EndMap;
}

// The direct writer of parameterSectionYaml(): false (and `out` unusable) for a tree it does
// not write as yaml-cpp's emitter would.
class TreeWriter {
 public:
  explicit TreeWriter(std::string& out) : out_(out) {}

  // A scalar that yaml-cpp writes plain anywhere: letters, digits and "_.+-", not a null
  // word, not "-" alone (an indicator), not starting like a document marker, not long.
  static bool plainScalar(const YAML::Node& n) {
    if (!n.IsScalar() || !untagged(n)) return false;
    const std::string& s = n.Scalar();
    if (s.empty() || s.size() > 200 || s == "-" || s == "null" || s == "Null" || s == "NULL") {
      return false;
    }
    if (s.rfind("--", 0) == 0 || s.rfind("..", 0) == 0) return false;
    for (const char c : s) {
      const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                      c == '_' || c == '.' || c == '+' || c == '-';
      if (!ok) return false;
    }
    return true;
  }

  // The entries of a block map, each on its own line at `indent`; the first one's
  // indentation is already written when `first_inline` (after "- ").
  bool blockMap(const YAML::Node& n, int indent, bool first_inline) {
    if (!isBlock(n, YAML::NodeType::Map)) return false;
    bool first = true;
    for (const auto& kv : n) {
      if (!plainScalar(kv.first)) return false;
      if (!(first && first_inline)) {
        out_ += '\n';
        out_.append(static_cast<std::size_t>(indent), ' ');
      }
      first = false;
      out_ += kv.first.Scalar();
      out_ += ':';
      if (!blockValue(kv.second, indent)) return false;
    }
    return true;
  }

  // The value of a block map's key at `indent`: on the same line, or its entries or items
  // indented by two on the lines below.
  bool blockValue(const YAML::Node& v, int indent) {
    if (v.IsMap() && v.Style() == YAML::EmitterStyle::Block) return blockMap(v, indent + 2, false);
    if (v.IsSequence() && v.Style() == YAML::EmitterStyle::Block) return blockSeq(v, indent + 2);
    out_ += ' ';
    return flowValue(v);
  }

  bool blockSeq(const YAML::Node& n, int indent) {
    if (!isBlock(n, YAML::NodeType::Sequence)) return false;
    for (const auto& item : n) {
      out_ += '\n';
      out_.append(static_cast<std::size_t>(indent), ' ');
      out_ += '-';
      if (item.IsMap() && item.Style() == YAML::EmitterStyle::Block) {
        out_ += ' ';
        if (!blockMap(item, indent + 2, true)) return false;
      } else if (item.IsSequence() && item.Style() == YAML::EmitterStyle::Block) {
        return false;  // "- - x": left to the emitter
      } else {
        out_ += ' ';
        if (!flowValue(item)) return false;
      }
    }
    return true;
  }

  // A plain scalar or a non-empty flow collection of them (nested flow collections too).
  bool flowValue(const YAML::Node& v) {
    if (v.IsScalar()) {
      if (!plainScalar(v)) return false;
      out_ += v.Scalar();
      return true;
    }
    if (!(v.IsMap() || v.IsSequence()) || v.Style() != YAML::EmitterStyle::Flow || v.size() == 0 ||
        !untagged(v)) {
      return false;
    }
    const bool map = v.IsMap();
    out_ += map ? '{' : '[';
    bool first = true;
    for (const auto& e : v) {
      if (!first) out_ += ", ";
      first = false;
      if (map) {
        if (!plainScalar(e.first)) return false;
        out_ += e.first.Scalar();
        out_ += ": ";
        if (!flowValue(e.second)) return false;
      } else if (!flowValue(e)) {
        return false;
      }
    }
    out_ += map ? '}' : ']';
    return true;
  }

 private:
  static bool untagged(const YAML::Node& n) {
    const std::string& tag = n.Tag();
    return tag.empty() || tag == "?" || tag == "!";
  }
  static bool isBlock(const YAML::Node& n, YAML::NodeType::value type) {
    return n.Type() == type && n.Style() == YAML::EmitterStyle::Block && n.size() > 0 &&
           untagged(n);
  }
  std::string& out_;
};

// yaml-cpp's emitter gives a node that the tree holds twice (an alias) an anchor: a tree
// with two scalars, or two collections, at the same place in their text (or two without a
// place) is left to it. (A block mapping starts where its first key does.)
bool sharesNodes(const YAML::Node& root) {
  std::vector<std::tuple<bool, int, int, int>> marks;
  std::vector<YAML::Node> todo{root};
  while (!todo.empty()) {
    const YAML::Node n = todo.back();
    todo.pop_back();
    const YAML::Mark m = n.Mark();
    marks.emplace_back(n.IsScalar(), m.pos, m.line, m.column);
    if (n.IsMap()) {
      for (const auto& kv : n) {
        todo.push_back(kv.first);
        todo.push_back(kv.second);
      }
    } else if (n.IsSequence()) {
      for (const auto& e : n) todo.push_back(e);
    }
  }
  std::sort(marks.begin(), marks.end());
  return std::adjacent_find(marks.begin(), marks.end()) != marks.end();
}

std::string emitterSection(const ParameterSection& s) {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << s.name << YAML::Value;
  if (s.tree.size() == 0) {
    out << YAML::Flow << YAML::BeginMap << YAML::EndMap;
  } else {
    out << s.tree;
  }
  out << YAML::EndMap;
  return out.c_str();
}

}  // namespace

std::string parameterSectionYaml(const ParameterSection& s) {
  std::string text;
  TreeWriter w(text);
  const YAML::Node fake_key(s.name);
  if (TreeWriter::plainScalar(fake_key) && s.tree.IsMap() &&
      s.tree.Style() == YAML::EmitterStyle::Block && !sharesNodes(s.tree)) {
    text = s.name + ":";
    if (w.blockMap(s.tree, 2, false)) return text;
  }
  return emitterSection(s);
}

std::string resolvedScenarioYaml(const Scenario& sc) {
  YAML::Emitter out;
  out << YAML::Comment("Resolved by remedi run from " + sc.source +
                       ": every default filled in, SI units. `remedi run` on this file "
                       "replays the same log.");
  out << YAML::Newline;
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << sc.name;
  out << YAML::Key << "description" << YAML::Value << sc.description;
  out << YAML::Key << "seed" << YAML::Value << sc.seed;
  out << YAML::Key << "duration" << YAML::Value << num(sc.duration_s);
  out << YAML::Key << "log" << YAML::Value << YAML::BeginMap << YAML::Key << "decimate"
      << YAML::Value << sc.decimate << YAML::EndMap;

  out << YAML::Key << "pc_side" << YAML::Value << toString(sc.pc_side);
  out << YAML::Key << "initial" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "condition" << YAML::Value << toString(sc.initial);
  emitPerJoint(out, "q_rad", sc.q0, kAllJoints);
  out << YAML::EndMap;
  if (sc.pc_side == PcSide::kArmManager) {
    out << YAML::Key << "initial_state" << YAML::Value << stateName(sc.initial_state);
  }

  out << YAML::EndMap;
  // The parameter sections, then the rest in a second top-level map: the same lines as one
  // map would have.
  std::string text = std::string(out.c_str());
  for (const ParameterSection& s : sc.parameters) text += "\n" + parameterSectionYaml(s);

  YAML::Emitter tail;
  tail << YAML::BeginMap;
  emitMaster(tail, sc.master);

  tail << YAML::Key << "timeline" << YAML::Value << YAML::BeginSeq;
  for (const TimedEvent& te : sc.timeline) {
    tail << YAML::BeginMap << YAML::Key << "t" << YAML::Value << num(te.t);
    emitAction(tail, te.action);
    tail << YAML::EndMap;
  }
  tail << YAML::EndSeq;

  tail << YAML::Key << "expect" << YAML::Value << YAML::BeginSeq;
  for (const ExpectationSpec& e : sc.expectations) emitExpectation(tail, e);
  tail << YAML::EndSeq;
  tail << YAML::EndMap;
  return text + "\n" + tail.c_str() + "\n";
}

}  // namespace remedi::scenarios
