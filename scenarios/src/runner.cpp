#include "remedi/scenarios/runner.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include <time.h>

#include "remedi/scenarios/yaml_util.hpp"
#include "remedi/sim/plant.hpp"
#include "remedi/sim/sim_joints_controller.hpp"
#include "remedi/sim/tissue.hpp"

namespace remedi::scenarios {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The simulated board's plant-side signals and the patient's ground truth.
class SimPlantSide : public PlantSide {
 public:
  SimPlantSide(sim::SimJointsController& board, const sim::TissueContact& tissue)
      : board_(board), tissue_(tissue) {}
  void setDigitalInput(std::uint32_t bit, bool on) override { board_.setDigitalInput(bit, on); }
  void groundTruth(GroundTruth& out) const override {
    const sim::ContactTruth& c = tissue_.truth();
    out.fc_S0 = c.f_S0;
    out.indent = c.in_contact ? c.indentation : 0.0;
  }
  int warningCount() const override { return board_.plant().warningCount(); }

 private:
  sim::SimJointsController& board_;
  const sim::TissueContact& tissue_;
};

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void writeTextFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error(path.string() + ": expected a writable file, got an error");
}

}  // namespace

ScenarioRun::ScenarioRun(const Scenario& sc, hal::JointsController& board, PlantSide* plant,
                         const RunOptions& options)
    : sc_(sc), board_(board), plant_(plant), options_(options), checker_(sc.expectations) {
  if (!plant_) {
    for (const TimedEvent& e : sc_.timeline) {
      if (std::holds_alternative<InputEvent>(e.action)) {
        throw InputError(sc_.source + ": input events need the simulated plant (t = " +
                         formatNumber(e.t) + " s)");
      }
    }
  }
  std::filesystem::create_directories(options_.out_dir);
  const std::filesystem::path dir(options_.out_dir);
  // The resolved scenario first: whatever happens later, the run can be replayed.
  writeTextFile(dir / "scenario.yaml", resolvedScenarioYaml(sc_));
  csv_ = std::make_unique<CsvLogWriter>((dir / "log.csv").string());
  driver_.start(sc_);
}

void ScenarioRun::start() {
  if (board_.configure() != hal::HalStatus::kOk || board_.activate() != hal::HalStatus::kOk) {
    throw std::runtime_error("the JointsController could not be configured and activated");
  }
  wall_start_ = std::chrono::steady_clock::now();
  cpu_start_ = threadCpuSeconds();
}

void ScenarioRun::applyDueEvents() {
  struct Visitor {
    ScenarioRun& run;
    void operator()(const JointHoldEvent& e) { run.driver_.apply(e, run.k_); }
    void operator()(const JointMoveEvent& e) { run.driver_.apply(e, run.k_); }
    void operator()(const JointSineEvent& e) { run.driver_.apply(e, run.k_); }
    void operator()(const JointCommandEvent& e) { run.driver_.apply(e, run.k_, run.state_); }
    void operator()(const FeaturesEvent& e) { run.driver_.apply(e); }
    void operator()(const InputEvent& e) {
      if (e.arm_secured >= 0) {
        run.plant_->setDigitalInput(digital_inputs::kArmSecured, e.arm_secured > 0);
      }
      if (e.emergency_button >= 0) {
        run.plant_->setDigitalInput(digital_inputs::kEmergencyButton, e.emergency_button > 0);
      }
    }
  };
  const auto& timeline = sc_.timeline;
  while (next_event_ < timeline.size() && timeline[next_event_].tick <= k_) {
    std::visit(Visitor{*this}, timeline[next_event_].action);
    ++next_event_;
  }
}

bool ScenarioRun::tick() {
  if (k_ > sc_.ticks) return false;
  if (options_.stop && options_.stop->load(std::memory_order_relaxed)) {
    interrupted_ = true;
    return false;
  }
  if (options_.realtime) std::this_thread::sleep_until(wall_start_ + std::chrono::milliseconds(k_));

  if (board_.read(state_) != hal::HalStatus::kOk) ++metrics_.hal_errors;
  applyDueEvents();
  driver_.command(k_, state_, cmd_);
  if (board_.write(cmd_) != hal::HalStatus::kOk) ++metrics_.hal_errors;
  ++cmd_.sequence;

  fillRow();
  checker_.update(k_, row_);
  accumulateMetrics();
  if (k_ % sc_.decimate == 0) csv_->write(row_);

  if (options_.progress && k_ % 100 == 0) {
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
    options_.progress(row_.v[col::kT], sc_.duration_s, wall);
  }
  ++k_;
  return k_ <= sc_.ticks;
}

void ScenarioRun::fillRow() {
  auto& v = row_.v;
  v[col::kT] = static_cast<double>(k_) * kTickSeconds;
  for (int j = 0; j < kNumJoints; ++j) {
    v[col::kQ + j] = state_.q_s[j];
    v[col::kQd + j] = cmd_.q_sd[j];
    v[col::kTau + j] = state_.tau_d[j];
  }
  forwardKinematics(*sc_.model, state_.q_s, kin_);
  const Vector3d p = kin_.X_S0_P.translation();
  Eigen::Quaterniond quat(kin_.X_S0_P.linear());
  if (quat.w() < 0.0) quat.coeffs() = -quat.coeffs();  // one of the two signs, always the same
  v[col::kTip + 0] = p.x();
  v[col::kTip + 1] = p.y();
  v[col::kTip + 2] = p.z();
  v[col::kTip + 3] = quat.w();
  v[col::kTip + 4] = quat.x();
  v[col::kTip + 5] = quat.y();
  v[col::kTip + 6] = quat.z();
  // Task space (reference, admittance, F/T) arrives with the task-space issue.
  for (int i = 0; i < 7; ++i) v[col::kRef + i] = v[col::kSd + i] = kNaN;
  for (int i = 0; i < 6; ++i) v[col::kF + i] = kNaN;
  if (plant_) {
    plant_->groundTruth(truth_);
  } else {
    truth_ = GroundTruth{};
  }
  for (int i = 0; i < 3; ++i) v[col::kFc + i] = truth_.fc_S0[i];
  v[col::kIndent] = truth_.indent;
  v[col::kPedal] = kNaN;    // the master device's pedal (teleoperation issue)
  v[col::kCoupled] = kNaN;  // master-slave coupling (teleoperation issue)
  v[col::kEstop] = state_.input(digital_inputs::kEmergencyButton) ? 1.0 : 0.0;
  v[col::kArmSecured] = state_.input(digital_inputs::kArmSecured) ? 1.0 : 0.0;
  v[col::kDrives] = state_.allEnabled() ? 1.0 : 0.0;
  v[col::kBrakes] = state_.anyBrakeEngaged() ? 1.0 : 0.0;
  row_.state = driver_.stateName();
  row_.fault = "";  // the arm monitoring system names faults (arm manager issue)
}

void ScenarioRun::accumulateMetrics() {
  for (int j = 0; j < kNumJoints; ++j) {
    const double e = row_.v[col::kQd + j] - row_.v[col::kQ + j];
    fe_sum_sq_[j] += e * e;
    metrics_.following_error_max_abs[j] =
        std::max(metrics_.following_error_max_abs[j], std::abs(e));
    metrics_.tau_max_abs[j] = std::max(metrics_.tau_max_abs[j], std::abs(row_.v[col::kTau + j]));
  }
}

RunResult ScenarioRun::finish() {
  csv_->flush();
  RunResult r;
  r.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
  r.ticks = k_;
  r.sim_time_s = static_cast<double>(std::max<std::int64_t>(k_ - 1, 0)) * kTickSeconds;
  r.realtime_factor = r.wall_time_s > 0.0 ? r.sim_time_s / r.wall_time_s : 0.0;
  r.cpu_time_s = threadCpuSeconds() - cpu_start_;
  r.realtime_factor_cpu = r.cpu_time_s > 0.0 ? r.sim_time_s / r.cpu_time_s : 0.0;
  r.log_rows = csv_->rows();
  r.interrupted = interrupted_;
  r.expectations = checker_.results();
  r.passed = !interrupted_ && csv_->ok();
  for (const auto& e : r.expectations) r.passed = r.passed && e.passed;
  metrics_.following_error_rms =
      (fe_sum_sq_ / static_cast<double>(std::max<std::int64_t>(k_, 1))).cwiseSqrt();
  if (plant_) metrics_.physics_warnings = plant_->warningCount();
  r.metrics = metrics_;
  writeTextFile(std::filesystem::path(options_.out_dir) / "summary.json", summaryJson(sc_, r));
  if (!csv_->ok()) {
    throw std::runtime_error(options_.out_dir +
                             "/log.csv: expected to write the log, got an "
                             "I/O error (disk full?)");
  }
  return r;
}

RunResult runScenario(const Scenario& sc, const RunOptions& options) {
  sim::installMujocoWarningHandler();  // no MUJOCO_LOG.TXT in the working directory
  sim::Plant plant(sc.scene_path);
  sim::TissueContact tissue(plant, sc.patient);  // the probe on the patient's skin
  sim::SimJointsController board(plant, *sc.model, sc.firmware, sc.plant, sc.seed);
  board.reset(sc.q0, sc.initial != InitialCondition::kPowerOff);
  SimPlantSide side(board, tissue);
  ScenarioRun run(sc, board, &side, options);
  run.start();
  while (run.tick()) {
  }
  return run.finish();
}

}  // namespace remedi::scenarios
