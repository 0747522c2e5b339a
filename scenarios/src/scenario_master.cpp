// The scenario's `master:` section (docs/scenarios.md): the doctor's hand, pedal, channel
// and setpoint method, read strictly with the same MapReader as every other section.
#include <cmath>
#include <limits>
#include <numbers>

#include "remedi/scenarios/master_spec.hpp"
#include "remedi/scenarios/scenario_parse.hpp"
#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kMs = 1e-3;

// A list of `count` plain numbers (no unit) under a plain key.
std::vector<double> plainNumbers(const MapReader& r, const std::string& key, std::size_t count,
                                 const char* expected) {
  const YAML::Node n = r.get(key);
  if (!n.IsSequence() || n.size() != count) r.fail(key, expected, describe(n));
  std::vector<double> v(count);
  for (std::size_t i = 0; i < count; ++i) {
    v[i] = readScalarNumber(r.source(), n[i], r.keyPath(key) + "[" + std::to_string(i) + "]", -kInf,
                            kInf, unitsOf(Dimension::kNone)[0]);
  }
  return v;
}

Vector3d quantity3(const MapReader& r, const std::string& base, const Vector3d& fallback) {
  if (!r.has(base)) return fallback;
  const std::string key = r.quantityKey(base);
  const YAML::Node n = r.node()[key];
  if (!n.IsSequence() || n.size() != 3) r.fail(key, "a list of 3 numbers [x, y, z]", describe(n));
  const auto v = r.quantities(base, 3, -kInf, kInf);
  return Vector3d(v[0], v[1], v[2]);
}

LinkProfile readLink(const MapReader& r, const LinkProfile& defaults) {
  LinkProfile p = defaults;
  p.latency = r.numberOr("latency_ms", p.latency / kMs, 0.0, kInf) * kMs;
  p.jitter = r.numberOr("jitter_ms", p.jitter / kMs, 0.0, kInf) * kMs;
  if (r.has("loss")) {
    p.loss = r.number("loss", 0.0, 1.0);
    if (p.loss >= 1.0) r.fail("loss", "a probability in [0, 1)", describe(r.get("loss")));
  }
  return p;
}

void parseChannel(const Source& src, const YAML::Node& node, const std::string& path,
                  ChannelParams& c) {
  const MapReader r(src, node, path,
                    {"mode", "latency_ms", "jitter_ms", "loss", "backward", "wave_impedance_Ns_m",
                     "drift_gain_per_s"});
  if (r.has("mode")) {
    const YAML::Node m = r.get("mode");
    const std::string s = m.IsScalar() ? m.Scalar() : "";
    if (s == "direct") {
      c.mode = ChannelMode::kDirect;
    } else if (s == "wave") {
      c.mode = ChannelMode::kWave;
    } else {
      r.fail("mode", "direct or wave", describe(m));
    }
  }
  c.forward = readLink(r, c.forward);
  c.backward = c.forward;
  if (r.has("backward")) {
    const MapReader b(src, r.get("backward"), r.keyPath("backward"),
                      {"latency_ms", "jitter_ms", "loss"});
    c.backward = readLink(b, c.backward);
  }
  c.wave_impedance = r.numberOr("wave_impedance_Ns_m", c.wave_impedance, -kInf, kInf);
  c.drift_gain = r.numberOr("drift_gain_per_s", c.drift_gain, 0.0, kInf);
}

std::vector<HandKeyframe> parseHand(const Source& src, const MapReader& top) {
  const char* expected = "a list of keyframes {t, position_mm, euler_deg, pedal}";
  if (!top.has("hand")) top.failMissing("hand", expected);
  const YAML::Node hand = top.get("hand");
  if (!hand.IsSequence() || hand.size() == 0) top.fail("hand", expected, describe(hand));
  std::vector<HandKeyframe> keyframes;
  double t_prev = -1.0;
  for (std::size_t i = 0; i < hand.size(); ++i) {
    const MapReader r(src, hand[i], top.keyPath("hand[" + std::to_string(i) + "]"),
                      {"t", "position@length", "euler@angle", "pedal"});
    const HandKeyframe previous = keyframes.empty() ? HandKeyframe{} : keyframes.back();
    HandKeyframe h;
    if (!r.has("t")) r.failMissing("t", "the keyframe's time in s");
    h.t = r.number("t", -kInf, kInf);
    if (h.t <= t_prev) {
      r.fail("t", "times in increasing order (after " + std::to_string(t_prev) + " s)",
             describe(r.get("t")));
    }
    t_prev = h.t;
    h.x_m = quantity3(r, "position", previous.x_m);
    h.phi_m = quantity3(r, "euler", previous.phi_m);
    h.pedal = r.has("pedal") ? r.boolean("pedal") : previous.pedal;
    keyframes.push_back(h);
  }
  return keyframes;
}

void parseRegulation(const Source& src, const YAML::Node& node, const std::string& path,
                     ForceRegulatingHandParams& p) {
  const MapReader r(src, node, path,
                    {"target@force", "direction", "from_s", "until_s", "kp_m_per_N", "ki_m_per_Ns",
                     "max_offset@length", "motor_lag_s"});
  if (!r.has("target")) r.failMissing("target_N", "the force the hand pushes to feel");
  p.target_force = r.quantity("target", 0.0, kInf);
  if (r.has("direction")) {
    const auto d = plainNumbers(r, "direction", 3, "a list of 3 numbers [x, y, z]");
    const Vector3d n(d[0], d[1], d[2]);
    if (n.norm() < 1e-9) r.fail("direction", "a non-zero vector", "zero");
    p.push_dir_M0 = n.normalized();
  }
  p.kp = r.numberOr("kp_m_per_N", p.kp, 0.0, kInf);
  p.ki = r.numberOr("ki_m_per_Ns", p.ki, 0.0, kInf);
  p.max_offset = r.quantityOr("max_offset", p.max_offset, 0.0, kInf);
  p.motor_lag = r.numberOr("motor_lag_s", p.motor_lag, 0.0, kInf);
  p.start_time = r.numberOr("from_s", p.start_time, -kInf, kInf);
  p.stop_time = r.numberOr("until_s", p.stop_time, -kInf, kInf);
}

}  // namespace

MasterSpec parseMaster(const Source& src, const YAML::Node& node) {
  MasterSpec spec;
  if (!node.IsDefined() || node.IsNull()) return spec;
  const MapReader r(
      src, node, "master",
      {"orientation_method", "eq18_as_printed", "motion_scale", "sync_tolerance@angle", "channel",
       "feedback", "hand", "regulate_force", "metrics_window_s"});
  spec.enabled = true;
  if (r.has("orientation_method")) {
    const YAML::Node m = r.get("orientation_method");
    const std::string s = m.IsScalar() ? m.Scalar() : "";
    if (s == "incremental") {
      spec.setpoint.method = OrientationMethod::kIncremental;
    } else if (s == "direct") {
      spec.setpoint.method = OrientationMethod::kDirect;
    } else if (s == "mixed") {
      spec.setpoint.method = OrientationMethod::kMixed;
    } else {
      r.fail("orientation_method", "incremental, direct or mixed", describe(m));
    }
  }
  if (r.has("eq18_as_printed")) spec.setpoint.eq18_as_printed = r.boolean("eq18_as_printed");
  if (r.has("motion_scale")) {
    spec.setpoint.motion_scale = r.number("motion_scale", -kInf, kInf);
    if (!(spec.setpoint.motion_scale > 0.0)) {
      r.fail("motion_scale", "a number > 0", describe(r.get("motion_scale")));
    }
  }
  spec.setpoint.sync_tolerance =
      r.quantityOr("sync_tolerance", spec.setpoint.sync_tolerance, 0.0, kInf);
  if (r.has("channel")) parseChannel(src, r.get("channel"), r.keyPath("channel"), spec.channel);
  if (r.has("feedback")) {
    const MapReader f(src, r.get("feedback"), r.keyPath("feedback"), {"scale", "max_force@force"});
    spec.feedback.scale = f.numberOr("scale", spec.feedback.scale, 0.0, kInf);
    spec.feedback.max_force = f.quantityOr("max_force", spec.feedback.max_force, -kInf, kInf);
  }
  spec.keyframes = parseHand(src, r);
  if (r.has("regulate_force")) {
    spec.regulate_force = true;
    parseRegulation(src, r.get("regulate_force"), r.keyPath("regulate_force"), spec.regulation);
    spec.metrics_from = spec.regulation.start_time;
    spec.metrics_until = spec.regulation.stop_time;
  }
  if (r.has("metrics_window_s")) {
    const auto w = plainNumbers(r, "metrics_window_s", 2, "[from, until] in s");
    if (!(w[0] >= 0.0 && w[1] > w[0])) {
      r.fail("metrics_window_s", "[from, until] with 0 <= from < until",
             describe(r.get("metrics_window_s")));
    }
    spec.metrics_from = w[0];
    spec.metrics_until = w[1];
  }
  return spec;
}

}  // namespace remedi::scenarios::detail
