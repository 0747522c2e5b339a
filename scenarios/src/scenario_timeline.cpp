// timeline: the scenario's timed events. One parse function per event type: the joint
// level's, the arm manager's (rccs, reference, admittance) and the plant side's (input,
// push, tool, fault); a later issue adds its events (master motions) as more rows of
// kEventTypes and more parse functions. Which PC side may run which event is checked after
// every event's own keys (needsOf()).
#include <cmath>
#include <limits>
#include <numbers>

#include "remedi/scenarios/scenario_parse.hpp"
#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios::detail {
namespace {

constexpr double kPi = std::numbers::pi;

// What the parser knows at an event: the joint-space command in force (motion events need
// Track or Homing to mean anything), and which PC side runs.
struct TimelineState {
  JointSpaceCommand mode = JointSpaceCommand::kTrack;
  PcSide pc_side = PcSide::kArmManager;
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
  if (st.pc_side != PcSide::kJointLevel) return;  // rejected as a whole after the timeline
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

// ---- arm manager events --------------------------------------------------------------

EventAction parseRccs(const MapReader& r) {
  std::string names;
  for (int i = 1; i < kNumRccsCommands; ++i) {
    names += (names.empty() ? "" : ", ") + std::string(toString(static_cast<RccsCommand>(i)));
  }
  if (!r.has("command")) r.failMissing("command", "an RCCS command: one of " + names);
  const YAML::Node n = r.get("command");
  RccsEvent e;
  if (!n.IsScalar() || !parseRccsCommand(n.Scalar(), e.command)) {
    r.fail("command", "an RCCS command: one of " + names, describe(n));
  }
  return e;
}

// A list of exactly `count` numbers in a unit of the key, each within [min, max] (SI).
Vector3d vector3(const MapReader& r, const std::string& base, double min, double max) {
  const std::string key = r.quantityKey(base);
  const YAML::Node n = r.node()[key];
  if (!n.IsSequence() || n.size() != 3) r.fail(key, "a list of 3 numbers [x, y, z]", describe(n));
  const auto v = r.quantities(base, 3, min, max);
  return Vector3d(v[0], v[1], v[2]);
}

EventAction parseReference(const MapReader& r) {
  ReferenceEvent e;
  if (r.has("position") && r.has("offset")) {
    r.fail(r.quantityKey("offset"), "either position_<unit> (absolute) or offset_<unit>", "both");
  }
  if (r.has("rotation") && r.has("orientation")) {
    r.fail("orientation", "either rotation_<unit> (relative) or orientation (absolute)", "both");
  }
  if (!r.has("position") && !r.has("offset") && !r.has("rotation") && !r.has("orientation")) {
    r.failMissing("position_<unit>",
                  "at least one of position_<unit>, offset_<unit>, rotation_<unit>, orientation");
  }
  if (r.has("position")) {
    e.position_mode = ReferenceEvent::Position::kAbsolute;
    e.position = vector3(r, "position", -3.0, 3.0);
  } else if (r.has("offset")) {
    e.position_mode = ReferenceEvent::Position::kOffset;
    e.position = vector3(r, "offset", -2.0, 2.0);
  }
  if (r.has("rotation")) {
    e.rotation_mode = ReferenceEvent::Rotation::kRelative;
    e.rotation = vector3(r, "rotation", -kPi, kPi);
    if (e.rotation.norm() > kPi) {
      r.fail(r.quantityKey("rotation"), "a rotation vector of at most 180 deg",
             "one of " + formatNumber(e.rotation.norm() * 180.0 / kPi) + " deg");
    }
  } else if (r.has("orientation")) {
    e.rotation_mode = ReferenceEvent::Rotation::kAbsolute;
    const YAML::Node n = r.get("orientation");
    const std::string expected = "a unit quaternion [w, x, y, z] (R_d in S0)";
    if (!n.IsSequence() || n.size() != 4) r.fail("orientation", expected, describe(n));
    double q[4];
    const Unit none = unitsOf(Dimension::kNone)[0];
    for (std::size_t i = 0; i < 4; ++i) {
      q[i] = readScalarNumber(r.source(), n[i],
                              r.keyPath("orientation") + "[" + std::to_string(i) + "]", -1.0, 1.0,
                              none);
    }
    e.orientation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    const double norm = e.orientation.norm();
    if (std::abs(norm - 1.0) > 1e-3) {
      r.fail("orientation", expected + " (norm 1 within 0.001)", "a norm of " + formatNumber(norm));
    }
    e.orientation.normalize();
  }
  if (!r.has("duration")) r.failMissing("duration", "the motion's duration in s (0: a step)");
  std::int64_t ticks = 0;
  e.duration_s = readTime(r, "duration", 0.0, 86400.0, ticks);
  if (r.has("profile")) r.choice("profile", {"quintic"});
  return e;
}

EventAction parseAdmittance(const MapReader& r) {
  AdmittanceEvent e;
  e.enabled = optionalFlag(r, "enabled");
  bool any = e.enabled >= 0;
  auto value = [&](const char* key, double& out) {
    if (!r.has(key)) return;
    any = true;
    out = r.number(key, 0.0, 1e6);
    if (!(out > 0.0)) r.fail(key, "a number > 0", describe(r.get(key)));
  };
  value("mass_kg", e.mass);
  value("damping_Ns_m", e.damping);
  value("stiffness_N_m", e.stiffness);
  value("inertia_kgm2", e.inertia_o);
  value("damping_Nms_rad", e.damping_o);
  value("stiffness_Nm_rad", e.stiffness_o);
  if (!any) {
    r.failMissing("enabled",
                  "at least one of enabled, mass_kg, damping_Ns_m, stiffness_N_m, inertia_kgm2, "
                  "damping_Nms_rad, stiffness_Nm_rad");
  }
  return e;
}

// ---- plant-side events ---------------------------------------------------------------

EventAction parsePush(const MapReader& r) {
  PushEvent e;
  if (!r.has("force")) r.failMissing("force_N", "the push force [fx, fy, fz] in S0");
  e.force = vector3(r, "force", -200.0, 200.0);
  std::int64_t ticks = 0;
  e.duration_s = r.has("duration") ? readTime(r, "duration", kTickSeconds, 86400.0, ticks) : 0.0;
  return e;
}

EventAction parseTool(const MapReader& r) {
  ToolEvent e;
  if (!r.has("mass_kg")) r.failMissing("mass_kg", "the new probe's mass in kg");
  e.mass = r.number("mass_kg", 0.0, 5.0);
  if (!(e.mass > 0.0)) r.fail("mass_kg", "a number in (0, 5]", describe(r.get("mass_kg")));
  if (!r.has("com")) r.failMissing("com_<unit>", "the centre of mass [x, y, z] in the F/T frame");
  e.com = vector3(r, "com", -0.5, 0.5);
  e.declare = !r.has("declare") || r.boolean("declare");
  return e;
}

EventAction parseLink(const MapReader& r) {
  LinkEvent e;
  std::int64_t ticks = 0;
  if (!r.has("outage")) r.failMissing("outage", "the outage's length in s");
  e.outage_s = readTime(r, "outage", kTickSeconds, 86400.0, ticks);
  return e;
}

EventAction parseFault(const MapReader& r) {
  static constexpr FaultType kTypes[] = {
      FaultType::kDrive,       FaultType::kOverCurrent, FaultType::kEncoderFrozen,
      FaultType::kEncoderJump, FaultType::kFtSaturated, FaultType::kFtNan,
      FaultType::kFtFrozen,    FaultType::kFtError,     FaultType::kBoardSilent};
  std::string names;
  for (FaultType t : kTypes) names += (names.empty() ? "" : ", ") + std::string(toString(t));
  if (!r.has("type")) r.failMissing("type", "a fault type: one of " + names);
  const YAML::Node n = r.get("type");
  FaultEvent e;
  bool found = false;
  for (FaultType t : kTypes) {
    if (n.IsScalar() && n.Scalar() == toString(t)) {
      e.type = t;
      found = true;
    }
  }
  if (!found) r.fail("type", "a fault type: one of " + names, describe(n));
  const bool joint_fault = e.type == FaultType::kDrive || e.type == FaultType::kOverCurrent ||
                           e.type == FaultType::kEncoderFrozen || e.type == FaultType::kEncoderJump;
  if (joint_fault) {
    if (!r.has("joint")) r.failMissing("joint", "the joint (1..7) of a " + n.Scalar() + " fault");
    const double j = r.number("joint", 1, kNumJoints);
    if (j != std::floor(j)) r.fail("joint", "a joint number 1..7", describe(r.get("joint")));
    e.joint = static_cast<int>(j) - 1;
  } else if (r.has("joint")) {
    r.fail("joint", "no joint for a " + n.Scalar() + " fault", describe(r.get("joint")));
  }
  if (e.type == FaultType::kEncoderJump) {
    if (!r.has("jump")) r.failMissing("jump_<unit>", "the encoder jump (jump_deg or jump_rad)");
    e.jump_rad = r.quantity("jump", -kPi, kPi);
    if (e.jump_rad == 0.0) r.fail(r.quantityKey("jump"), "a jump other than 0", "0");
  } else if (r.has("jump")) {
    r.fail(r.quantityKey("jump"), "jump_<unit> only with type: encoder_jump",
           describe(r.node()[r.quantityKey("jump")]));
  }
  return e;
}

constexpr const char* kEventTypes[] = {
    "joint_hold", "joint_move", "joint_sine", "joint_command", "features", "input", "rccs",
    "reference",  "admittance", "push",       "tool",          "fault",    "link"};

std::string eventTypeList() {
  std::string out;
  for (const char* t : kEventTypes) out += (out.empty() ? "" : ", ") + std::string(t);
  return out;
}

// Which PC side an event type needs.
enum class Needs : std::uint8_t { kEither, kJointLevel, kArmManager };
Needs needsOf(const std::string& type) {
  if (type.rfind("joint_", 0) == 0) return Needs::kJointLevel;
  if (type == "rccs" || type == "reference" || type == "admittance" || type == "link") {
    return Needs::kArmManager;
  }
  return Needs::kEither;
}

}  // namespace

std::vector<TimedEvent> parseTimeline(const Source& src, const YAML::Node& node,
                                      const Scenario& sc) {
  std::vector<TimedEvent> out;
  if (!node.IsDefined() || node.IsNull()) return out;
  if (!node.IsSequence()) src.fail(node, "timeline", "a list of events", describe(node));
  TimelineState st;
  st.pc_side = sc.pc_side;
  // The first event the PC side cannot run; reported after every event's own checks.
  YAML::Node misfit;
  bool have_misfit = false;
  std::string misfit_path, misfit_type;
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
    } else if (type == "rccs") {
      const MapReader r = reader({"t", "event", "command"});
      timeOf(r);
      action = parseRccs(r);
    } else if (type == "reference") {
      const MapReader r = reader({"t", "event", "position@length", "offset@length",
                                  "rotation@angle", "orientation", "duration", "profile"});
      timeOf(r);
      action = parseReference(r);
    } else if (type == "admittance") {
      const MapReader r =
          reader({"t", "event", "enabled", "mass_kg", "damping_Ns_m", "stiffness_N_m",
                  "inertia_kgm2", "damping_Nms_rad", "stiffness_Nm_rad"});
      timeOf(r);
      action = parseAdmittance(r);
    } else if (type == "push") {
      const MapReader r = reader({"t", "event", "force@force", "duration"});
      timeOf(r);
      action = parsePush(r);
    } else if (type == "tool") {
      const MapReader r = reader({"t", "event", "mass_kg", "com@length", "declare"});
      timeOf(r);
      action = parseTool(r);
    } else if (type == "fault") {
      const MapReader r = reader({"t", "event", "type", "joint", "jump@angle"});
      timeOf(r);
      action = parseFault(r);
    } else if (type == "link") {
      const MapReader r = reader({"t", "event", "outage"});
      timeOf(r);
      if (!sc.master.enabled) {
        r.fail("event", "a scenario with a master: section (the link is the master's)",
               "'link' without one");
      }
      action = parseLink(r);
    } else {
      src.fail(type_node, path + ".event", "an event type: one of " + eventTypeList(),
               describe(type_node));
    }
    const Needs needs = needsOf(type);
    if (!have_misfit && ((needs == Needs::kJointLevel && sc.pc_side != PcSide::kJointLevel) ||
                         (needs == Needs::kArmManager && sc.pc_side != PcSide::kArmManager))) {
      misfit.reset(type_node);
      have_misfit = true;
      misfit_path = path + ".event";
      misfit_type = type;
    }
    te.action = action;
    te.line = e.Mark().line >= 0 ? e.Mark().line + 1 : 0;
    out.push_back(te);
  }
  if (have_misfit) {
    const bool joint = needsOf(misfit_type) == Needs::kJointLevel;
    src.fail(misfit, misfit_path,
             joint ? "an event the arm manager runs (pc_side: arm_manager, the default): rccs, "
                     "reference, admittance, features, input, push, tool, fault; joint events "
                     "need pc_side: joint_level"
                   : "an event of pc_side: joint_level: joint_hold, joint_move, joint_sine, "
                     "joint_command, features, input, push, tool, fault; " +
                         misfit_type + " needs pc_side: arm_manager",
             "'" + misfit_type + "'");
  }
  return out;
}

}  // namespace remedi::scenarios::detail
