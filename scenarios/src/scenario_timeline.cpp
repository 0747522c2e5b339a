// timeline: the scenario's timed events. One parse function per event type; a later issue
// adds its events (Cartesian references, RCCS commands, faults, master motions) as more
// rows of kEventTypes and more parse functions.
#include <cmath>
#include <limits>
#include <numbers>

#include "remedi/scenarios/scenario_parse.hpp"
#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios::detail {
namespace {

constexpr double kPi = std::numbers::pi;

// What the parser knows at an event: the joint-space command in force (motion events need
// Track or Homing to mean anything).
struct TimelineState {
  JointSpaceCommand mode = JointSpaceCommand::kTrack;
};

// Values per selected joint into a Vector7d indexed by joint.
Vector7d perJoint(const MapReader& r, const std::string& base, JointMask joints, double min,
                  double max, double fallback) {
  Vector7d out = Vector7d::Constant(fallback);
  if (!r.has(base)) return out;
  const auto values = r.quantities(base, static_cast<std::size_t>(countJoints(joints)), min, max);
  std::size_t k = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    if (joints & (1u << j)) out[j] = values[k++];
  }
  return out;
}

Vector7d perJointPlain(const MapReader& r, const std::string& key, JointMask joints, double min,
                       double max) {
  // frequency_hz has its unit in its name: read it as a dimensionless quantity list.
  Vector7d out = Vector7d::Zero();
  const YAML::Node n = r.get(key);
  const auto count = static_cast<std::size_t>(countJoints(joints));
  const std::string expected = "one number or a list of " + std::to_string(count) + " numbers";
  if (!n.IsDefined()) r.failMissing(key, expected);
  std::vector<double> values;
  const Unit none = unitsOf(Dimension::kNone)[0];
  if (n.IsScalar()) {
    values.assign(count, readScalarNumber(r.source(), n, r.keyPath(key), min, max, none));
  } else if (n.IsSequence() && n.size() == count) {
    for (std::size_t i = 0; i < count; ++i) {
      values.push_back(readScalarNumber(
          r.source(), n[i], r.keyPath(key) + "[" + std::to_string(i) + "]", min, max, none));
    }
  } else {
    r.source().fail(n, r.keyPath(key), expected, describe(n));
  }
  std::size_t k = 0;
  for (int j = 0; j < kNumJoints; ++j) {
    if (joints & (1u << j)) out[j] = values[k++];
  }
  return out;
}

std::int8_t optionalFlag(const MapReader& r, const std::string& key) {
  return r.has(key) ? static_cast<std::int8_t>(r.boolean(key)) : std::int8_t{-1};
}

void requireMotionMode(const MapReader& r, const std::string& type, const TimelineState& st) {
  if (st.mode == JointSpaceCommand::kTrack || st.mode == JointSpaceCommand::kHoming) return;
  r.fail("event",
         "a joint_command event with mode track (or homing) before " + type +
             " (the board ignores q_sd otherwise)",
         "joint command '" + std::string(toString(st.mode)) + "' in force");
}

EventAction parseHold(const MapReader& r, TimelineState& st) {
  requireMotionMode(r, "joint_hold", st);
  return JointHoldEvent{parseJoints(r, "joints")};
}

EventAction parseMove(const MapReader& r, TimelineState& st, const Scenario& sc) {
  requireMotionMode(r, "joint_move", st);
  JointMoveEvent e;
  e.joints = parseJoints(r, "joints");
  if (!r.has("q")) r.failMissing("q_<unit>", "the target angles (q_deg or q_rad)");
  e.relative = r.has("relative") && r.boolean("relative");
  e.q = perJoint(r, "q", e.joints, -2 * kPi, 2 * kPi, 0.0);
  if (!e.relative) checkJointLimits(r, "q", e.q, e.joints, *sc.model);
  if (!r.has("duration")) r.failMissing("duration", "the move's duration in s");
  e.duration_s = r.number("duration", kTickSeconds, 86400.0);
  if (r.has("profile")) r.choice("profile", {"quintic"});
  return e;
}

EventAction parseSine(const MapReader& r, TimelineState& st, const Scenario& sc) {
  requireMotionMode(r, "joint_sine", st);
  JointSineEvent e;
  e.joints = parseJoints(r, "joints");
  if (!r.has("amplitude")) r.failMissing("amplitude_<unit>", "amplitude_deg or amplitude_rad");
  e.amplitude = perJoint(r, "amplitude", e.joints, 0.0, kPi, 0.0);
  e.frequency_hz = perJointPlain(r, "frequency_hz", e.joints, 1e-6, 100.0);
  e.phase = perJoint(r, "phase", e.joints, -2 * kPi, 2 * kPi, 0.0);
  if (r.has("around") && r.has("center")) {
    r.fail("around", "either around or center_<unit>", "both");
  }
  e.around_current = true;
  if (r.has("center")) {
    e.around_current = false;
    e.center = perJoint(r, "center", e.joints, -2 * kPi, 2 * kPi, 0.0);
  } else if (r.has("around") && r.choice("around", {"current", "init"}) == std::string("init")) {
    e.around_current = false;
    e.center = sc.q_init;
  }
  if (!e.around_current) {
    // Both extremes of the sinusoid must be reachable.
    for (int sign : {-1, 1}) {
      const Vector7d q = e.center + sign * e.amplitude;
      for (int j = 0; j < kNumJoints; ++j) {
        const auto& lim = sc.model->limits()[j];
        if ((e.joints & (1u << j)) && (q[j] < lim.lower || q[j] > lim.upper)) {
          r.fail(r.has("center") ? r.quantityKey("center") : r.quantityKey("amplitude"),
                 "a sinusoid within joint " + std::to_string(j + 1) + "'s limits [" +
                     formatNumber(lim.lower) + ", " + formatNumber(lim.upper) + "] rad",
                 "an extreme at " + formatNumber(q[j]) + " rad");
        }
      }
    }
  }
  return e;
}

EventAction parseCommand(const MapReader& r, TimelineState& st) {
  const std::string m = r.choice("mode", {"drives_off", "relax", "hold", "track", "homing"});
  JointCommandEvent e;
  if (m == "drives_off") e.mode = JointSpaceCommand::kDrivesOff;
  if (m == "relax") e.mode = JointSpaceCommand::kRelax;
  if (m == "hold") e.mode = JointSpaceCommand::kHold;
  if (m == "track") e.mode = JointSpaceCommand::kTrack;
  if (m == "homing") e.mode = JointSpaceCommand::kHoming;
  st.mode = e.mode;
  return e;
}

EventAction parseFeatures(const MapReader& r) {
  FeaturesEvent e;
  e.friction_compensation = optionalFlag(r, "friction_compensation");
  e.gravity_compensation = optionalFlag(r, "gravity_compensation");
  if (e.friction_compensation < 0 && e.gravity_compensation < 0) {
    r.failMissing("friction_compensation", "friction_compensation and/or gravity_compensation");
  }
  return e;
}

EventAction parseInput(const MapReader& r) {
  InputEvent e;
  e.arm_secured = optionalFlag(r, "arm_secured");
  e.emergency_button = optionalFlag(r, "emergency_button");
  if (e.arm_secured < 0 && e.emergency_button < 0) {
    r.failMissing("arm_secured", "arm_secured and/or emergency_button");
  }
  return e;
}

constexpr const char* kEventTypes[] = {"joint_hold",    "joint_move", "joint_sine",
                                       "joint_command", "features",   "input"};

std::string eventTypeList() {
  std::string out;
  for (const char* t : kEventTypes) out += (out.empty() ? "" : ", ") + std::string(t);
  return out;
}

}  // namespace

std::vector<TimedEvent> parseTimeline(const Source& src, const YAML::Node& node,
                                      const Scenario& sc) {
  std::vector<TimedEvent> out;
  if (!node.IsDefined() || node.IsNull()) return out;
  if (!node.IsSequence()) src.fail(node, "timeline", "a list of events", describe(node));
  TimelineState st;
  st.mode = sc.initial == InitialCondition::kQInitHomedEnabled ? JointSpaceCommand::kTrack
                                                               : JointSpaceCommand::kDrivesOff;
  double last_t = 0.0;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const std::string path = "timeline[" + std::to_string(i) + "]";
    const YAML::Node e = node[i];
    const YAML::Node type_node = e.IsMap() ? e["event"] : YAML::Node();
    std::string type;
    if (type_node.IsDefined() && type_node.IsScalar()) type = type_node.Scalar();
    auto reader = [&](std::initializer_list<const char*> keys) {
      return MapReader(src, e, path, keys);
    };
    if (!type_node.IsDefined()) {
      const MapReader r = reader({"t", "event"});  // names a non-mapping or an unknown key
      r.failMissing("event", "an event type: one of " + eventTypeList());
    }
    TimedEvent te;
    EventAction action;
    // Reads t once the keys are known to be right for the type.
    auto timeOf = [&](const MapReader& r) {
      if (!r.has("t")) r.failMissing("t", "the event's time in s");
      const double t =
          readScalarNumber(src, r.get("t"), r.keyPath("t"), 0.0,
                           std::numeric_limits<double>::infinity(), unitsOf(Dimension::kTime)[0]);
      if (t > sc.duration_s) {
        r.fail("t",
               "a time within the scenario's duration [0, " + formatNumber(sc.duration_s) +
                   "] s (an event after the end never happens)",
               describe(r.get("t")));
      }
      te.t = readTime(r, "t", 0.0, sc.duration_s, te.tick);
      if (te.t < last_t) {
        r.fail("t",
               "events in time order: t >= " + formatNumber(last_t) + " s (the previous event's)",
               describe(r.get("t")));
      }
      last_t = te.t;
    };
    if (type == "joint_hold") {
      const MapReader r = reader({"t", "event", "joints"});
      timeOf(r);
      action = parseHold(r, st);
    } else if (type == "joint_move") {
      const MapReader r =
          reader({"t", "event", "joints", "q@angle", "relative", "duration", "profile"});
      timeOf(r);
      action = parseMove(r, st, sc);
    } else if (type == "joint_sine") {
      const MapReader r = reader({"t", "event", "joints", "amplitude@angle", "frequency_hz",
                                  "phase@angle", "around", "center@angle"});
      timeOf(r);
      action = parseSine(r, st, sc);
    } else if (type == "joint_command") {
      const MapReader r = reader({"t", "event", "mode"});
      timeOf(r);
      action = parseCommand(r, st);
    } else if (type == "features") {
      const MapReader r = reader({"t", "event", "friction_compensation", "gravity_compensation"});
      timeOf(r);
      action = parseFeatures(r);
    } else if (type == "input") {
      const MapReader r = reader({"t", "event", "arm_secured", "emergency_button"});
      timeOf(r);
      action = parseInput(r);
    } else {
      src.fail(type_node, path + ".event", "an event type: one of " + eventTypeList(),
               describe(type_node));
    }
    te.action = action;
    out.push_back(te);
  }
  return out;
}

}  // namespace remedi::scenarios::detail
