#include "remedi/scenarios/params_yaml.hpp"

#include <numbers>
#include <set>

#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

void rejectUnknownKeys(const YAML::Node& map, const std::string& source,
                       const std::set<std::string>& known, const std::string& prefix) {
  if (!map.IsMap())
    fail(source, map, prefix.empty() ? "(top level)" : prefix, "a mapping", describe(map));
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    if (!known.count(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      fail(source, kv.first, prefix + key, "one of: " + list, "unknown key");
    }
  }
}

// A per-joint value: one number for all joints, or a list of 7; each must be >= min.
std::array<double, kNumJoints> perJoint(const std::string& source, const YAML::Node& node,
                                        const std::string& key, double min, double scale = 1.0) {
  std::array<double, kNumJoints> out{};
  if (node.IsDefined() && node.IsScalar()) {
    out.fill(readNumber(source, node, key) * scale);
  } else {
    const auto values = readNumbers(source, node, key, kNumJoints);
    for (int i = 0; i < kNumJoints; ++i) out[i] = values[i] * scale;
  }
  for (int i = 0; i < kNumJoints; ++i) {
    if (out[i] < min * scale) {
      fail(source, node, key, "values >= " + std::to_string(min),
           "joint " + std::to_string(i + 1) + " = " + std::to_string(out[i] / scale));
    }
  }
  return out;
}

double positive(const std::string& source, const YAML::Node& node, const std::string& key) {
  const double v = readNumber(source, node, key);
  if (!(v > 0.0)) fail(source, node, key, "a positive number", describe(node));
  return v;
}

}  // namespace

FirmwareParams loadFirmwareParams(const YAML::Node& tree, const std::string& source,
                                  const RobotModel& model, const sim::PlantParams& plant) {
  rejectUnknownKeys(tree, source,
                    {"kp_position", "kp_velocity", "ki_velocity", "integral_limit",
                     "static_friction", "friction_threshold", "following_error_limit_deg",
                     "velocity_filter_hz", "homing_velocity_limit"},
                    "");
  const auto kp = perJoint(source, tree["kp_position"], "kp_position", 0.0);
  const auto kv = perJoint(source, tree["kp_velocity"], "kp_velocity", 0.0);
  const auto ki = perJoint(source, tree["ki_velocity"], "ki_velocity", 0.0);
  const auto ilim = perJoint(source, tree["integral_limit"], "integral_limit", 0.0);
  const auto fs = perJoint(source, tree["static_friction"], "static_friction", 0.0);
  const auto thr = perJoint(source, tree["friction_threshold"], "friction_threshold", 0.0);
  for (int i = 0; i < kNumJoints; ++i) {
    // The friction feed-forward divides by it (ramp width of the compensation).
    if (!(thr[i] > 0.0)) {
      fail(source, tree["friction_threshold"], "friction_threshold", "values > 0",
           "joint " + std::to_string(i + 1) + " = " + std::to_string(thr[i]));
    }
  }
  const auto ferr =
      perJoint(source, tree["following_error_limit_deg"], "following_error_limit_deg", 0.0, kDeg);
  FirmwareParams p;
  p.velocity_filter_hz = positive(source, tree["velocity_filter_hz"], "velocity_filter_hz");
  if (!(p.velocity_filter_hz < 500.0)) {  // the Nyquist frequency of the 1 kHz loop
    fail(source, tree["velocity_filter_hz"], "velocity_filter_hz",
         "a number in (0, 500) Hz (below the Nyquist frequency of the 1 kHz loop)",
         describe(tree["velocity_filter_hz"]));
  }
  p.homing_velocity_limit =
      positive(source, tree["homing_velocity_limit"], "homing_velocity_limit");
  for (int i = 0; i < kNumJoints; ++i) {
    JointLoopParams& j = p.joints[i];
    j.kp_position = kp[i];
    j.kp_velocity = kv[i];
    j.ki_velocity = ki[i];
    j.integral_limit = ilim[i];
    j.static_friction = fs[i];
    j.friction_threshold = thr[i];
    j.following_error_limit = ferr[i];
    j.velocity_limit = model.limits()[i].velocity;
    j.torque_limit = model.limits()[i].effort;
    j.counts_per_rad = sim::countsPerRad(plant, i);
    j.home_angle = plant.home_angle[i];
  }
  return p;
}

sim::PlantParams loadPlantParams(const YAML::Node& tree, const std::string& source) {
  rejectUnknownKeys(tree, source,
                    {"gear_ratio", "encoder_lines", "current_time_constant", "brake_torque",
                     "home_angle_deg", "ft"},
                    "");
  sim::PlantParams p;
  p.gear_ratio = perJoint(source, tree["gear_ratio"], "gear_ratio", 1.0);
  const double lines = positive(source, tree["encoder_lines"], "encoder_lines");
  if (lines != static_cast<int>(lines)) {
    fail(source, tree["encoder_lines"], "encoder_lines", "a whole number",
         describe(tree["encoder_lines"]));
  }
  p.encoder_lines = static_cast<int>(lines);
  p.current_time_constant =
      readNumber(source, tree["current_time_constant"], "current_time_constant");
  if (p.current_time_constant < 0.0) {
    fail(source, tree["current_time_constant"], "current_time_constant", "a number >= 0",
         describe(tree["current_time_constant"]));
  }
  p.brake_torque = perJoint(source, tree["brake_torque"], "brake_torque", 0.0);
  const auto home = perJoint(source, tree["home_angle_deg"], "home_angle_deg", -360.0, kDeg);
  p.home_angle = home;
  const YAML::Node ft = tree["ft"];
  rejectUnknownKeys(ft, source,
                    {"noise_force", "noise_torque", "bias", "range_force", "range_torque"}, "ft.");
  p.ft_noise_force = readNumber(source, ft["noise_force"], "ft.noise_force");
  p.ft_noise_torque = readNumber(source, ft["noise_torque"], "ft.noise_torque");
  if (p.ft_noise_force < 0.0 || p.ft_noise_torque < 0.0) {
    fail(source, ft, "ft.noise_*", "noise standard deviations >= 0", "a negative value");
  }
  const auto bias = readNumbers(source, ft["bias"], "ft.bias", 6);
  for (int k = 0; k < 6; ++k) p.ft_bias[k] = bias[k];
  p.ft_range_force = positive(source, ft["range_force"], "ft.range_force");
  p.ft_range_torque = positive(source, ft["range_torque"], "ft.range_torque");
  return p;
}

sim::PatientParams loadPatientParams(const YAML::Node& tree, const std::string& source) {
  rejectUnknownKeys(tree, source, {"abdomen", "chest", "breathing", "slip_velocity"}, "");
  auto tissue = [&](const std::string& region) {
    const YAML::Node node = tree[region];
    rejectUnknownKeys(node, source, {"stiffness", "exponent", "damping", "friction"}, region + ".");
    sim::TissueParams t;
    t.stiffness = positive(source, node["stiffness"], region + ".stiffness");
    t.exponent = positive(source, node["exponent"], region + ".exponent");
    if (t.exponent < 1.0 || t.exponent > 3.0) {
      fail(source, node["exponent"], region + ".exponent", "a number in [1, 3]",
           describe(node["exponent"]));
    }
    t.damping = readNumber(source, node["damping"], region + ".damping");
    t.friction = readNumber(source, node["friction"], region + ".friction");
    if (t.damping < 0.0)
      fail(source, node["damping"], region + ".damping", "a number >= 0",
           describe(node["damping"]));
    if (t.friction < 0.0 || t.friction > 1.0) {
      fail(source, node["friction"], region + ".friction", "a number in [0, 1]",
           describe(node["friction"]));
    }
    return t;
  };
  sim::PatientParams p;
  p.abdomen = tissue("abdomen");
  p.chest = tissue("chest");
  const YAML::Node breathing = tree["breathing"];
  rejectUnknownKeys(breathing, source, {"amplitude", "rate"}, "breathing.");
  p.breathing_amplitude = readNumber(source, breathing["amplitude"], "breathing.amplitude");
  p.breathing_rate = readNumber(source, breathing["rate"], "breathing.rate");
  if (p.breathing_amplitude < 0.0 || p.breathing_amplitude > 0.05) {
    fail(source, breathing["amplitude"], "breathing.amplitude", "a number in [0, 0.05] m",
         describe(breathing["amplitude"]));
  }
  if (p.breathing_rate < 0.0 || p.breathing_rate > 2.0) {
    fail(source, breathing["rate"], "breathing.rate", "a number in [0, 2] Hz",
         describe(breathing["rate"]));
  }
  p.slip_velocity = positive(source, tree["slip_velocity"], "slip_velocity");
  return p;
}

}  // namespace remedi::scenarios
