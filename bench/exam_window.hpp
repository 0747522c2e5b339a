// A window of the abdominal examination for the benchmarks: the run is built as
// scenarios::runScenario builds it (MuJoCo plant, tissue, simulated board, the arm manager),
// ticked untimed to `t0`, and then ticked by the benchmark. The board is wrapped so that a
// benchmark can record what went through the seam (the states the PC read) and what the plant
// got (torques, the tissue's force), and so that the tick can be split into its stages.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "remedi/scenarios/runner.hpp"
#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/teleop.hpp"
#include "remedi/sim/plant.hpp"
#include "remedi/sim/sim_joints_controller.hpp"
#include "remedi/sim/tissue.hpp"

namespace remedi::bench {

std::string projectRoot();

/// The plant's inputs of one step, as the board and the tissue set them: enough to replay the
/// step with a bare mj_step and get the same state.
struct StepInputs {
  std::array<double, kNumJoints> ctrl{};
  std::array<double, 6> xfrc_probe{};   // the tissue's force and moment on the probe body
  std::array<double, 2> skin_height{};  // breathing: z semi-axes of abdomen and chest [m]
};

/// mjData's state at the start of a step (what mj_step reads besides the inputs).
struct PlantState {
  double time = 0.0;
  std::vector<double> qpos, qvel, act, qacc_warmstart;
  void save(const mjModel* m, const mjData* d);
  void restore(const mjModel* m, mjData* d) const;
};

/// Times spent in the tick's stages, one entry per tick (steady_clock, [ns]); the benchmark
/// reports medians, which a busy machine's preemptions do not move.
struct TickStages {
  std::vector<std::int64_t> read;   // board.read()
  std::vector<std::int64_t> pc;     // from read() to write(): events, teleoperation, ArmController
  std::vector<std::int64_t> board;  // board.write(): firmware, drives, the plant step, sensors
  std::vector<std::int64_t> after;  // from write() to the next read(): log row, checks, CSV
};

class ExamWindow {
 public:
  /// Loads scenarios/abdominal_exam.yaml (decimate: log every n-th tick, 0: never; the log
  /// goes to a temporary folder) and runs it untimed to t0 [s].
  ExamWindow(double t0, int decimate = 1,
             scenarios::LogThread log_thread = scenarios::LogThread::kCaller);
  ~ExamWindow();

  bool tick();
  const scenarios::LogRow& lastRow() const { return run_->lastRow(); }
  sim::Plant& plant() { return plant_; }
  const scenarios::Scenario& scenario() const { return sc_; }
  const scenarios::ArmDriver& arm() const { return *run_->armDriver(); }

  /// Records, from now on, the state each read() returned (with its status), the command
  /// each write() sent, the master messages the PC got each tick and the plant's inputs of
  /// each step.
  void record(bool on) { recording_ = on; }
  const std::vector<hal::JointsState>& states() const { return states_; }
  const std::vector<hal::HalStatus>& statuses() const { return statuses_; }
  const std::vector<hal::JointsCommand>& commands() const { return commands_; }
  const std::vector<std::vector<MasterMessage>>& masters() const { return masters_; }
  /// The tick number of the next tick() (the run's k: t = k * kTickSeconds).
  std::int64_t nextTick() const { return next_tick_; }
  const std::vector<StepInputs>& inputs() const { return inputs_; }
  /// Stage timing on or off (four clock reads per tick when on).
  void timeStages(bool on) { timing_ = on; }
  const TickStages& stages() const { return stages_; }

 private:
  class Board;
  class Side;
  scenarios::Scenario sc_;
  sim::Plant plant_;
  sim::TissueContact tissue_;
  sim::SimJointsController sim_board_;
  std::unique_ptr<Board> board_;
  std::unique_ptr<Side> side_;
  std::string out_dir_;
  std::unique_ptr<scenarios::ScenarioRun> run_;
  bool recording_ = false, timing_ = false;
  std::vector<hal::JointsState> states_;
  std::vector<hal::HalStatus> statuses_;
  std::vector<hal::JointsCommand> commands_;
  std::vector<std::vector<MasterMessage>> masters_;
  std::int64_t next_tick_ = 0;
  std::vector<StepInputs> inputs_;
  TickStages stages_;
  std::chrono::steady_clock::time_point mark_{};
  bool have_mark_ = false;
  friend class Board;
};

}  // namespace remedi::bench
