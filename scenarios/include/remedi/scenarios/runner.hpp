// The scenario runner: 1 kHz ticks through the JointsController seam, one log row per tick,
// expectations judged at the end. The loop sees the board only as hal::JointsController
// (so the UDP board can take the simulated one's place) and the plant-side stimuli of the
// scenario (digital inputs; later patient and faults) only through PlantSide.
//
// Outputs in RunOptions::out_dir: scenario.yaml (written first), log.csv (buffered, flushed
// on every exit path), summary.json (at the end).
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "remedi/controller/kinematics.hpp"
#include "remedi/hal/joints_controller.hpp"
#include "remedi/scenarios/expectation.hpp"
#include "remedi/scenarios/log.hpp"
#include "remedi/scenarios/runner_joint_level.hpp"
#include "remedi/scenarios/scenario.hpp"

namespace remedi::scenarios {

/// Plant ground truth for the log (never seen by the PC side).
struct GroundTruth {
  Vector3d fc_S0 = Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());  ///< [N]
  double indent = std::numeric_limits<double>::quiet_NaN();                       ///< [m]
};

/// What a scenario may do to the world besides commanding the board.
class PlantSide {
 public:
  virtual ~PlantSide() = default;
  virtual void setDigitalInput(std::uint32_t bit, bool on) = 0;
  virtual void groundTruth(GroundTruth& out) const = 0;
  /// Physics warnings so far (MuJoCo's instabilities), for the summary.
  virtual int warningCount() const { return 0; }
};

struct RunOptions {
  std::string out_dir;
  bool realtime = false;  ///< pace ticks to the wall clock (sleep_until on a 1 ms grid)
  /// Called every 100 ticks with (sim time [s], duration [s], wall time [s]).
  std::function<void(double, double, double)> progress;
  const std::atomic<bool>* stop = nullptr;  ///< set (e.g. by SIGINT) to end the run early
};

struct RunMetrics {
  Vector7d following_error_rms = Vector7d::Zero();      ///< qd - q over the run [rad]
  Vector7d following_error_max_abs = Vector7d::Zero();  ///< [rad]
  Vector7d tau_max_abs = Vector7d::Zero();              ///< [N m]
  std::int64_t hal_errors = 0;                          ///< read()/write() not ok
  int physics_warnings = 0;                             ///< PlantSide::warningCount()
};

struct RunResult {
  bool passed = false;
  bool interrupted = false;
  double sim_time_s = 0.0, wall_time_s = 0.0, realtime_factor = 0.0;
  double cpu_time_s = 0.0;           ///< CPU time of the loop's thread [s]
  double realtime_factor_cpu = 0.0;  ///< sim time / CPU time: the speed on an idle core
  std::int64_t ticks = 0;
  std::uint64_t log_rows = 0;
  std::vector<ExpectationResult> expectations;
  RunMetrics metrics;
};

/// One run over a board. Construction opens the outputs and preallocates everything;
/// tick() does no allocation and builds no strings.
class ScenarioRun {
 public:
  /// `plant` may be null (a real board): then input events are an error here.
  ScenarioRun(const Scenario& sc, hal::JointsController& board, PlantSide* plant,
              const RunOptions& options);
  /// configure() and activate() the board, start the clock.
  void start();
  /// One 1 ms tick; false once the scenario's last tick (t = duration) is done.
  bool tick();
  /// Flushes the log, judges the expectations, writes summary.json.
  RunResult finish();

  const LogRow& lastRow() const { return row_; }

 private:
  void applyDueEvents();
  void fillRow();
  void accumulateMetrics();

  const Scenario& sc_;
  hal::JointsController& board_;
  PlantSide* plant_;
  RunOptions options_;
  JointLevelDriver driver_;
  ExpectationChecker checker_;
  std::unique_ptr<CsvLogWriter> csv_;
  hal::JointsState state_;
  hal::JointsCommand cmd_;
  KinematicsData kin_;
  GroundTruth truth_;
  LogRow row_;
  std::int64_t k_ = 0;
  std::size_t next_event_ = 0;
  bool interrupted_ = false;
  Vector7d fe_sum_sq_ = Vector7d::Zero();
  RunMetrics metrics_;
  std::chrono::steady_clock::time_point wall_start_;
  double cpu_start_ = 0.0;  // [s]
};

/// Builds the simulated arm (model, MuJoCo plant, SimJointsController) in the scenario's
/// initial condition and runs it to the end.
RunResult runScenario(const Scenario& sc, const RunOptions& options);

/// summary.json's text.
std::string summaryJson(const Scenario& sc, const RunResult& r);

}  // namespace remedi::scenarios
