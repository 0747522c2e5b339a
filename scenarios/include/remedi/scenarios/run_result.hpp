// What a run gives back (RunResult) and summary.json, its text: the verdict, the
// expectations' results, the metrics and the blocks of the run's kind (teleoperation, RCCS,
// the UDP link, the video). Plain data, no MuJoCo. summary.json is part of the scenario
// format because the reader checks a `summary:` expectation's path against it
// (summaryValuePaths()).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "remedi/controller/decision_maker.hpp"
#include "remedi/hal/master_link.hpp"
#include "remedi/hal/mirror.hpp"
#include "remedi/hal/realtime.hpp"
#include "remedi/hal/udp_link_stats.hpp"
#include "remedi/scenarios/expectation_spec.hpp"
#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/teleop_metrics.hpp"
#include "remedi/scenarios/video_result.hpp"

namespace remedi::scenarios {

/// How the simulation diverged (PlantSide::checkDivergence), kNone while it has not.
enum class Divergence { kNone, kPhysicsWarning, kNonFiniteState, kPlantReset };
/// "physics_warning", "non_finite_state", "plant_reset" ("" for kNone).
const char* toString(Divergence d);

struct RunMetrics {
  Vector7d following_error_rms = Vector7d::Zero();      ///< qd - q over the run [rad]
  Vector7d following_error_max_abs = Vector7d::Zero();  ///< [rad]
  Vector7d tau_max_abs = Vector7d::Zero();              ///< [N m]
  std::int64_t hal_errors = 0;                          ///< read()/write() not ok
  double first_hal_error_s = -1.0;                      ///< t of the first, -1 if none
  int physics_warnings = 0;                             ///< PlantSide::warningCount()
};

/// An RCCS command the decision maker refused (docs/decision-maker.md row 28).
struct RccsRefusal {
  double t = 0.0;  ///< [s]
  RccsCommand command = RccsCommand::kNone;
  ArmState state = ArmState::kStartup;  ///< the state it was refused in
};

/// The first sign that the simulation diverged (PlantSide::checkDivergence).
struct DivergenceResult {
  Divergence kind = Divergence::kNone;
  double t_s = 0.0;  ///< the tick's time [s]
  std::string message;
};

/// A networked master's link (issue 17, docs/master-link-protocol.md §7): summary.json
/// "master_link" of `remedi run --master-listen` and of `remedi master`.
struct MasterLinkFigures {
  hal::mlink::Stats stats;
  std::uint64_t lost = 0;            ///< LinkEnd::lostSoFar() at the end
  std::uint64_t watchdog_trips = 0;  ///< arm: master_silent faults; station: feedback timeouts
};
/// The "master_link" block's JSON text.
std::string masterLinkJson(const MasterLinkFigures& f);

struct RunResult {
  bool passed = false;
  bool interrupted = false;
  /// The simulation diverged (kind != kNone): the run fails whatever the expectations say.
  DivergenceResult divergence;
  /// Outputs that could not be written whole, one message each naming the file and what
  /// was lost (log rows, the summary, the video). Not empty: `remedi run` exits 3.
  std::vector<std::string> output_errors;
  bool has_video = false;
  VideoResult video;  ///< with has_video
  double sim_time_s = 0.0, wall_time_s = 0.0, realtime_factor = 0.0;
  double cpu_time_s = 0.0;           ///< CPU time of the loop's thread [s]
  double realtime_factor_cpu = 0.0;  ///< sim time / CPU time: the speed on an idle core
  std::int64_t ticks = 0;
  std::uint64_t log_rows = 0;
  std::vector<ExpectationResult> expectations;
  RunMetrics metrics;
  /// RunOptions::lockstep and a tick with a JointsController error: not passed.
  bool lockstep_broken = false;
  std::string lockstep_error;  ///< RunOptions::hal_error_text() when broken
  bool has_link = false;
  hal::UdpLinkStats link;         ///< with has_link: RunOptions::link_stats at the end
  bool has_realtime = false;      ///< RunOptions::pacer: summary.json "realtime"
  hal::RealtimeFigures realtime;  ///< with has_realtime
  hal::RealtimePolicy realtime_policy;
  bool has_mirror = false;      ///< RunOptions::mirror: summary.json "mirror" (issue 18)
  hal::MirrorStats mirror;
  bool has_master_link = false;  ///< RunOptions::master_link: summary.json "master_link"
  MasterLinkFigures master_link;
  bool has_teleop = false;
  TeleopMetrics teleop;   ///< with has_teleop (a master: section): summary.json "teleop"
  bool has_rccs = false;  ///< the arm manager ran: summary.json "rccs"
  std::uint32_t rccs_refused = 0;
  std::vector<RccsRefusal> rccs_refusals;  ///< every refusal, in time order
};

/// summary.json's text.
std::string summaryJson(const Scenario& sc, const RunResult& r);
/// The paths ("rccs.refused", "teleop.forward_link.lost", "metrics.tau_max_abs_Nm[2]") of
/// every number, boolean or null summary.json can hold for this scenario (the `link` block
/// of --hal included): what a `summary:` expectation may name.
std::vector<std::string> summaryValuePaths(const Scenario& sc);
/// Judges the scenario's `summary:` expectations on the summary of `r` (their placeholders
/// in r.expectations are replaced). A path missing from this run's summary (link without
/// --hal), or a null there, fails.
void judgeSummaryExpectations(const Scenario& sc, RunResult& r);
/// summary.json's placeholder while the run has not finished: "passed": false,
/// "finished": false (what a killed run leaves).
std::string unfinishedSummaryJson(const Scenario& sc);

}  // namespace remedi::scenarios
