#include "remedi/scenarios/teleop.hpp"

#include <numbers>
#include <set>

#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::scenarios {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

void onlyKeys(const std::string& source, const YAML::Node& map, const std::string& prefix,
              const std::set<std::string>& known) {
  if (!map.IsMap()) fail(source, map, prefix, "a mapping", describe(map));
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>();
    if (!known.count(key)) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      fail(source, kv.first, prefix + "." + key, "one of: " + list, "unknown key");
    }
  }
}

bool readBool(const std::string& source, const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) fail(source, node, key, "true or false", describe(node));
  const std::string& s = node.Scalar();
  if (s == "true") return true;
  if (s == "false") return false;
  fail(source, node, key, "true or false", describe(node));
}

double nonNegative(const std::string& source, const YAML::Node& node, const std::string& key) {
  const double v = readNumber(source, node, key);
  if (v < 0.0) fail(source, node, key, "a number >= 0", describe(node));
  return v;
}

LinkProfile readLink(const std::string& source, const YAML::Node& node, const std::string& key,
                     const LinkProfile& defaults) {
  LinkProfile p = defaults;
  if (node["latency_ms"])
    p.latency = nonNegative(source, node["latency_ms"], key + ".latency_ms") / 1e3;
  if (node["jitter_ms"])
    p.jitter = nonNegative(source, node["jitter_ms"], key + ".jitter_ms") / 1e3;
  if (node["loss"]) {
    p.loss = readNumber(source, node["loss"], key + ".loss");
    if (p.loss < 0.0 || p.loss >= 1.0) {
      fail(source, node["loss"], key + ".loss", "a probability in [0, 1)", describe(node["loss"]));
    }
  }
  return p;
}

Vector3d read3(const std::string& source, const YAML::Node& node, const std::string& key,
               double scale) {
  const auto v = readNumbers(source, node, key, 3);
  return Vector3d(v[0], v[1], v[2]) * scale;
}

}  // namespace

const char* methodName(OrientationMethod m) {
  return toString(m);
}

MasterSpec parseMasterSpec(const YAML::Node& node, const std::string& source) {
  MasterSpec spec;
  if (!node.IsDefined() || node.IsNull()) return spec;
  const std::string k = "master";
  onlyKeys(source, node, k,
           {"orientation_method", "eq18_as_printed", "motion_scale", "sync_tolerance_deg",
            "channel", "feedback", "hand", "regulate_force", "metrics_window_s"});
  spec.enabled = true;
  if (node["orientation_method"]) {
    const YAML::Node m = node["orientation_method"];
    const std::string s = m.IsScalar() ? m.Scalar() : "";
    if (s == "incremental")
      spec.setpoint.method = OrientationMethod::kIncremental;
    else if (s == "direct")
      spec.setpoint.method = OrientationMethod::kDirect;
    else if (s == "mixed")
      spec.setpoint.method = OrientationMethod::kMixed;
    else
      fail(source, m, k + ".orientation_method", "incremental, direct or mixed", describe(m));
  }
  if (node["eq18_as_printed"]) {
    spec.setpoint.eq18_as_printed =
        readBool(source, node["eq18_as_printed"], k + ".eq18_as_printed");
  }
  if (node["motion_scale"]) {
    spec.setpoint.motion_scale = readNumber(source, node["motion_scale"], k + ".motion_scale");
    if (!(spec.setpoint.motion_scale > 0.0)) {
      fail(source, node["motion_scale"], k + ".motion_scale", "a number > 0",
           describe(node["motion_scale"]));
    }
  }
  if (node["sync_tolerance_deg"]) {
    spec.setpoint.sync_tolerance =
        nonNegative(source, node["sync_tolerance_deg"], k + ".sync_tolerance_deg") * kDeg;
  }
  if (const YAML::Node c = node["channel"]) {
    onlyKeys(source, c, k + ".channel",
             {"mode", "latency_ms", "jitter_ms", "loss", "backward", "wave_impedance_Ns_m",
              "drift_gain_per_s"});
    if (c["mode"]) {
      const std::string s = c["mode"].IsScalar() ? c["mode"].Scalar() : "";
      if (s == "direct")
        spec.channel.mode = ChannelMode::kDirect;
      else if (s == "wave")
        spec.channel.mode = ChannelMode::kWave;
      else
        fail(source, c["mode"], k + ".channel.mode", "direct or wave", describe(c["mode"]));
    }
    spec.channel.forward = readLink(source, c, k + ".channel", spec.channel.forward);
    spec.channel.backward = spec.channel.forward;
    if (const YAML::Node b = c["backward"]) {
      onlyKeys(source, b, k + ".channel.backward", {"latency_ms", "jitter_ms", "loss"});
      spec.channel.backward = readLink(source, b, k + ".channel.backward", spec.channel.backward);
    }
    if (c["wave_impedance_Ns_m"]) {
      spec.channel.wave_impedance =
          readNumber(source, c["wave_impedance_Ns_m"], k + ".channel.wave_impedance_Ns_m");
    }
    if (c["drift_gain_per_s"]) {
      spec.channel.drift_gain =
          nonNegative(source, c["drift_gain_per_s"], k + ".channel.drift_gain_per_s");
    }
  }
  if (const YAML::Node f = node["feedback"]) {
    onlyKeys(source, f, k + ".feedback", {"scale", "max_force_N"});
    if (f["scale"]) spec.feedback.scale = nonNegative(source, f["scale"], k + ".feedback.scale");
    if (f["max_force_N"]) {
      spec.feedback.max_force = readNumber(source, f["max_force_N"], k + ".feedback.max_force_N");
    }
  }
  const YAML::Node hand = node["hand"];
  if (!hand.IsDefined() || !hand.IsSequence() || hand.size() == 0) {
    fail(source, hand.IsDefined() ? hand : node, k + ".hand",
         "a list of keyframes {t, position_mm, euler_deg, pedal}", describe(hand));
  }
  double t_prev = -1.0;
  for (std::size_t i = 0; i < hand.size(); ++i) {
    const YAML::Node kf = hand[i];
    const std::string key = k + ".hand[" + std::to_string(i) + "]";
    onlyKeys(source, kf, key, {"t", "position_mm", "euler_deg", "pedal"});
    HandKeyframe h;
    h.t = readNumber(source, kf["t"], key + ".t");
    if (h.t <= t_prev) {
      fail(source, kf["t"], key + ".t",
           "times in increasing order (after " + std::to_string(t_prev) + " s)", describe(kf["t"]));
    }
    t_prev = h.t;
    h.x_m = kf["position_mm"]
                ? read3(source, kf["position_mm"], key + ".position_mm", 1e-3)
                : (spec.keyframes.empty() ? Vector3d::Zero() : spec.keyframes.back().x_m);
    h.phi_m = kf["euler_deg"]
                  ? read3(source, kf["euler_deg"], key + ".euler_deg", kDeg)
                  : (spec.keyframes.empty() ? Vector3d::Zero() : spec.keyframes.back().phi_m);
    h.pedal = kf["pedal"] ? readBool(source, kf["pedal"], key + ".pedal")
                          : (!spec.keyframes.empty() && spec.keyframes.back().pedal);
    spec.keyframes.push_back(h);
  }
  if (const YAML::Node r = node["regulate_force"]) {
    onlyKeys(source, r, k + ".regulate_force",
             {"target_N", "direction", "from_s", "until_s", "kp_m_per_N", "ki_m_per_Ns",
              "max_offset_mm", "motor_lag_s"});
    spec.regulate_force = true;
    spec.regulation.target_force =
        nonNegative(source, r["target_N"], k + ".regulate_force.target_N");
    if (r["direction"]) {
      spec.regulation.push_dir_M0 =
          read3(source, r["direction"], k + ".regulate_force.direction", 1.0);
      if (spec.regulation.push_dir_M0.norm() < 1e-9) {
        fail(source, r["direction"], k + ".regulate_force.direction", "a non-zero vector", "zero");
      }
      spec.regulation.push_dir_M0.normalize();
    }
    if (r["kp_m_per_N"])
      spec.regulation.kp = nonNegative(source, r["kp_m_per_N"], k + ".regulate_force.kp_m_per_N");
    if (r["ki_m_per_Ns"]) {
      spec.regulation.ki = nonNegative(source, r["ki_m_per_Ns"], k + ".regulate_force.ki_m_per_Ns");
    }
    if (r["max_offset_mm"]) {
      spec.regulation.max_offset =
          nonNegative(source, r["max_offset_mm"], k + ".regulate_force.max_offset_mm") / 1e3;
    }
    if (r["motor_lag_s"]) {
      spec.regulation.motor_lag =
          nonNegative(source, r["motor_lag_s"], k + ".regulate_force.motor_lag_s");
    }
    if (r["from_s"])
      spec.regulation.start_time = readNumber(source, r["from_s"], k + ".regulate_force.from_s");
    if (r["until_s"])
      spec.regulation.stop_time = readNumber(source, r["until_s"], k + ".regulate_force.until_s");
  }
  if (spec.regulate_force) {
    spec.metrics_from = spec.regulation.start_time;
    spec.metrics_until = spec.regulation.stop_time;
  }
  if (const YAML::Node w = node["metrics_window_s"]) {
    const auto v = readNumbers(source, w, k + ".metrics_window_s", 2);
    if (!(v[0] >= 0.0 && v[1] > v[0])) {
      fail(source, w, k + ".metrics_window_s", "[from, until] with 0 <= from < until", describe(w));
    }
    spec.metrics_from = v[0];
    spec.metrics_until = v[1];
  }
  return spec;
}

void emitMasterSpec(YAML::Emitter& out, const MasterSpec& spec) {
  if (!spec.enabled) return;
  out << YAML::Key << "master" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "orientation_method" << YAML::Value << methodName(spec.setpoint.method);
  out << YAML::Key << "eq18_as_printed" << YAML::Value << spec.setpoint.eq18_as_printed;
  out << YAML::Key << "motion_scale" << YAML::Value << spec.setpoint.motion_scale;
  out << YAML::Key << "sync_tolerance_deg" << YAML::Value << spec.setpoint.sync_tolerance / kDeg;
  out << YAML::Key << "channel" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "mode" << YAML::Value
      << (spec.channel.mode == ChannelMode::kWave ? "wave" : "direct");
  out << YAML::Key << "latency_ms" << YAML::Value << spec.channel.forward.latency * 1e3;
  out << YAML::Key << "jitter_ms" << YAML::Value << spec.channel.forward.jitter * 1e3;
  out << YAML::Key << "loss" << YAML::Value << spec.channel.forward.loss;
  out << YAML::Key << "backward" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "latency_ms" << YAML::Value << spec.channel.backward.latency * 1e3;
  out << YAML::Key << "jitter_ms" << YAML::Value << spec.channel.backward.jitter * 1e3;
  out << YAML::Key << "loss" << YAML::Value << spec.channel.backward.loss << YAML::EndMap;
  out << YAML::Key << "wave_impedance_Ns_m" << YAML::Value << spec.channel.wave_impedance;
  out << YAML::Key << "drift_gain_per_s" << YAML::Value << spec.channel.drift_gain;
  out << YAML::EndMap;
  out << YAML::Key << "feedback" << YAML::Value << YAML::Flow << YAML::BeginMap;
  out << YAML::Key << "scale" << YAML::Value << spec.feedback.scale;
  out << YAML::Key << "max_force_N" << YAML::Value << spec.feedback.max_force << YAML::EndMap;
  out << YAML::Key << "hand" << YAML::Value << YAML::BeginSeq;
  for (const HandKeyframe& h : spec.keyframes) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "t" << YAML::Value << h.t;
    out << YAML::Key << "position_mm" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << h.x_m.x() * 1e3 << h.x_m.y() * 1e3 << h.x_m.z() * 1e3 << YAML::EndSeq;
    out << YAML::Key << "euler_deg" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << h.phi_m.x() / kDeg << h.phi_m.y() / kDeg << h.phi_m.z() / kDeg << YAML::EndSeq;
    out << YAML::Key << "pedal" << YAML::Value << h.pedal;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  if (spec.regulate_force) {
    out << YAML::Key << "regulate_force" << YAML::Value << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "target_N" << YAML::Value << spec.regulation.target_force;
    out << YAML::Key << "direction" << YAML::Value << YAML::Flow << YAML::BeginSeq
        << spec.regulation.push_dir_M0.x() << spec.regulation.push_dir_M0.y()
        << spec.regulation.push_dir_M0.z() << YAML::EndSeq;
    out << YAML::Key << "kp_m_per_N" << YAML::Value << spec.regulation.kp;
    out << YAML::Key << "ki_m_per_Ns" << YAML::Value << spec.regulation.ki;
    out << YAML::Key << "max_offset_mm" << YAML::Value << spec.regulation.max_offset * 1e3;
    out << YAML::Key << "motor_lag_s" << YAML::Value << spec.regulation.motor_lag;
    out << YAML::Key << "from_s" << YAML::Value << spec.regulation.start_time;
    out << YAML::Key << "until_s" << YAML::Value << spec.regulation.stop_time;
    out << YAML::EndMap;
  }
  out << YAML::Key << "metrics_window_s" << YAML::Value << YAML::Flow << YAML::BeginSeq
      << spec.metrics_from << spec.metrics_until << YAML::EndSeq;
  out << YAML::EndMap;
}

void TeleopMetrics::accumulate(double t, const MasterSpec& spec, const TeleopDriver& teleop,
                               const Vector3d& tip_S0, const Vector3d& fc_S0) {
  const TeleopTick& tk = teleop.tick();
  if (tk.coupled) coupled_s += 0.001;
  const double f = fc_S0.allFinite() ? fc_S0.norm() : 0.0;
  contact_force_max_N = std::max(contact_force_max_N, f);
  if (t < from || t > until) return;
  const Vector3d n = spec.regulate_force ? spec.regulation.push_dir_M0 : Vector3d(0, 0, -1);
  const int h = t < 0.5 * (from + until) ? 0 : 1;
  window_force_max_N = std::max(window_force_max_N, f);
  force_min_N[h] = std::min(force_min_N[h], f);
  force_max_N[h] = std::max(force_max_N[h], f);
  const double s = tip_S0.dot(n), m = tk.x_m.dot(n);
  slave_min_m[h] = std::min(slave_min_m[h], s);
  slave_max_m[h] = std::max(slave_max_m[h], s);
  master_min_m[h] = std::min(master_min_m[h], m);
  master_max_m[h] = std::max(master_max_m[h], m);
}

void TeleopMetrics::finish(const TeleopDriver& teleop) {
  const SetpointStatus& st = teleop.setpoint().status();
  couplings = st.couplings;
  refusals = st.refusals;
  last_sync_error_deg = st.sync_error * 180.0 / std::numbers::pi;
  const MasterSpec& spec = teleop.spec();
  force_overshoot_N = spec.regulate_force ? window_force_max_N - spec.regulation.target_force : 0.0;
  feedback_saturated_ticks = teleop.feedback().saturatedTicks();
  forward = teleop.channel().forwardStats();
  backward = teleop.channel().backwardStats();
}

TeleopDriver::TeleopDriver(const MasterSpec& spec, const Matrix3d& R_s_zero)
    : spec_(spec),
      channel_(spec.channel),
      setpoint_(R_s_zero, spec.setpoint),
      feedback_(spec.feedback) {
  hand_ = std::make_unique<ScriptedHand>(spec.keyframes, HandInterpolation::kQuintic);
  if (spec.regulate_force) {
    regulated_ = std::make_unique<ForceRegulatingHand>(*hand_, spec.regulation);
  }
}

const TeleopTick& TeleopDriver::step(double t, const Isometry3d& X_S0_P, const Vector3d& f_s_S0,
                                     bool remote_examination, ArmController& arm) {
  // docs/teleoperation.md, "One tick, in order".
  channel_.setLinkDown(t < outage_until_);
  const MasterSample& m =
      regulated_ ? regulated_->step(t, feedback_.force()) : hand_->step(t, feedback_.force());
  const MasterEnd& me = channel_.masterStep(t, m);
  feedback_.update(me.f_s, me.coupled);
  const SlaveEnd& se = channel_.slaveStep(t, f_s_S0, setpoint_.coupled());
  if (remote_examination && !was_remote_) {
    setpoint_.reset(X_S0_P.translation(), X_S0_P.linear());  // a new examination: uncoupled
  }
  was_remote_ = remote_examination;
  if (remote_examination) {
    setpoint_.update(se.master, X_S0_P.translation(), X_S0_P.linear());
    arm.setReference(setpoint_.x_d(), setpoint_.R_d());
  }
  arm.setMasterStatus(remote_examination && setpoint_.coupled(), se.fresh);
  tick_.pedal = m.pedal;
  tick_.coupled = remote_examination && setpoint_.coupled();
  tick_.f_feedback_M0 = feedback_.force();
  tick_.x_m = m.x_m;
  tick_.master_fresh = se.fresh;
  return tick_;
}

}  // namespace remedi::scenarios
