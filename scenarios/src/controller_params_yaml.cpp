#include "remedi/scenarios/controller_params_yaml.hpp"

#include <limits>
#include <numbers>

#include "remedi/scenarios/param_fields.hpp"
#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The contact force the patient may ever see [N] (paper 2.2): the ceiling of the limit.
constexpr double kMaxContactForceLimit = 40.0;

// Ranges as the controller's own constructors enforce them, so that a file that loads never
// makes the ArmController throw. Every key of models/controller.yaml must be there.
constexpr ParamSpec kPositive{.min = 0.0, .open_min = true};
constexpr ParamSpec kNonNegative{.min = 0.0};

// models/controller.yaml's keys, declared once: the key check (ParamKeys, every key
// present and no other) and the reader (ParamReader) walk this list.
template <class A>
void controllerFields(A& a, ArmControllerParams& p, const YAML::Node& tree,
                      const std::string& source, const FirmwareParams& firmware) {
  a.map("admittance", [&p](auto& m) {
    m.number("mass", p.admittance.mass, kPositive);
    m.number("damping", p.admittance.damping, kPositive);
    m.number("stiffness", p.admittance.stiffness, kPositive);
    m.number("inertia_o", p.admittance.inertia_o, kPositive);
    m.number("damping_o", p.admittance.damping_o, kPositive);
    m.number("stiffness_o", p.admittance.stiffness_o, kPositive);
  });
  a.map("ik", [&p](auto& m) {
    m.number("sigma_threshold", p.ik.sigma_threshold, kNonNegative);
    m.number("lambda_max", p.ik.lambda_max, kNonNegative);
    m.number("velocity_fraction", p.ik.velocity_fraction,
             {.min = 0.0, .max = 1.0, .open_min = true});
    m.number("nullspace_fraction", p.ik.nullspace_fraction, {.min = 0.0, .max = 1.0});
    m.number("limit_gain", p.ik.limit_gain, kNonNegative);
    m.number("posture_gain", p.ik.posture_gain, kNonNegative);
    m.number("clik_gain", p.ik.clik_gain, {.min = 0.0, .max = 1.0 / p.ik.dt, .open_max = true});
  });
  a.map("force_cap", [&p](auto& m) {
    m.number("force_cap", p.force_cap.force_cap, kPositive);
    m.number("contact_threshold", p.force_cap.contact_threshold, kPositive);
    m.number("approach_speed", p.force_cap.approach_speed,
             {.min = 0.0, .open_min = true, .allow_inf = true});
  });
  a.map("ft", [&p](auto& m) {
    m.number("cutoff_hz", p.ft.cutoff_hz, {.min = 0.0, .max = 0.5 / p.ft.dt, .open_max = true});
    double rf = 0.0, rt = 0.0;
    m.number("range_force", rf, kPositive);
    m.number("range_torque", rt, kPositive);
    p.ft.range << rf, rf, rf, rt, rt, rt;
    m.wholeNumber("frozen_ticks", p.ft.frozen_ticks, {.min = 1, .max = 100000});
    m.boolean("inertia_compensation", p.ft.inertia_compensation);
    m.wholeNumber("accel_window", p.ft.accel_window, {.min = 1, .max = kMaxAccelWindow});
    m.wholeNumber("tare_samples", p.ft.tare_samples, {.min = 1, .max = 100000});
    m.number("brake_hold_s", p.ft.brake_hold_s, {.min = 0.0, .max = 10.0});
  });
  a.map("monitoring", [&](auto& m) {
    m.custom("following_error_limit_deg", [&](const YAML::Node& fe, const std::string& fe_key) {
      // 'firmware' (the firmware's limits), one number or a list of 7 [deg].
      if (fe.IsScalar() && fe.Scalar() == "firmware") {
        for (int i = 0; i < kNumJoints; ++i) {
          p.monitoring.following_error_limit[i] = firmware.joints[i].following_error_limit;
        }
        return;
      }
      constexpr double kDeg = std::numbers::pi / 180.0;
      auto degrees = [&](const YAML::Node& n, const std::string& key) {
        const double v = readNumber(source, n, key);
        if (!(v > 0.0 && v <= 180.0)) fail(source, n, key, "a number in (0, 180]", describe(n));
        return v * kDeg;
      };
      if (fe.IsScalar()) {
        p.monitoring.following_error_limit.fill(degrees(fe, fe_key));
      } else if (fe.IsSequence() && fe.size() == kNumJoints) {
        for (std::size_t i = 0; i < kNumJoints; ++i) {
          p.monitoring.following_error_limit[i] =
              degrees(fe[i], fe_key + "[" + std::to_string(i) + "]");
        }
      } else {
        fail(source, fe, fe_key, "'firmware', one number or a list of 7 numbers [deg]",
             describe(fe));
      }
    });
    m.number("joint_limit_margin", p.monitoring.joint_limit_margin, {.min = 0.0, .max = 1.0});
    m.number("encoder_jump_factor", p.monitoring.encoder_jump_factor, kPositive);
    m.number("encoder_jump_floor", p.monitoring.encoder_jump_floor, kNonNegative);
    // A safety limit (paper 2.2: 40 N on the patient): it may be lowered, never raised.
    m.number("contact_force_limit", p.monitoring.contact_force_limit,
             {.min = 0.0, .max = kMaxContactForceLimit, .open_min = true});
    m.check([&](const auto&) {
      if (!(p.force_cap.force_cap < p.monitoring.contact_force_limit)) {
        const YAML::Node cap = tree["force_cap"]["force_cap"];
        fail(source, cap, "force_cap.force_cap",
             "a number below monitoring.contact_force_limit (" +
                 std::to_string(p.monitoring.contact_force_limit) + " N)",
             describe(cap));
      }
    });
    m.wholeNumber("board_timeout_ticks", p.monitoring.board_timeout_ticks,
                  {.min = 1, .max = 100000});
    m.wholeNumber("master_timeout_ticks", p.monitoring.master_timeout_ticks,
                  {.min = 1, .max = 100000});
    m.number("task_space_error_limit", p.monitoring.task_space_error_limit,
             {.min = 0.0, .max = 1.0, .open_min = true});
    m.number("task_space_orientation_limit", p.monitoring.task_space_orientation_limit,
             {.min = 0.0, .max = std::numbers::pi, .open_min = true});
    m.number("task_space_error_time", p.monitoring.task_space_error_time,
             {.min = 0.0, .max = 10.0});
  });
  a.map("hand_lead", [&p](auto& m) {
    m.number("damping", p.hand_lead.damping, kPositive);
    m.number("damping_o", p.hand_lead.damping_o, kPositive);
    m.number("dead_band_force", p.hand_lead.dead_band_force, kNonNegative);
    m.number("dead_band_torque", p.hand_lead.dead_band_torque, kNonNegative);
    m.number("max_speed", p.hand_lead.max_speed, kPositive);
    m.number("max_angular_speed", p.hand_lead.max_angular_speed, kPositive);
  });
  a.number("homing_speed", p.homing_speed, {.min = 0.0, .max = 0.2, .open_min = true});
  a.number("trajectory_velocity_fraction", p.trajectory_velocity_fraction,
           {.min = 0.0, .max = 1.0, .open_min = true});
  a.number("trajectory_acceleration", p.trajectory_acceleration, kPositive);
  a.number("settle_tolerance", p.settle_tolerance, kPositive);
  a.number("rest_velocity", p.rest_velocity, kPositive);
}

}  // namespace

ArmControllerParams loadControllerParams(const YAML::Node& tree, const std::string& source,
                                         const ArmParams& arm, const FirmwareParams& firmware) {
  ArmControllerParams p;
  p.arm = arm;
  readParams(tree, source, KeyCheck::kExactKeys,
             [&](auto& a) { controllerFields(a, p, tree, source, firmware); });
  p.ik.q_posture = arm.q_init;
  return p;
}

}  // namespace remedi::scenarios
