// resolvedScenarioYaml(): the scenario as it ran, in the same format it was read in, with
// every default written out and SI units, so that `remedi run DIR/scenario.yaml` replays it.
// Numbers are written in their shortest form that reads back to the same double.
#include <type_traits>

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

void emitAction(YAML::Emitter& out, const EventAction& action) {
  std::visit(
      [&out](const auto& e) {
        using T = std::decay_t<decltype(e)>;
        if constexpr (std::is_same_v<T, JointHoldEvent>) {
          out << YAML::Key << "event" << YAML::Value << "joint_hold";
          emitJoints(out, e.joints);
        } else if constexpr (std::is_same_v<T, JointMoveEvent>) {
          out << YAML::Key << "event" << YAML::Value << "joint_move";
          emitJoints(out, e.joints);
          emitPerJoint(out, "q_rad", e.q, e.joints);
          out << YAML::Key << "relative" << YAML::Value << (e.relative ? "true" : "false");
          out << YAML::Key << "duration" << YAML::Value << num(e.duration_s);
          out << YAML::Key << "profile" << YAML::Value << "quintic";
        } else if constexpr (std::is_same_v<T, JointSineEvent>) {
          out << YAML::Key << "event" << YAML::Value << "joint_sine";
          emitJoints(out, e.joints);
          emitPerJoint(out, "amplitude_rad", e.amplitude, e.joints);
          emitPerJoint(out, "frequency_hz", e.frequency_hz, e.joints);
          emitPerJoint(out, "phase_rad", e.phase, e.joints);
          if (e.around_current) {
            out << YAML::Key << "around" << YAML::Value << "current";
          } else {
            emitPerJoint(out, "center_rad", e.center, e.joints);
          }
        } else if constexpr (std::is_same_v<T, JointCommandEvent>) {
          out << YAML::Key << "event" << YAML::Value << "joint_command";
          out << YAML::Key << "mode" << YAML::Value << toString(e.mode);
        } else if constexpr (std::is_same_v<T, FeaturesEvent>) {
          out << YAML::Key << "event" << YAML::Value << "features";
          emitFlag(out, "friction_compensation", e.friction_compensation);
          emitFlag(out, "gravity_compensation", e.gravity_compensation);
        } else if constexpr (std::is_same_v<T, InputEvent>) {
          out << YAML::Key << "event" << YAML::Value << "input";
          emitFlag(out, "arm_secured", e.arm_secured);
          emitFlag(out, "emergency_button", e.emergency_button);
        } else {
          static_assert(!sizeof(T), "every event type must be written back");
        }
      },
      action);
}

void emitExpectation(YAML::Emitter& out, const ExpectationSpec& e) {
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << e.name;
  out << YAML::Key << "signal" << YAML::Value << e.signal;
  if (e.joints) emitJoints(out, e.joints);
  out << YAML::Key << "stat" << YAML::Value << toString(e.stat);
  if (e.stat == Stat::kAt || e.stat == Stat::kTextAt) {
    out << YAML::Key << "at" << YAML::Value << num(e.at_s);
  } else {
    out << YAML::Key << "from" << YAML::Value << num(e.from_s);
    out << YAML::Key << "to" << YAML::Value << num(e.to_s);
  }
  if (e.text) {
    out << YAML::Key << "equals" << YAML::Value << e.text_value;
  } else {
    // Dimensionless and time values take a bare key; the others their SI suffix.
    const std::string unit = (e.dim == Dimension::kNone || e.dim == Dimension::kTime)
                                 ? ""
                                 : "_" + std::string(siSuffix(e.dim));
    out << YAML::Key << std::string(toString(e.compare)) + unit << YAML::Value << num(e.limit);
    if (e.compare == Compare::kEquals) {
      out << YAML::Key << "tolerance" + unit << YAML::Value << num(e.tolerance);
    }
  }
  out << YAML::EndMap;
}

}  // namespace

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

  out << YAML::Key << "initial" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "condition" << YAML::Value << toString(sc.initial);
  emitPerJoint(out, "q_rad", sc.q0, kAllJoints);
  out << YAML::EndMap;

  for (const ParameterSection& s : sc.parameters) {
    out << YAML::Key << s.name << YAML::Value;
    if (s.tree.size() == 0) {
      out << YAML::Flow << YAML::BeginMap << YAML::EndMap;
    } else {
      out << s.tree;
    }
  }

  out << YAML::Key << "timeline" << YAML::Value << YAML::BeginSeq;
  for (const TimedEvent& te : sc.timeline) {
    out << YAML::BeginMap << YAML::Key << "t" << YAML::Value << num(te.t);
    emitAction(out, te.action);
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;

  out << YAML::Key << "expect" << YAML::Value << YAML::BeginSeq;
  for (const ExpectationSpec& e : sc.expectations) emitExpectation(out, e);
  out << YAML::EndSeq;
  out << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

}  // namespace remedi::scenarios
