#include "remedi/scenarios/controller_params_yaml.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <set>

#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The contact force the patient may ever see [N] (paper 2.2): the ceiling of the limit.
constexpr double kMaxContactForceLimit = 40.0;

std::string list(const std::set<std::string>& keys) {
  std::string out;
  for (const auto& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

// Checks that `node` is a mapping with exactly `keys` (every default key present, no other).
void checkKeys(const YAML::Node& node, const std::string& source, const std::string& prefix,
               const std::set<std::string>& keys) {
  const std::string where_name =
      prefix.empty() ? "(top level)" : prefix.substr(0, prefix.size() - 1);
  if (!node.IsMap()) fail(source, node, where_name, "a mapping of " + list(keys), describe(node));
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    if (!keys.count(key))
      fail(source, kv.first, prefix + key, "one of: " + list(keys), "unknown key");
  }
  for (const auto& k : keys) {
    if (!node[k].IsDefined()) {
      fail(source, node, prefix + k, "a value", "nothing (the key is missing)");
    }
  }
}

std::string rangeText(double lo, double hi, bool lo_open, bool hi_open) {
  auto n = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return std::string(buf);
  };
  if (std::isinf(hi)) return std::string("a number ") + (lo_open ? "> " : ">= ") + n(lo);
  return std::string("a number in ") + (lo_open ? "(" : "[") + n(lo) + ", " + n(hi) +
         (hi_open ? ")" : "]");
}

// A number in a range; `allow_inf` accepts .inf / inf as +infinity.
double number(const std::string& source, const YAML::Node& node, const std::string& key, double lo,
              double hi, bool lo_open = false, bool hi_open = false, bool allow_inf = false) {
  double v = 0.0;
  if (allow_inf && node.IsScalar() && isUntagged(node) &&
      (node.Scalar() == ".inf" || node.Scalar() == "inf" || node.Scalar() == ".Inf")) {
    v = kInf;
  } else {
    v = readNumber(source, node, key);
  }
  const bool ok = (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (!ok) {
    fail(source, node, key, rangeText(lo, hi, lo_open, hi_open) + (allow_inf ? " (or .inf)" : ""),
         describe(node));
  }
  return v;
}

double positive(const std::string& source, const YAML::Node& node, const std::string& key) {
  return number(source, node, key, 0.0, kInf, true);
}

int wholeNumber(const std::string& source, const YAML::Node& node, const std::string& key, int lo,
                int hi) {
  const double v = readNumber(source, node, key);
  if (v != std::floor(v) || v < lo || v > hi) {
    fail(source, node, key,
         "a whole number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
         describe(node));
  }
  return static_cast<int>(v);
}

bool boolean(const std::string& source, const YAML::Node& node, const std::string& key) {
  if (node.IsScalar()) {
    const std::string& v = node.Scalar();
    if (v == "true") return true;
    if (v == "false") return false;
  }
  fail(source, node, key, "true or false", describe(node));
}

}  // namespace

ArmControllerParams loadControllerParams(const YAML::Node& tree, const std::string& source,
                                         const ArmParams& arm, const FirmwareParams& firmware) {
  checkKeys(tree, source, "",
            {"admittance", "ik", "force_cap", "ft", "monitoring", "hand_lead", "homing_speed",
             "trajectory_velocity_fraction", "trajectory_acceleration", "settle_tolerance",
             "rest_velocity"});
  ArmControllerParams p;
  p.arm = arm;

  const YAML::Node a = tree["admittance"];
  checkKeys(a, source, "admittance.",
            {"mass", "damping", "stiffness", "inertia_o", "damping_o", "stiffness_o"});
  p.admittance.mass = positive(source, a["mass"], "admittance.mass");
  p.admittance.damping = positive(source, a["damping"], "admittance.damping");
  p.admittance.stiffness = positive(source, a["stiffness"], "admittance.stiffness");
  p.admittance.inertia_o = positive(source, a["inertia_o"], "admittance.inertia_o");
  p.admittance.damping_o = positive(source, a["damping_o"], "admittance.damping_o");
  p.admittance.stiffness_o = positive(source, a["stiffness_o"], "admittance.stiffness_o");

  const YAML::Node ik = tree["ik"];
  checkKeys(ik, source, "ik.",
            {"sigma_threshold", "lambda_max", "velocity_fraction", "nullspace_fraction",
             "limit_gain", "posture_gain", "clik_gain"});
  p.ik.sigma_threshold = number(source, ik["sigma_threshold"], "ik.sigma_threshold", 0.0, kInf);
  p.ik.lambda_max = number(source, ik["lambda_max"], "ik.lambda_max", 0.0, kInf);
  p.ik.velocity_fraction =
      number(source, ik["velocity_fraction"], "ik.velocity_fraction", 0.0, 1.0, true);
  p.ik.nullspace_fraction =
      number(source, ik["nullspace_fraction"], "ik.nullspace_fraction", 0.0, 1.0);
  p.ik.limit_gain = number(source, ik["limit_gain"], "ik.limit_gain", 0.0, kInf);
  p.ik.posture_gain = number(source, ik["posture_gain"], "ik.posture_gain", 0.0, kInf);
  p.ik.clik_gain = number(source, ik["clik_gain"], "ik.clik_gain", 0.0, 1.0 / p.ik.dt, false, true);
  p.ik.q_posture = arm.q_init;

  const YAML::Node cap = tree["force_cap"];
  checkKeys(cap, source, "force_cap.", {"force_cap", "contact_threshold", "approach_speed"});
  p.force_cap.force_cap = positive(source, cap["force_cap"], "force_cap.force_cap");
  p.force_cap.contact_threshold =
      positive(source, cap["contact_threshold"], "force_cap.contact_threshold");
  p.force_cap.approach_speed = number(source, cap["approach_speed"], "force_cap.approach_speed",
                                      0.0, kInf, true, false, true);

  const YAML::Node ft = tree["ft"];
  checkKeys(ft, source, "ft.",
            {"cutoff_hz", "range_force", "range_torque", "frozen_ticks", "inertia_compensation",
             "accel_window", "tare_samples", "brake_hold_s"});
  p.ft.cutoff_hz = number(source, ft["cutoff_hz"], "ft.cutoff_hz", 0.0, 0.5 / p.ft.dt, false, true);
  const double rf = positive(source, ft["range_force"], "ft.range_force");
  const double rt = positive(source, ft["range_torque"], "ft.range_torque");
  p.ft.range << rf, rf, rf, rt, rt, rt;
  p.ft.frozen_ticks = wholeNumber(source, ft["frozen_ticks"], "ft.frozen_ticks", 1, 100000);
  p.ft.inertia_compensation =
      boolean(source, ft["inertia_compensation"], "ft.inertia_compensation");
  p.ft.accel_window =
      wholeNumber(source, ft["accel_window"], "ft.accel_window", 1, kMaxAccelWindow);
  p.ft.tare_samples = wholeNumber(source, ft["tare_samples"], "ft.tare_samples", 1, 100000);
  p.ft.brake_hold_s = number(source, ft["brake_hold_s"], "ft.brake_hold_s", 0.0, 10.0);

  const YAML::Node m = tree["monitoring"];
  checkKeys(
      m, source, "monitoring.",
      {"following_error_limit_deg", "joint_limit_margin", "encoder_jump_factor",
       "encoder_jump_floor", "contact_force_limit", "board_timeout_ticks", "master_timeout_ticks",
       "task_space_error_limit", "task_space_orientation_limit", "task_space_error_time"});
  const YAML::Node fe = m["following_error_limit_deg"];
  const std::string fe_key = "monitoring.following_error_limit_deg";
  if (fe.IsScalar() && fe.Scalar() == "firmware") {
    for (int i = 0; i < kNumJoints; ++i) {
      p.monitoring.following_error_limit[i] = firmware.joints[i].following_error_limit;
    }
  } else {
    constexpr double kDeg = std::numbers::pi / 180.0;
    if (fe.IsScalar()) {
      const double v = number(source, fe, fe_key, 0.0, 180.0, true);
      p.monitoring.following_error_limit.fill(v * kDeg);
    } else if (fe.IsSequence() && fe.size() == kNumJoints) {
      for (std::size_t i = 0; i < kNumJoints; ++i) {
        p.monitoring.following_error_limit[i] =
            number(source, fe[i], fe_key + "[" + std::to_string(i) + "]", 0.0, 180.0, true) * kDeg;
      }
    } else {
      fail(source, fe, fe_key, "'firmware', one number or a list of 7 numbers [deg]", describe(fe));
    }
  }
  p.monitoring.joint_limit_margin =
      number(source, m["joint_limit_margin"], "monitoring.joint_limit_margin", 0.0, 1.0);
  p.monitoring.encoder_jump_factor =
      positive(source, m["encoder_jump_factor"], "monitoring.encoder_jump_factor");
  p.monitoring.encoder_jump_floor =
      number(source, m["encoder_jump_floor"], "monitoring.encoder_jump_floor", 0.0, kInf);
  // A safety limit (paper 2.2: 40 N on the patient): it may be lowered, never raised.
  p.monitoring.contact_force_limit =
      number(source, m["contact_force_limit"], "monitoring.contact_force_limit", 0.0,
             kMaxContactForceLimit, true);
  if (!(p.force_cap.force_cap < p.monitoring.contact_force_limit)) {
    fail(source, cap["force_cap"], "force_cap.force_cap",
         "a number below monitoring.contact_force_limit (" +
             std::to_string(p.monitoring.contact_force_limit) + " N)",
         describe(cap["force_cap"]));
  }
  p.monitoring.board_timeout_ticks =
      wholeNumber(source, m["board_timeout_ticks"], "monitoring.board_timeout_ticks", 1, 100000);
  p.monitoring.master_timeout_ticks =
      wholeNumber(source, m["master_timeout_ticks"], "monitoring.master_timeout_ticks", 1, 100000);
  p.monitoring.task_space_error_limit = number(source, m["task_space_error_limit"],
                                               "monitoring.task_space_error_limit", 0.0, 1.0, true);
  p.monitoring.task_space_orientation_limit =
      number(source, m["task_space_orientation_limit"], "monitoring.task_space_orientation_limit",
             0.0, std::numbers::pi, true);
  p.monitoring.task_space_error_time =
      number(source, m["task_space_error_time"], "monitoring.task_space_error_time", 0.0, 10.0);

  const YAML::Node hl = tree["hand_lead"];
  checkKeys(hl, source, "hand_lead.",
            {"damping", "damping_o", "dead_band_force", "dead_band_torque", "max_speed",
             "max_angular_speed"});
  p.hand_lead.damping = positive(source, hl["damping"], "hand_lead.damping");
  p.hand_lead.damping_o = positive(source, hl["damping_o"], "hand_lead.damping_o");
  p.hand_lead.dead_band_force =
      number(source, hl["dead_band_force"], "hand_lead.dead_band_force", 0.0, kInf);
  p.hand_lead.dead_band_torque =
      number(source, hl["dead_band_torque"], "hand_lead.dead_band_torque", 0.0, kInf);
  p.hand_lead.max_speed = positive(source, hl["max_speed"], "hand_lead.max_speed");
  p.hand_lead.max_angular_speed =
      positive(source, hl["max_angular_speed"], "hand_lead.max_angular_speed");

  p.homing_speed = number(source, tree["homing_speed"], "homing_speed", 0.0, 0.2, true);
  p.trajectory_velocity_fraction = number(source, tree["trajectory_velocity_fraction"],
                                          "trajectory_velocity_fraction", 0.0, 1.0, true);
  p.trajectory_acceleration =
      positive(source, tree["trajectory_acceleration"], "trajectory_acceleration");
  p.settle_tolerance = positive(source, tree["settle_tolerance"], "settle_tolerance");
  p.rest_velocity = positive(source, tree["rest_velocity"], "rest_velocity");
  return p;
}

}  // namespace remedi::scenarios
