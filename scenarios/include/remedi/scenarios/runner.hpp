// The scenario runner: 1 kHz ticks through the JointsController seam, one log row per tick,
// expectations judged at the end. One loop function, runLoop(), owns the board's lifecycle
// (configure, activate, the ticks, deactivate, also when something throws); every path
// runs through it (runScenario, `remedi run` with or without --hal, video and snapshot).
// The loop sees the board only as hal::JointsController
// (so the UDP board can take the simulated one's place) and the plant-side stimuli of the
// scenario (digital inputs, the assistant's push and tool, injected faults) only through
// PlantSide. The PC side is the ArmController (pc_side: arm_manager, runner_arm.hpp) or the
// joint-level bench driver (pc_side: joint_level, runner_joint_level.hpp).
//
// Outputs in RunOptions::out_dir, which is locked for the run (DIR/.remedi.lock; a second
// run into it is refused) and cleared of a previous run's outputs first: scenario.yaml
// (written first), summary.json (a "finished": false placeholder at the start, replaced at
// the end through a temporary file and a rename), log.csv (buffered whole rows, flushed on
// every exit path, never a torn last row). What could not be written is listed in
// RunResult::output_errors instead of thrown.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "remedi/controller/kinematics.hpp"
#include "remedi/hal/joints_controller.hpp"
#include "remedi/hal/master_link.hpp"
#include "remedi/hal/mirror.hpp"
#include "remedi/hal/realtime.hpp"
#include "remedi/hal/udp_link_stats.hpp"
#include "remedi/scenarios/expectation.hpp"
#include "remedi/scenarios/log.hpp"
#include "remedi/scenarios/output_files.hpp"
#include "remedi/scenarios/run_result.hpp"
#include "remedi/scenarios/runner_arm.hpp"
#include "remedi/scenarios/runner_joint_level.hpp"
#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/video_recorder.hpp"

#include <optional>

namespace remedi::scenarios {

/// Plant ground truth for the log (never seen by the PC side).
struct GroundTruth {
  Vector3d fc_S0 = Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());  ///< [N]
  double indent = std::numeric_limits<double>::quiet_NaN();                       ///< [m]
  /// The board's own drives/brakes flags (0 or 1) at this tick's read, also while
  /// board_silent hides its state from the PC side; nan when unknown (then the log takes
  /// them from the state the PC read).
  double drives = std::numeric_limits<double>::quiet_NaN();
  double brakes = std::numeric_limits<double>::quiet_NaN();
  /// The same per joint: the board's own kEnabled and kBrakeEngaged flags of each joint,
  /// with `known` false when the log takes them from the state the PC read.
  bool joints_known = false;
  std::array<std::uint16_t, kNumJoints> joint_flags{};
  /// The ultrasound image's columns (imaging_columns.hpp), nan without imaging.
  std::array<double, kNumUsColumns> us = [] {
    std::array<double, kNumUsColumns> a{};
    a.fill(std::numeric_limits<double>::quiet_NaN());
    return a;
  }();
};

/// What a scenario may do to the world besides commanding the board. The defaults of the
/// optional stimuli do nothing (a test double need not implement them).
class PlantSide {
 public:
  virtual ~PlantSide() = default;
  virtual void setDigitalInput(std::uint32_t bit, bool on) = 0;
  /// The assistant's hand on the probe: a force at the tip [N], S0; zero to let go.
  virtual void setPush(const Vector3d& /*f_S0*/) {}
  /// The assistant mounts another probe: mass [kg], centre of mass in the F/T frame [m].
  virtual void setTool(double /*mass*/, const Vector3d& /*com_ft*/) {}
  /// A hardware fault from now on (drives, encoders, F/T, the board's link).
  virtual void injectFault(const FaultEvent& /*fault*/) {}
  /// A hidden change of the world from now on (issue 18's `world` event).
  virtual void applyWorld(const WorldEvent& /*event*/) {}
  virtual void groundTruth(GroundTruth& out) const = 0;
  /// Physics warnings so far (MuJoCo's instabilities), for the summary.
  virtual int warningCount() const { return 0; }
  /// Whether the simulation has diverged since the run began: a physics warning, a
  /// non-finite state, or a reset of the plant behind the run's back. Called after every
  /// tick; allocation-free. On anything but kNone, `message` gets a NUL-terminated text
  /// (MuJoCo's warning, the offending value).
  using Divergence = scenarios::Divergence;  // run_result.hpp
  virtual Divergence checkDivergence(char* /*message*/, std::size_t /*size*/) {
    return Divergence::kNone;
  }
};

struct RunOptions {
  std::string out_dir;
  bool realtime = false;  ///< pace ticks to the wall clock (sleep_until on a 1 ms grid)
  /// With realtime: paces the ticks instead (clock_nanosleep + spin, overruns counted and
  /// skipped); its figures go into summary.json "realtime". Owned by the caller.
  hal::PeriodicPacer* pacer = nullptr;
  /// Called every 100 ticks with (sim time [s], duration [s], wall time [s]).
  std::function<void(double, double, double)> progress;
  const std::atomic<bool>* stop = nullptr;  ///< set (e.g. by SIGINT) to end the run early
  /// A UDP board's link statistics, copied into the result and summary.json ("link") at
  /// the end; null for the simulated board.
  const hal::UdpLinkStats* link_stats = nullptr;
  /// The doctor's station over the network (`remedi run --master-listen`, issue 17): the
  /// PC side takes its master messages from this link instead of the simulated doctor, and
  /// summary.json gets "master_link". Owned by the caller; needs a `master:` section.
  hal::mlink::MasterLinkArm* master_link = nullptr;
  /// The board runs in lockstep with this loop (`remedi emulate --lockstep`), so the log
  /// must equal the in-process run's: a tick whose read() or write() is not ok breaks that,
  /// and the run fails (RunResult::lockstep_broken, summary.json "hal_lockstep_broken").
  bool lockstep = false;
  /// Without a plant (a board behind --hal): the plant-side events (input, push, tool,
  /// fault, world) are the board's, which runs the same scenario (`remedi emulate
  /// --scenario S.yaml`, `remedi run --hal-plant-events board`): the run leaves them to it
  /// and keeps their PC parts (a tool's `declare`, haptic_jump). Otherwise they are an
  /// InputError there.
  bool plant_events_on_board = false;
  /// With `lockstep`: why the board failed (e.g. UdpJointsController::lastError()), asked
  /// once at the end for summary.json "hal_lockstep_error".
  std::function<std::string()> hal_error_text;
  /// Record an MP4 of the run (simulated plant only): the path, camera, size, fps. The
  /// overlay's orientation method comes from the scenario.
  std::optional<VideoRecordOptions> video;
  /// Stop at simulated time `at` and write a PNG of that instant (`remedi snapshot`).
  struct Snapshot {
    double at = 0.0;  ///< [s]
    std::string path;
    std::string camera = "overview";
    int width = 1280, height = 720;  ///< [px]
    std::string ultrasound_path;     ///< also (or only, with `path` empty) the ultrasound image
  };
  std::optional<Snapshot> snapshot;
  /// Where log.csv's rows are formatted (log.hpp): by default on a writer thread when the
  /// process may use a second CPU. The file's bytes are the same either way.
  LogThread log_thread = LogThread::kAuto;
  /// The mirror to a shadow (`--mirror`, issue 18; hal/mirror.hpp): runScenario() wraps the
  /// board in it (setInner), so every tick's command and state also go to the shadow; its
  /// counters go into summary.json "mirror". Owned by the caller; opened before the run.
  hal::MirrorJointsController* mirror = nullptr;
};

/// The board could not be brought up: configure() or activate() failed (nothing written).
class BoardError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One run over a board. Construction checks the scenario against the board and
/// preallocates everything; start() opens the outputs; tick() does no allocation and builds
/// no strings. The board's lifecycle is runLoop()'s: a caller that ticks a run by hand
/// (tests) configures and activates the board itself first.
class ScenarioRun {
 public:
  /// `plant` may be null (a real board): then plant-side events (input, push, tool, fault)
  /// are an InputError here, before anything is written.
  ScenarioRun(const Scenario& sc, hal::JointsController& board, PlantSide* plant,
              const RunOptions& options);
  /// Locks out_dir (InputError when another run holds it), removes a previous run's
  /// outputs, writes scenario.yaml and the placeholder summary.json, opens log.csv (an
  /// OutputError when any of that cannot be written), starts the clock. The board is
  /// active already.
  void start();
  /// One 1 ms tick; false once the scenario's last tick (t = duration) is done.
  bool tick();
  /// The ticks are over: keeps what the board says of its errors while it still describes
  /// them (RunOptions::hal_error_text, asked only when a lockstep run broke), before
  /// runLoop() deactivates it. finish() asks itself when this was not called.
  void endTicks();
  /// Flushes the log, judges the expectations, writes summary.json. Output errors go into
  /// the result (RunResult::output_errors), not out as exceptions.
  RunResult finish();
  /// The video's outcome, for the result and summary.json; before finish().
  void setVideoResult(const VideoResult& video);
  /// tick() returned false because RunOptions::stop was set.
  bool interrupted() const { return interrupted_; }

  const LogRow& lastRow() const { return row_; }
  /// The arm manager (pc_side: arm_manager), else null.
  const ArmDriver* armDriver() const { return arm_.get(); }
  /// The board the run commands (runLoop() brings it up and down).
  hal::JointsController& board() { return board_; }

 private:
  void applyDueEvents();
  void fillRow();
  void accumulateMetrics();
  void halError();
  std::string logLostText() const;

  const Scenario& sc_;
  hal::JointsController& board_;
  PlantSide* plant_;
  RunOptions options_;
  JointLevelDriver driver_;
  std::unique_ptr<ArmDriver> arm_;  // pc_side: arm_manager
  ExpectationChecker checker_;
  std::unique_ptr<CsvLogWriter> csv_;
  hal::JointsState state_;
  hal::HalStatus read_status_ = hal::HalStatus::kOk;
  hal::JointsCommand cmd_;
  KinematicsData kin_;
  GroundTruth truth_;
  LogRow row_;
  // The xm_q* columns of the last teleoperated row and the dummy's angles they came from:
  // the angles hold for most ticks, and the same angles give the same quaternion.
  std::array<double, 3> xm_phi_{};
  std::array<double, 4> xm_q_{};
  bool xm_q_known_ = false;
  std::int64_t k_ = 0;
  std::size_t next_event_ = 0;
  std::int64_t push_end_ = -1;  // tick at which the assistant lets go, -1 none
  bool interrupted_ = false;
  PlantSide::Divergence divergence_ = PlantSide::Divergence::kNone;
  std::int64_t divergence_tick_ = -1;
  std::array<char, 512> divergence_text_{};
  std::optional<VideoResult> video_;
  std::unique_ptr<FolderLock> lock_;
  std::unique_ptr<AtomicFile> summary_;
  Vector7d fe_sum_sq_ = Vector7d::Zero();
  RunMetrics metrics_;
  TeleopMetrics teleop_metrics_;
  std::vector<RccsRefusal> refusals_;  // capacity: the timeline's rccs events, never grown
  std::chrono::steady_clock::time_point wall_start_;
  double cpu_start_ = 0.0;      // [s]
  bool ticks_ended_ = false;    // endTicks() was called
  std::string lockstep_error_;  // RunOptions::hal_error_text() at endTicks(), when broken
};

/// What runLoop() lets its caller do besides ticking (both optional).
struct LoopHooks {
  /// After every tick that ran (not after one that RunOptions::stop interrupted): a video
  /// frame, a snapshot. false ends the run at that tick.
  std::function<bool(ScenarioRun&)> after_tick;
  /// Once, after the board is deactivated and before finish(): e.g. close the video and
  /// hand its result over (ScenarioRun::setVideoResult).
  std::function<void(ScenarioRun&)> after_ticks;
};

/// The control loop, the one place that drives the board's lifecycle (as libfranka's control
/// loop does): configure() and activate() run.board() (BoardError when either fails),
/// run.start() (the outputs), run.tick() until the scenario's end, RunOptions::stop or
/// `after_tick` says stop, run.endTicks(), then deactivate() (the board falls back to drives
/// off, brakes on, at once rather than when its watchdog notices the silence), then
/// `after_ticks` and run.finish(). Whatever throws before the board is deactivated (a board
/// that does not come up, an output folder another run holds, a hook, a board that throws
/// inside read() or write()) deactivates it first and is rethrown.
RunResult runLoop(ScenarioRun& run, const LoopHooks& hooks = {});

/// Builds the simulated arm (model, MuJoCo plant, SimJointsController) in the scenario's
/// initial condition and runs it to the end.
RunResult runScenario(const Scenario& sc, const RunOptions& options);
/// Runs the scenario over a board of the caller's (e.g. hal::UdpJointsController against
/// a real board or `remedi emulate`) through runLoop(); `plant` null when there is no
/// simulated plant. The board is deactivated when this returns or throws.
RunResult runScenario(const Scenario& sc, hal::JointsController& board, PlantSide* plant,
                      const RunOptions& options);

}  // namespace remedi::scenarios
