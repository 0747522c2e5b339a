#include "remedi/scenarios/params_yaml.hpp"

#include <numbers>

#include "remedi/scenarios/anatomy_yaml.hpp"
#include "remedi/scenarios/param_fields.hpp"
#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
/// The firmware's home-switch check of a latched offset (JointLoopParams::home_tolerance):
/// 0.01 rad, an engineering estimate well above one encoder count (2e-5 rad) and a cam
/// switch's edge repeatability (assumed ~1e-3 rad) (docs/model-parameters.md) [rad].
constexpr double kHomeTolerance = 0.01;

// The keys of each file, declared once: the unknown-key check (ParamKeys) and the reader
// (ParamReader) walk the same list.

// models/firmware.yaml, per joint (the gains of the cascade) and for all joints.
struct FirmwareFile {
  std::array<double, kNumJoints> kp{}, kv{}, ki{}, ilim{}, fs{}, thr{}, ferr{};
  double velocity_filter_hz = 0.0, homing_velocity_limit = 0.0;
  template <class A>
  void serialize(A& a) {
    a.perJoint("kp_position", kp, {.min = 0.0});
    a.perJoint("kp_velocity", kv, {.min = 0.0});
    a.perJoint("ki_velocity", ki, {.min = 0.0});
    a.perJoint("integral_limit", ilim, {.min = 0.0});
    a.perJoint("static_friction", fs, {.min = 0.0});
    a.perJoint("friction_threshold", thr, {.min = 0.0});
    a.check([this](const auto& r) {
      for (int i = 0; i < kNumJoints; ++i) {
        // The friction feed-forward divides by it (ramp width of the compensation).
        if (!(thr[i] > 0.0)) {
          r.fail("friction_threshold", "values > 0",
                 "joint " + std::to_string(i + 1) + " = " + std::to_string(thr[i]));
        }
      }
    });
    a.perJoint("following_error_limit_deg", ferr, {.min = 0.0, .scale = kDeg});
    // Below the Nyquist frequency of the 1 kHz loop.
    a.number("velocity_filter_hz", velocity_filter_hz,
             {.max = 500.0,
              .open_max = true,
              .positive = true,
              .expected = "a number in (0, 500) Hz (below the Nyquist frequency of the 1 kHz "
                          "loop)"});
    a.number("homing_velocity_limit", homing_velocity_limit, {.positive = true});
  }
};

template <class A>
void plantFields(A& a, sim::PlantParams& p) {
  a.perJoint("gear_ratio", p.gear_ratio, {.min = 1.0});
  a.wholeNumber("encoder_lines", p.encoder_lines, {.positive = true, .expected = "a whole number"});
  a.number("current_time_constant", p.current_time_constant,
           {.min = 0.0, .expected = "a number >= 0"});
  a.perJoint("brake_torque", p.brake_torque, {.min = 0.0});
  a.perJoint("home_angle_deg", p.home_angle, {.min = -360.0, .scale = kDeg});
  a.map("ft", [&p](auto& ft) {
    ft.number("noise_force", p.ft_noise_force);
    ft.number("noise_torque", p.ft_noise_torque);
    ft.check([&p](const auto& r) {
      if (p.ft_noise_force < 0.0 || p.ft_noise_torque < 0.0) {
        r.failHere("noise_*", "noise standard deviations >= 0", "a negative value");
      }
    });
    ft.numbers("bias", p.ft_bias);
    ft.number("range_force", p.ft_range_force, {.positive = true});
    ft.number("range_torque", p.ft_range_torque, {.positive = true});
  });
}

template <class A>
void tissueFields(A& a, sim::TissueParams& t) {
  a.number("stiffness", t.stiffness, {.positive = true});
  a.number("exponent", t.exponent,
           {.min = 1.0, .max = 3.0, .positive = true, .expected = "a number in [1, 3]"});
  a.number("damping", t.damping);
  a.number("friction", t.friction);
  a.check([&t](const auto& r) {
    if (t.damping < 0.0) r.fail("damping", "a number >= 0");
    if (t.friction < 0.0 || t.friction > 1.0) r.fail("friction", "a number in [0, 1]");
  });
}

// The ultrasound image (ultrasound_params.hpp, docs/ultrasound.md).
template <class A>
void probeFields(A& a, sim::ProbeImagingParams& p) {
  a.number("frequency_mhz", p.frequency, {.min = 0.5, .max = 20.0, .scale = 1e6});
  a.number("sector_deg", p.sector_deg, {.min = 10.0, .max = 120.0});
  a.number("depth", p.depth, {.min = 0.02, .max = 0.3});
  if (p.kind == sim::ProbeKind::kConvex) {
    a.number("radius", p.radius, {.min = 0.005, .max = 0.2});
  } else {
    a.number("aperture", p.aperture, {.min = 0.005, .max = 0.1});
  }
  a.wholeNumber("lines", p.lines,
                {.min = 16, .max = 1024, .expected = "a whole number in [16, 1024]"});
  a.wholeNumber("samples", p.samples,
                {.min = 32, .max = 4096, .expected = "a whole number in [32, 4096]"});
  a.number("coupling_indentation", p.coupling_indentation, {.min = 0.0, .max = 0.02});
}

template <class A>
void imagingFields(A& a, sim::ImagingParams& p) {
  a.boolean("enabled", p.enabled);
  a.custom("probe", [&a, &p](const YAML::Node& n, const std::string& key) {
    if (n.IsScalar() && (n.Scalar() == "convex" || n.Scalar() == "phased")) {
      p.probe = n.Scalar();
      return;
    }
    if constexpr (requires { a.source(); })
      fail(a.source(), n, key, "convex or phased", describe(n));
  });
  a.map("convex", [&p](auto& c) { probeFields(c, p.convex); });
  a.map("phased", [&p](auto& c) { probeFields(c, p.phased); });
  a.number("tgc_attenuation", p.tgc_attenuation, {.min = 0.0, .max = 5.0});
  a.number("dynamic_range_db", p.dynamic_range_db, {.min = 10.0, .max = 120.0});
  a.number("gain_db", p.gain_db, {.min = -100.0, .max = 100.0});
  a.number("specular_gain", p.specular_gain, {.min = 0.0, .max = 1000.0});
  a.number("speckle_cell", p.speckle_cell, {.min = 1e-5, .max = 0.01});
  a.wholeNumber("width", p.width,
                {.min = 32, .max = 2048, .expected = "a whole number in [32, 2048]"});
  a.wholeNumber("height", p.height,
                {.min = 32, .max = 2048, .expected = "a whole number in [32, 2048]"});
  a.number("log_rate", p.log_rate, {.min = 1.0, .max = 1000.0});
}

template <class A>
void patientFields(A& a, sim::PatientParams& p) {
  a.map("abdomen", [&p](auto& t) { tissueFields(t, p.abdomen); });
  a.map("chest", [&p](auto& t) { tissueFields(t, p.chest); });
  a.map("breathing", [&p](auto& b) {
    b.number("amplitude", p.breathing_amplitude);
    b.number("rate", p.breathing_rate);
    b.check([&p](const auto& r) {
      if (p.breathing_amplitude < 0.0 || p.breathing_amplitude > 0.05) {
        r.fail("amplitude", "a number in [0, 0.05] m");
      }
      if (p.breathing_rate < 0.0 || p.breathing_rate > 2.0) r.fail("rate", "a number in [0, 2] Hz");
    });
  });
  a.number("slip_velocity", p.slip_velocity, {.positive = true});
  a.map("imaging", [&p](auto& im) { imagingFields(im, p.imaging); });
  a.custom("anatomy", [&a, &p](const YAML::Node& n, const std::string& key) {
    if constexpr (requires { a.source(); }) p.anatomy = readAnatomy(n, a.source(), key);
  });
}

}  // namespace

FirmwareParams loadFirmwareParams(const YAML::Node& tree, const std::string& source,
                                  const RobotModel& model, const sim::PlantParams& plant) {
  FirmwareFile f;
  readParams(tree, source, KeyCheck::kUnknownKeys, [&f](auto& a) { f.serialize(a); });
  FirmwareParams p;
  p.velocity_filter_hz = f.velocity_filter_hz;
  p.homing_velocity_limit = f.homing_velocity_limit;
  for (int i = 0; i < kNumJoints; ++i) {
    JointLoopParams& j = p.joints[i];
    j.kp_position = f.kp[i];
    j.kp_velocity = f.kv[i];
    j.ki_velocity = f.ki[i];
    j.integral_limit = f.ilim[i];
    j.static_friction = f.fs[i];
    j.friction_threshold = f.thr[i];
    j.following_error_limit = f.ferr[i];
    j.velocity_limit = model.limits()[i].velocity;
    j.torque_limit = model.limits()[i].effort;
    j.counts_per_rad = sim::countsPerRad(plant, i);
    j.home_angle = plant.home_angle[i];
    j.home_tolerance = kHomeTolerance;  // the home switch checks the latched offset
  }
  return p;
}

sim::PlantParams loadPlantParams(const YAML::Node& tree, const std::string& source) {
  sim::PlantParams p;
  readParams(tree, source, KeyCheck::kUnknownKeys, [&p](auto& a) { plantFields(a, p); });
  return p;
}

sim::PatientParams loadPatientParams(const YAML::Node& tree, const std::string& source) {
  sim::PatientParams p;
  readParams(tree, source, KeyCheck::kUnknownKeys, [&p](auto& a) { patientFields(a, p); });
  return p;
}

}  // namespace remedi::scenarios
