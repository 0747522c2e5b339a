// summary.json: the run's verdict, its expectations and metrics. Wall time and the
// real-time factor live here, never in log.csv, which must be byte-identical across runs.
#include <nlohmann/json.hpp>

#include "remedi/scenarios/run_result.hpp"

namespace remedi::scenarios {
namespace {

nlohmann::json numberOrNull(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json perJoint(const Vector7d& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int j = 0; j < kNumJoints; ++j) a.push_back(numberOrNull(v[j]));
  return a;
}

nlohmann::json linkJson(const hal::UdpLinkStats& s) {
  nlohmann::json rejected = nlohmann::json::object();
  for (int i = 0; i < hal::wire::kNumRejectReasons; ++i) {
    const auto reason = static_cast<hal::wire::RejectReason>(i);
    rejected[hal::wire::toString(reason)] = s.rejected[reason];
  }
  return {
      {"sent", s.sent},
      {"send_failures", s.send_failures},
      {"received", s.received},
      {"accepted", s.accepted},
      {"rejected", rejected},
      {"lost", s.lost},
      {"state_gaps", s.state_gaps},
      {"late", s.late},
      {"no_new_data", s.no_new_data},
      {"timeouts", s.timeouts},
      {"rtt_s",
       {{"count", s.rtt.count()},
        {"min", s.rtt.minSeconds()},
        {"mean", s.rtt.meanSeconds()},
        {"p50", s.rtt.percentileSeconds(0.5)},
        {"p99", s.rtt.percentileSeconds(0.99)},
        {"max", s.rtt.maxSeconds()}}},
  };
}

nlohmann::json linkStatsJson(const LinkStats& s) {
  return {{"sent", s.sent},   {"lost", s.lost},         {"delivered", s.delivered},
          {"stale", s.stale}, {"overflow", s.overflow}, {"max_in_flight", s.max_in_flight}};
}

nlohmann::json teleopJson(const Scenario& sc, const TeleopMetrics& m) {
  const auto halves = [&m](const double* lo, const double* hi, double scale) {
    return nlohmann::json::array(
        {numberOrNull(m.p2p(lo, hi, 0) * scale), numberOrNull(m.p2p(lo, hi, 1) * scale)});
  };
  const double s0 = m.p2p(m.slave_min_m, m.slave_max_m, 0);
  const double s1 = m.p2p(m.slave_min_m, m.slave_max_m, 1);
  const ChannelParams& c = sc.master.channel;
  return {
      {"orientation_method", toString(sc.master.setpoint.method)},
      {"channel_mode", c.mode == ChannelMode::kWave ? "wave" : "direct"},
      {"latency_forward_s", c.forward.latency},
      {"latency_backward_s", c.backward.latency},
      {"couplings", m.couplings},
      {"refusals", m.refusals},
      {"last_sync_error_deg", m.last_sync_error_deg},
      {"coupled_s", m.coupled_s},
      {"contact_force_max_N", m.contact_force_max_N},
      {"window_s", {m.from, m.until}},
      {"window_force_max_N", m.window_force_max_N},
      {"force_overshoot_N", numberOrNull(sc.master.regulate_force ? m.force_overshoot_N : NAN)},
      {"force_p2p_halves_N", halves(m.force_min_N, m.force_max_N, 1.0)},
      {"slave_oscillation_p2p_halves_mm", halves(m.slave_min_m, m.slave_max_m, 1e3)},
      {"master_oscillation_p2p_halves_mm", halves(m.master_min_m, m.master_max_m, 1e3)},
      {"slave_oscillation_growth", numberOrNull(s0 > 0.0 ? s1 / s0 : NAN)},
      {"feedback_saturated_ticks", m.feedback_saturated_ticks},
      {"forward_link", linkStatsJson(m.forward)},
      {"backward_link", linkStatsJson(m.backward)},
  };
}

nlohmann::json rccsJson(const RunResult& r) {
  nlohmann::json list = nlohmann::json::array();
  for (const RccsRefusal& f : r.rccs_refusals) {
    list.push_back({{"t", f.t}, {"command", toString(f.command)}, {"state", stateName(f.state)}});
  }
  return {{"refused", r.rccs_refused}, {"refused_commands", list}};
}

// Every number, boolean or null of `j` by path: "a.b", "a.b[2]" (arrays indexed from 0).
// Strings are names, not values, and are left out.
void collectPaths(const nlohmann::json& j, const std::string& path, std::vector<std::string>& out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      collectPaths(it.value(), path.empty() ? it.key() : path + "." + it.key(), out);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      collectPaths(j[i], path + "[" + std::to_string(i) + "]", out);
  } else if (!j.is_string()) {
    out.push_back(path);
  }
}

// The value at `path` ("a.b[2].c"), or null when there is none.
const nlohmann::json* lookup(const nlohmann::json& j, const std::string& path) {
  const nlohmann::json* at = &j;
  std::size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos || !at->is_array()) return nullptr;
      const std::string digits = path.substr(i + 1, close - i - 1);
      if (digits.empty() || digits.find_first_not_of("0123456789") != std::string::npos)
        return nullptr;
      const std::size_t n = std::stoul(digits);
      if (n >= at->size()) return nullptr;
      at = &(*at)[n];
      i = close + 1;
      if (i < path.size() && path[i] == '.') ++i;
      continue;
    }
    const std::size_t end = path.find_first_of(".[", i);
    const std::string key = path.substr(i, end == std::string::npos ? end : end - i);
    if (!at->is_object() || !at->contains(key)) return nullptr;
    at = &(*at)[key];
    i = end == std::string::npos ? path.size() : end;
    if (i < path.size() && path[i] == '.') ++i;
  }
  return at;
}

// The wall-clock loop (hal::PeriodicPacer) and, over a UDP board, the link's supervision
// figures (docs/jointscontroller-protocol.md §9).
nlohmann::json realtimeJson(const RunResult& r) {
  const hal::RealtimeFigures& f = r.realtime;
  const hal::RealtimePolicy& p = r.realtime_policy;
  nlohmann::json j = {
      {"period_s", static_cast<double>(f.period_ns) * 1e-9},
      {"ticks", f.periods},
      {"deadline_misses", f.deadline_misses},
      {"deadline_miss_ratio",
       f.periods ? static_cast<double>(f.deadline_misses) / static_cast<double>(f.periods) : 0.0},
      {"skipped_periods", f.skipped_periods},
      {"lateness_s",
       {{"p50", f.lateness.percentileSeconds(0.5)},
        {"p99", f.lateness.percentileSeconds(0.99)},
        {"max", f.lateness.maxSeconds()}}},
      {"longest_period_s", f.longest_period_s},
      {"policy",
       {{"scheduler", p.scheduler()},
        {"priority", p.priority},
        {"memory_locked", p.memory_locked},
        {"cpu", p.cpu},
        {"spin_us", p.spin_us},
        {"notes", p.notes}}},
  };
  j["longest_fresh_state_gap_s"] = nullptr;
  j["max_ticks_without_state"] = nullptr;
  if (r.has_link) {
    j["longest_fresh_state_gap_s"] = r.link.max_fresh_gap_s;
    j["max_ticks_without_state"] = r.link.max_ticks_without_state;
  }
  return j;
}

nlohmann::json summaryObject(const Scenario& sc, const RunResult& r) {
  nlohmann::json expectations = nlohmann::json::array();
  for (const ExpectationResult& e : r.expectations) {
    nlohmann::json j = {{"name", e.name}, {"passed", e.passed}, {"value", numberOrNull(e.value)}};
    if (!e.text) {
      j["limit"] = numberOrNull(e.limit);
    } else {
      j["limit"] = e.text_limit;
    }
    j["unit"] = e.unit;
    if (!e.detail.empty()) j["detail"] = e.detail;
    expectations.push_back(j);
  }
  const RunMetrics& m = r.metrics;
  const double rms_all = std::sqrt(m.following_error_rms.squaredNorm() / kNumJoints);
  nlohmann::json metrics = {
      {"following_error_rms_rad", perJoint(m.following_error_rms)},
      {"following_error_rms_all_joints_rad", numberOrNull(rms_all)},
      {"following_error_max_abs_rad", perJoint(m.following_error_max_abs)},
      {"tau_max_abs_Nm", perJoint(m.tau_max_abs)},
      {"ticks", r.ticks},
      {"log_rows", r.log_rows},
      {"decimate", sc.decimate},
      {"hal_errors", m.hal_errors},
      {"first_hal_error_s", numberOrNull(m.hal_errors ? m.first_hal_error_s : NAN)},
      {"physics_warnings", m.physics_warnings},
  };
  nlohmann::json out = {
      {"scenario", sc.name},
      {"source", sc.source},
      {"seed", sc.seed},
      {"passed", r.passed},
      {"interrupted", r.interrupted},
      {"sim_time_s", r.sim_time_s},
      {"wall_time_s", r.wall_time_s},
      {"realtime_factor", r.realtime_factor},
      {"cpu_time_s", r.cpu_time_s},
      {"realtime_factor_cpu", r.realtime_factor_cpu},
      {"expectations", expectations},
      {"metrics", metrics},
  };
  out["pc_side"] = toString(sc.pc_side);
  out["finished"] = true;
  out["divergence"] = nullptr;
  if (r.divergence.kind != Divergence::kNone) {
    out["divergence"] = {{"kind", toString(r.divergence.kind)},
                         {"t_s", r.divergence.t_s},
                         {"message", r.divergence.message}};
  }
  out["output_errors"] = r.output_errors;
  if (r.has_video) {
    out["video"] = {{"path", r.video.path},
                    {"frames", r.video.frames},
                    {"complete", r.video.complete},
                    {"error", r.video.error}};
  }
  if (r.has_link) out["link"] = linkJson(r.link);
  if (r.has_link || r.lockstep_broken) {
    out["hal_lockstep_broken"] = r.lockstep_broken;
    if (r.lockstep_broken) out["hal_lockstep_error"] = r.lockstep_error;
  }
  if (r.has_teleop) out["teleop"] = teleopJson(sc, r.teleop);
  if (r.has_mirror) {
    out["mirror"] = {{"sent", r.mirror.sent},
                     {"send_errors", r.mirror.send_errors},
                     {"ticks", r.mirror.ticks},
                     {"last_errno", r.mirror.last_errno}};
  }
  if (r.has_master_link) out["master_link"] = nlohmann::json::parse(masterLinkJson(r.master_link));
  if (r.has_rccs) out["rccs"] = rccsJson(r);
  if (r.has_realtime) out["realtime"] = realtimeJson(r);
  return out;
}

}  // namespace

const char* toString(Divergence d) {
  switch (d) {
    case Divergence::kNone:
      return "";
    case Divergence::kPhysicsWarning:
      return "physics_warning";
    case Divergence::kNonFiniteState:
      return "non_finite_state";
    case Divergence::kPlantReset:
      return "plant_reset";
  }
  return "";
}

std::string masterLinkJson(const MasterLinkFigures& f) {
  const hal::mlink::Stats& s = f.stats;
  const nlohmann::json j = {
      {"received", s.received},
      {"accepted", s.accepted},
      {"rejected",
       {{"auth", s.rejected.auth},
        {"replay", s.rejected.replay},
        {"malformed", s.rejected.malformed},
        {"foreign", s.rejected.foreign}}},
      {"ignored", s.ignored},
      {"lost", f.lost},
      {"late", s.late},
      {"sent", s.sent},
      {"send_failures", s.send_failures},
      {"sessions", s.sessions},
      {"notices", s.notices},
      {"rtt_ms",
       {{"count", s.rtt.count()},
        {"p50", 1e3 * s.rtt.percentileSeconds(0.5)},
        {"p99", 1e3 * s.rtt.percentileSeconds(0.99)},
        {"max", 1e3 * s.rtt.maxSeconds()}}},
      {"watchdog_trips", f.watchdog_trips},
  };
  return j.dump();
}

std::string summaryJson(const Scenario& sc, const RunResult& r) {
  return summaryObject(sc, r).dump(2) + "\n";
}

std::vector<std::string> summaryValuePaths(const Scenario& sc) {
  RunResult r;  // every block this scenario's summary can have; --hal's link included
  r.has_link = true;
  r.has_teleop = sc.master.enabled;
  r.has_rccs = sc.pc_side == PcSide::kArmManager;
  nlohmann::json j = summaryObject(sc, r);
  j.erase("expectations");  // the verdicts are not values to judge
  std::vector<std::string> out;
  collectPaths(j, "", out);
  return out;
}

void judgeSummaryExpectations(const Scenario& sc, RunResult& r) {
  const nlohmann::json j = summaryObject(sc, r);
  for (std::size_t i = 0; i < sc.expectations.size() && i < r.expectations.size(); ++i) {
    const ExpectationSpec& s = sc.expectations[i];
    if (s.summary.empty()) continue;
    ExpectationResult& e = r.expectations[i];
    const nlohmann::json* v = lookup(j, s.summary);
    e.value = !v                ? NAN
              : v->is_boolean() ? (v->get<bool>() ? 1.0 : 0.0)
              : v->is_number()  ? v->get<double>()
                                : NAN;
    e.limit = s.limit;
    e.unit = "";
    switch (s.summary_bound) {
      case SummaryBound::kMax:
        e.passed = e.value <= s.limit;
        break;
      case SummaryBound::kMin:
        e.passed = e.value >= s.limit;
        break;
      case SummaryBound::kEquals:
        e.passed = std::abs(e.value - s.limit) <= s.tolerance;
        break;
    }
    e.detail = "summary.json " + s.summary +
               (!v             ? ": not in this run's summary"
                : v->is_null() ? ": null"
                               : "");
  }
}

std::string unfinishedSummaryJson(const Scenario& sc) {
  const nlohmann::json out = {
      {"scenario", sc.name},
      {"source", sc.source},
      {"seed", sc.seed},
      {"passed", false},
      {"finished", false},
      {"note",
       "the run has not finished: it is still running, or it was killed before it could write "
       "its summary"},
  };
  return out.dump(2) + "\n";
}

}  // namespace remedi::scenarios
