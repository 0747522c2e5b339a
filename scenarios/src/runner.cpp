#include "remedi/scenarios/runner.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <thread>

#include <time.h>

#include "remedi/scenarios/runner_world.hpp"
#include "remedi/scenarios/yaml_util.hpp"
#include "remedi/sim/plant.hpp"
#include "remedi/sim/sim_joints_controller.hpp"
#include "remedi/sim/tissue.hpp"
#include "remedi/sim/ultrasound_picture.hpp"
#include "remedi/sim/ultrasound_plant.hpp"

namespace remedi::scenarios {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The simulated board behind the seam, with one fault of the link itself: while silenced
// (fault type board_silent) read() returns kNoNewData and hides the board's state from the
// PC side, but write() still reaches the board, so the plant keeps stepping and the board
// keeps obeying what the PC sends (as a board whose outgoing link died would).
//
// Also the faults of the board's link (issue 15): a board without power sends nothing
// (SimJointsController::powered()); `board_link` loses a fraction of the states (evenly
// spread: a state is lost each time the running sum of `loss` passes a whole number, so the
// run stays deterministic without a random stream) and delays every state by whole ticks
// (a ring of the last states, preallocated: no allocation in the tick).
class SilenceableBoard : public hal::JointsController {
 public:
  static constexpr int kMaxDelayTicks = 64;
  explicit SilenceableBoard(sim::SimJointsController& board) : board_(board) {}
  void setSilent(bool silent) { silent_ = silent; }
  /// States lost [0, 1] and delayed [ticks] from now on; (0, 0) ends the link fault.
  void setLink(double loss, int delay_ticks) {
    loss_ = std::clamp(loss, 0.0, 1.0);
    delay_ = std::clamp(delay_ticks, 0, kMaxDelayTicks - 1);
  }
  /// The board's state at the last read(), hidden or not.
  const hal::JointsState& hidden() const { return hidden_; }

  hal::HalStatus configure() override { return board_.configure(); }
  hal::HalStatus activate() override { return board_.activate(); }
  hal::HalStatus deactivate() override { return board_.deactivate(); }
  hal::HalStatus read(hal::JointsState& state) override {
    const hal::HalStatus status = board_.read(hidden_);
    // The link: this tick's state enters the ring (what a board without power sends is
    // nothing); what arrives is the one sent `delay_` ticks ago, unless it is lost.
    const bool sends = !silent_ && board_.powered();
    ring_[static_cast<std::size_t>(reads_ % kMaxDelayTicks)] = hidden_;
    sent_[static_cast<std::size_t>(reads_ % kMaxDelayTicks)] = sends;
    const std::int64_t sent = reads_ - delay_;
    ++reads_;
    if (silent_) return hal::HalStatus::kNoNewData;  // `state` unchanged, as the seam says
    if (loss_ == 0.0 && delay_ == 0) {
      if (!sends) return hal::HalStatus::kNoNewData;
      state = hidden_;
      return status;
    }
    if (sent < 0 || !sent_[static_cast<std::size_t>(sent % kMaxDelayTicks)]) {
      return hal::HalStatus::kNoNewData;
    }
    loss_sum_ += loss_;
    if (loss_sum_ >= 1.0 - 1e-12) {
      loss_sum_ -= 1.0;
      return hal::HalStatus::kNoNewData;
    }
    state = ring_[static_cast<std::size_t>(sent % kMaxDelayTicks)];
    return status;
  }
  hal::HalStatus write(const hal::JointsCommand& command) override { return board_.write(command); }

 private:
  sim::SimJointsController& board_;
  hal::JointsState hidden_;
  bool silent_ = false;
  double loss_ = 0.0;
  double loss_sum_ = 0.0;
  int delay_ = 0;
  std::int64_t reads_ = 0;
  std::array<hal::JointsState, kMaxDelayTicks> ring_{};
  std::array<bool, kMaxDelayTicks> sent_{};
};

// The simulated world's plant-side signals and the patient's ground truth.
class SimPlantSide : public PlantSide {
 public:
  /// `warnings_before`: sim::mujocoWarningsSeen() before the plant was loaded, so that the
  /// scene's own warnings (a NaN in the MJCF) count as the run's.
  SimPlantSide(sim::SimJointsController& board, SilenceableBoard& link, sim::TissueContact& tissue,
               int warnings_before)
      : board_(board),
        link_(link),
        tissue_(tissue),
        world_(board),
        warnings_before_(warnings_before) {
    sim::Plant& plant = board_.plant();
    plant_warnings_before_ = plant.warningCount();
    last_time_ = plant.time();
  }
  void setDigitalInput(std::uint32_t bit, bool on) override { board_.setDigitalInput(bit, on); }
  void setPush(const Vector3d& f_S0) override { tissue_.setPush(f_S0); }
  void setTool(double mass, const Vector3d& com_ft) override { world_.setTool(mass, com_ft); }
  void applyWorld(const WorldEvent& e) override { world_.apply(e); }
  void injectFault(const FaultEvent& f) override {
    switch (f.type) {
      case FaultType::kDrive:
        board_.injectDriveFault(f.joint, sim::DriveFault::kDriveError);
        break;
      case FaultType::kOverCurrent:
        board_.injectDriveFault(f.joint, sim::DriveFault::kOverCurrent);
        break;
      case FaultType::kEncoderFrozen:
        board_.injectEncoderFault(f.joint, sim::EncoderFault::kFrozen);
        break;
      case FaultType::kEncoderJump:
        board_.injectEncoderFault(f.joint, sim::EncoderFault::kJump, f.jump_rad);
        break;
      case FaultType::kFtSaturated:
        board_.injectFtFault(sim::FtFault::kSaturated);
        break;
      case FaultType::kFtNan:
        board_.injectFtFault(sim::FtFault::kNaN);
        break;
      case FaultType::kFtFrozen:
        board_.injectFtFault(sim::FtFault::kFrozen);
        break;
      case FaultType::kFtError:
        board_.injectFtFault(sim::FtFault::kError);
        break;
      case FaultType::kBoardSilent:
        link_.setSilent(true);
        break;
      case FaultType::kEstopWireCut:
        board_.cutEstopWire();
        break;
      case FaultType::kBrakeSlip:
        board_.injectBrakeSlip(f.joint);
        break;
      case FaultType::kPowerLoss:
        board_.injectPowerLoss(std::max<std::int64_t>(std::llround(f.outage_s / kTickSeconds), 1));
        break;
      case FaultType::kFtUnplugged:
        board_.injectFtFault(sim::FtFault::kUnplugged);
        break;
      case FaultType::kMisHoming:
        board_.injectMisHoming(f.joint, f.offset_rad);
        break;
      case FaultType::kOverTemperature:
        board_.injectHeat(f.joint, f.heat_w);
        break;
      case FaultType::kBoardLink:
        link_.setLink(std::isnan(f.loss) ? 0.0 : f.loss,
                      static_cast<int>(std::llround(f.delay_s / kTickSeconds)));
        break;
      case FaultType::kPatientShift:
        tissue_.shift(board_.plant().time(), f.shift_m);
        break;
      case FaultType::kPatientCough:
        tissue_.cough(board_.plant().time(), f.cough_m, f.pulse_s);
        break;
      case FaultType::kFtDrift:
        board_.injectFtDrift(f.drift_rate);
        break;
      case FaultType::kHapticJump:  // the doctor's side (ArmDriver::hapticJump)
        break;
    }
  }
  void groundTruth(GroundTruth& out) const override {
    const sim::ContactTruth& c = tissue_.truth();
    out.fc_S0 = c.f_S0;
    out.indent = c.in_contact ? c.indentation : 0.0;
    out.drives = link_.hidden().allEnabled() ? 1.0 : 0.0;
    out.brakes = link_.hidden().anyBrakeEngaged() ? 1.0 : 0.0;
    if (imager_) {  // the ultrasound image's columns, every us_period_ ticks, held between
      if (us_tick_++ % us_period_ == 0) measureImaging();
      out.us = us_;
    }
    out.joints_known = true;
    out.joint_flags = link_.hidden().joint_flags;
  }
  /// Log columns of the ultrasound image (imaging_columns.hpp) from `imager`, measured every
  /// `period` ticks. Not in the tick: the mapping of its views to the columns is made here.
  void enableImaging(sim::UltrasoundImager* imager, int period) {
    imager_ = imager;
    us_period_ = std::max(period, 1);
    view_column_.clear();
    for (const std::string& v : imager->viewNames()) view_column_.push_back(usViewIndex(v));
  }
  int warningCount() const override { return board_.plant().warningCount(); }
  Divergence checkDivergence(char* message, std::size_t size) override {
    const sim::Plant& plant = board_.plant();
    const int seen = sim::mujocoWarningsSeen();
    if (seen > warnings_before_) {
      // The first warning since the run began (MuJoCo's own text, with its time).
      if (!sim::copyMujocoWarning(warnings_before_ + 1, message, size)) {
        std::snprintf(message, size, "%d MuJoCo warnings (the first no longer kept)",
                      seen - warnings_before_);
      }
      return Divergence::kPhysicsWarning;
    }
    if (plant.warningCount() > plant_warnings_before_) {  // a handler other than ours
      std::snprintf(message, size, "%d MuJoCo warnings counted in mjData",
                    plant.warningCount() - plant_warnings_before_);
      return Divergence::kPhysicsWarning;
    }
    const mjModel* m = plant.model();
    const mjData* d = plant.data();
    for (int i = 0; i < m->nq; ++i) {
      if (!std::isfinite(d->qpos[i])) {
        std::snprintf(message, size, "qpos[%d] = %g", i, d->qpos[i]);
        return Divergence::kNonFiniteState;
      }
    }
    for (int i = 0; i < m->nv; ++i) {
      if (!std::isfinite(d->qvel[i])) {
        std::snprintf(message, size, "qvel[%d] = %g", i, d->qvel[i]);
        return Divergence::kNonFiniteState;
      }
    }
    // MuJoCo resets mjData (time 0, the model's qpos0) when it meets a bad acceleration.
    if (d->time < last_time_) {
      std::snprintf(message, size,
                    "the plant's time went back from %.4f s to %.4f s (mjData reset)", last_time_,
                    d->time);
      return Divergence::kPlantReset;
    }
    last_time_ = d->time;
    return Divergence::kNone;
  }

 private:
  sim::SimJointsController& board_;
  SilenceableBoard& link_;
  sim::TissueContact& tissue_;
  WorldSide world_;  // tool and world events (runner_world.hpp)
  int warnings_before_ = 0;
  int plant_warnings_before_ = 0;
  double last_time_ = 0.0;  // [s]
  sim::UltrasoundImager* imager_ = nullptr;
  int us_period_ = 1;
  mutable long us_tick_ = 0;
  mutable std::array<double, kNumUsColumns> us_{};
  std::vector<int> view_column_;
  void measureImaging() const {
    imager_->measure(sim::scanState(board_.plant(), tissue_));
    us_.fill(0.0);
    us_[0] = imager_->coupled();
    const auto f = imager_->viewFractions();
    for (std::size_t i = 0; i < f.size(); ++i) {
      if (view_column_[i] >= 0) us_[static_cast<std::size_t>(1 + view_column_[i])] += f[i];
    }
  }
};

// Quaternion of R, w first and w >= 0 (one of the two signs, always the same).
void putPose(decltype(LogRow::v)& v, int at, const Vector3d& p, const Matrix3d& R) {
  Eigen::Quaterniond quat(R);
  if (quat.w() < 0.0) quat.coeffs() = -quat.coeffs();
  v[at + 0] = p.x();
  v[at + 1] = p.y();
  v[at + 2] = p.z();
  v[at + 3] = quat.w();
  v[at + 4] = quat.x();
  v[at + 5] = quat.y();
  v[at + 6] = quat.z();
}

double threadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Room kept for summary.json's final text on a disk that fills up during the run (its text
// is a few kB, more with the teleoperation and link blocks).
constexpr std::size_t kSummaryReserveBytes = 64 * 1024;

}  // namespace

ScenarioRun::ScenarioRun(const Scenario& sc, hal::JointsController& board, PlantSide* plant,
                         const RunOptions& options)
    : sc_(sc), board_(board), plant_(plant), options_(options), checker_(sc.expectations) {
  if (!plant_ && !options_.plant_events_on_board) {
    for (std::size_t i = 0; i < sc_.timeline.size(); ++i) {
      const TimedEvent& e = sc_.timeline[i];
      if (!needsPlant(e.action)) continue;
      const char* type = eventName(e.action);
      throw InputError(sc_.source + (e.line > 0 ? ":" + std::to_string(e.line) : "") +
                       ": timeline[" + std::to_string(i) +
                       "].event: expected events a board without the simulated plant can run "
                       "(input, push, tool, fault and world act on the simulated arm, which a "
                       "real or emulated board behind --hal does not expose), got '" +
                       type + "' at t = " + formatNumber(e.t) + " s");
    }
  }
  driver_.start(sc_);
  if (sc_.pc_side == PcSide::kArmManager)
    arm_ = std::make_unique<ArmDriver>(sc_, options_.master_link);
  // At most one refusal per rccs event: the list never grows inside the tick.
  std::size_t rccs_events = 0;
  for (const TimedEvent& e : sc_.timeline)
    rccs_events += std::holds_alternative<RccsEvent>(e.action) ? 1 : 0;
  refusals_.reserve(rccs_events);
  teleop_metrics_.from = sc_.master.metrics_from;
  teleop_metrics_.until = std::min(sc_.master.metrics_until, sc_.duration_s);
}

void ScenarioRun::start() {
  // The outputs once the board is up (runLoop(): nothing is written for a board that cannot
  // be reached). The folder is locked for the run and cleared of a previous run's outputs;
  // then the resolved scenario (whatever happens later, the run can be replayed), a
  // placeholder summary that says the run has not finished (left as it is if the process is
  // killed), the room for the final one, and the log.
  const std::filesystem::path dir(options_.out_dir);
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  // A folder that cannot be made is a bad --out (exit 2), not a lost output: nothing ran.
  if (ec) throw std::filesystem::filesystem_error("create_directories", dir, ec);
  lock_ = std::make_unique<FolderLock>(options_.out_dir);
  removeStaleRunOutputs(options_.out_dir);
  writeFileAtomically((dir / "scenario.yaml").string(), resolvedScenarioYaml(sc_));
  writeFileAtomically((dir / "summary.json").string(), unfinishedSummaryJson(sc_));
  summary_ = std::make_unique<AtomicFile>((dir / "summary.json").string(), kSummaryReserveBytes);
  csv_ = std::make_unique<CsvLogWriter>((dir / "log.csv").string(), std::size_t{1} << 20,
                                        options_.log_thread, sc_.patient.imaging.enabled);
  wall_start_ = std::chrono::steady_clock::now();
  cpu_start_ = threadCpuSeconds();
}

void ScenarioRun::applyDueEvents() {
  // The parser only lets through events the scenario's PC side runs (joint events with
  // joint_level, rccs/reference/admittance with arm_manager), and plant-side events only
  // when there is a plant (constructor).
  struct Visitor {
    ScenarioRun& run;
    void operator()(const JointHoldEvent& e) { run.driver_.apply(e, run.k_); }
    void operator()(const JointMoveEvent& e) { run.driver_.apply(e, run.k_); }
    void operator()(const JointSineEvent& e) { run.driver_.apply(e, run.k_); }
    void operator()(const JointCommandEvent& e) { run.driver_.apply(e, run.k_, run.state_); }
    void operator()(const FeaturesEvent& e) {
      if (run.arm_) {
        run.arm_->apply(e);
      } else {
        run.driver_.apply(e);
      }
    }
    void operator()(const InputEvent& e) {
      if (!run.plant_) return;  // the board's (RunOptions::plant_events_on_board)
      if (e.arm_secured >= 0) {
        run.plant_->setDigitalInput(digital_inputs::kArmSecured, e.arm_secured > 0);
      }
      if (e.emergency_button >= 0) {
        run.plant_->setDigitalInput(digital_inputs::kEmergencyButton, e.emergency_button > 0);
      }
    }
    void operator()(const RccsEvent& e) { run.arm_->apply(e); }
    void operator()(const ReferenceEvent& e) { run.arm_->apply(e, run.k_, run.state_); }
    void operator()(const AdmittanceEvent& e) { run.arm_->apply(e); }
    void operator()(const PushEvent& e) {
      if (!run.plant_) return;
      run.plant_->setPush(e.force);
      run.push_end_ = e.duration_s > 0.0 ? run.k_ + std::llround(e.duration_s / kTickSeconds) : -1;
    }
    void operator()(const ToolEvent& e) {
      if (run.plant_) run.plant_->setTool(e.mass, e.com);
      if (run.arm_) run.arm_->apply(e);
    }
    void operator()(const FaultEvent& e) {
      if (e.type == FaultType::kHapticJump) {
        if (run.arm_) run.arm_->hapticJump(e.step_m);
        return;
      }
      if (run.plant_) run.plant_->injectFault(e);
    }
    void operator()(const LinkEvent& e) {
      run.arm_->linkOutage(static_cast<double>(run.k_) * kTickSeconds + e.outage_s);
    }
    void operator()(const WorldEvent& e) {
      if (run.plant_) run.plant_->applyWorld(e);
    }
  };
  if (push_end_ >= 0 && push_end_ <= k_) {  // the assistant lets go
    plant_->setPush(Vector3d::Zero());
    push_end_ = -1;
  }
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
  if (options_.pacer) {
    options_.pacer->wait();  // hal/realtime.hpp
  } else if (options_.realtime) {
    std::this_thread::sleep_until(wall_start_ + kTickPeriod * k_);
  }

  read_status_ = board_.read(state_);
  if (read_status_ != hal::HalStatus::kOk) halError();
  applyDueEvents();
  if (arm_) {
    arm_->command(k_, state_, read_status_, cmd_);
  } else {
    driver_.command(k_, state_, cmd_);
  }
  if (board_.write(cmd_) != hal::HalStatus::kOk) halError();
  ++cmd_.sequence;

  fillRow();
  if (plant_ && divergence_ == PlantSide::Divergence::kNone) {
    divergence_ = plant_->checkDivergence(divergence_text_.data(), divergence_text_.size());
    if (divergence_ != PlantSide::Divergence::kNone) divergence_tick_ = k_;
  }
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
  // The tip from FK(q): the arm manager's controller has it (fb.q_s is state_.q_s); the
  // joint-level bench computes it here.
  if (arm_) {
    const Isometry3d& X = arm_->outputs().X_S0_P;
    putPose(v, col::kTip, X.translation(), X.linear());
  } else {
    forwardKinematics(*sc_.model, state_.q_s, kin_);
    putPose(v, col::kTip, kin_.X_S0_P.translation(), kin_.X_S0_P.linear());
  }
  // FK(q_sd) of the command sent: the IK holds FK at its q_sd, which is the command unless
  // another mode (or the safety stage) set q_sd; only then one FK here.
  const InverseKinematics* ik = arm_ ? &arm_->controller().ik() : nullptr;
  if (ik && ik->q_sd() == cmd_.q_sd) {
    for (int i = 0; i < 3; ++i) v[col::kFkQd + i] = ik->data().X_S0_P.translation()[i];
  } else {
    forwardKinematics(*sc_.model, cmd_.q_sd, kin_);
    for (int i = 0; i < 3; ++i) v[col::kFkQd + i] = kin_.X_S0_P.translation()[i];
  }
  for (int i = 0; i < 6; ++i) v[col::kFtRaw + i] = state_.ft.wrench_ft[i];  // as the board sent it
  v[col::kRccsRefused] =
      arm_ ? static_cast<double>(arm_->controller().decisionMaker().rejectedCommands()) : kNaN;
  for (int i = 0; i < 7; ++i) v[col::kRef + i] = v[col::kSd + i] = kNaN;
  for (int i = 0; i < 6; ++i) v[col::kF + i] = kNaN;
  if (arm_) {
    const ArmOutputs& out = arm_->outputs();
    if (out.reference_valid) {
      // x_d is nan in Hand Lead (no reference there): the row shows nan for it.
      if (out.x_d.allFinite()) putPose(v, col::kRef, out.x_d, out.R_d);
      putPose(v, col::kSd, out.x_sd, out.R_sd);
    }
    for (int i = 0; i < 6; ++i) v[col::kF + i] = out.h_s[i];
  }
  if (plant_) {
    plant_->groundTruth(truth_);
  } else {
    truth_ = GroundTruth{};
  }
  for (int i = 0; i < 3; ++i) v[col::kFc + i] = truth_.fc_S0[i];
  v[col::kIndent] = truth_.indent;
  if (sc_.patient.imaging.enabled) {
    for (int i = 0; i < kNumUsColumns; ++i)
      v[col::kUs + i] = truth_.us[static_cast<std::size_t>(i)];
  }
  const TeleopDriver* teleop = arm_ ? arm_->teleop() : nullptr;
  v[col::kPedal] = teleop ? (teleop->tick().pedal ? 1.0 : 0.0) : kNaN;
  v[col::kCoupled] = teleop ? (teleop->tick().coupled ? 1.0 : 0.0) : kNaN;
  for (int i = 0; i < 3; ++i) {
    v[col::kXm + i] = teleop ? teleop->tick().x_m[i] : kNaN;
    v[col::kFm + i] = teleop ? teleop->tick().f_feedback_M0[i] : kNaN;
  }
  if (teleop) {  // R_M0_m = R_z R_y R_x of eq (11), as a quaternion w first, w >= 0
    // Recomputed only when the angles' bits change (three sincos and a matrix to quaternion
    // otherwise, for the value of the row before).
    const Vector3d& phi = teleop->tick().phi_m;
    if (!xm_q_known_ || std::memcmp(phi.data(), xm_phi_.data(), sizeof xm_phi_) != 0) {
      Eigen::Quaterniond q(rotationFromEuler(phi));
      if (q.w() < 0.0) q.coeffs() = -q.coeffs();
      xm_q_ = {q.w(), q.x(), q.y(), q.z()};
      std::memcpy(xm_phi_.data(), phi.data(), sizeof xm_phi_);
      xm_q_known_ = true;
    }
    for (int i = 0; i < 4; ++i) v[col::kXmQ + i] = xm_q_[static_cast<std::size_t>(i)];
  } else {
    for (int i = 0; i < 4; ++i) v[col::kXmQ + i] = kNaN;
  }
  v[col::kEstop] = state_.input(digital_inputs::kEmergencyButton) ? 1.0 : 0.0;
  v[col::kArmSecured] = state_.input(digital_inputs::kArmSecured) ? 1.0 : 0.0;
  v[col::kDrives] = !std::isnan(truth_.drives) ? truth_.drives : state_.allEnabled() ? 1.0 : 0.0;
  v[col::kBrakes] = !std::isnan(truth_.brakes) ? truth_.brakes
                    : state_.anyBrakeEngaged() ? 1.0
                                               : 0.0;
  // Per joint: a log alone shows every joint's drive off and brake on.
  const std::array<std::uint16_t, kNumJoints>& flags =
      truth_.joints_known ? truth_.joint_flags : state_.joint_flags;
  for (int j = 0; j < kNumJoints; ++j) {
    v[col::kDriveJ + j] = (flags[j] & joint_flags::kEnabled) ? 1.0 : 0.0;
    v[col::kBrakeJ + j] = (flags[j] & joint_flags::kBrakeEngaged) ? 1.0 : 0.0;
  }
  if (arm_) {
    row_.setState(arm_->controller().outputs().state);
    row_.setFault(arm_->faultText(), faultCode(arm_->controller().outputs().fault));
  } else {
    row_.setJointLevelState();
    row_.setFault("", kNoFaultCode);
  }
}

void ScenarioRun::halError() {
  if (metrics_.hal_errors++ == 0)
    metrics_.first_hal_error_s = static_cast<double>(k_) * kTickSeconds;
}

void ScenarioRun::accumulateMetrics() {
  for (int j = 0; j < kNumJoints; ++j) {
    const double e = row_.v[col::kQd + j] - row_.v[col::kQ + j];
    fe_sum_sq_[j] += e * e;
    metrics_.following_error_max_abs[j] =
        std::max(metrics_.following_error_max_abs[j], std::abs(e));
    metrics_.tau_max_abs[j] = std::max(metrics_.tau_max_abs[j], std::abs(row_.v[col::kTau + j]));
  }
  if (arm_) {
    const DecisionMaker& dm = arm_->controller().decisionMaker();
    if (dm.outputs().command_rejected && refusals_.size() < refusals_.capacity()) {
      refusals_.push_back({row_.v[col::kT], dm.lastRejected(), dm.lastRejectedState()});
    }
  }
  if (const TeleopDriver* teleop = arm_ ? arm_->teleop() : nullptr) {
    const auto& v = row_.v;
    teleop_metrics_.accumulate(v[col::kT], sc_.master, *teleop,
                               Vector3d(v[col::kTip], v[col::kTip + 1], v[col::kTip + 2]),
                               Vector3d(v[col::kFc], v[col::kFc + 1], v[col::kFc + 2]));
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
  r.log_rows = csv_->rowsWritten();
  r.interrupted = interrupted_;
  r.expectations = checker_.results();
  if (!plant_) {  // a board behind --hal: what only the simulated plant knows is nan in the log
    for (std::size_t i = 0; i < r.expectations.size(); ++i) {
      ExpectationResult& e = r.expectations[i];
      if (e.passed || !readsPlantGroundTruth(sc_.expectations[i])) continue;
      e.detail = "not evaluable without the simulated plant (a board behind --hal): " +
                 sc_.expectations[i].signal + " is its ground truth, nan in the log";
    }
  }
  if (divergence_ != PlantSide::Divergence::kNone) {
    r.divergence.kind = divergence_;
    r.divergence.t_s = static_cast<double>(divergence_tick_) * kTickSeconds;
    r.divergence.message = divergence_text_.data();
  }
  if (!csv_->ok()) r.output_errors.push_back(logLostText());
  if (video_) {
    r.has_video = true;
    r.video = *video_;
    if (!video_->complete) {
      r.output_errors.push_back("video " + video_->path + ": incomplete, " +
                                std::to_string(video_->frames) + " frames: " + video_->error);
    }
  }
  r.passed =
      !interrupted_ && r.divergence.kind == PlantSide::Divergence::kNone && r.output_errors.empty();
  for (const auto& e : r.expectations) r.passed = r.passed && e.passed;
  if (options_.lockstep && metrics_.hal_errors > 0) {
    // From that tick on the log is not the in-process run's: whatever the expectations say,
    // this run proves nothing.
    r.lockstep_broken = true;
    r.passed = false;
    if (!ticks_ended_) endTicks();
    r.lockstep_error = lockstep_error_;
    if (r.lockstep_error.empty()) r.lockstep_error = "a tick whose read() or write() was not ok";
  }
  metrics_.following_error_rms =
      (fe_sum_sq_ / static_cast<double>(std::max<std::int64_t>(k_, 1))).cwiseSqrt();
  if (plant_) metrics_.physics_warnings = plant_->warningCount();
  r.metrics = metrics_;
  if (const TeleopDriver* teleop = arm_ ? arm_->teleop() : nullptr) {
    teleop_metrics_.finish(*teleop);
    r.has_teleop = true;
    r.teleop = teleop_metrics_;
  }
  if (options_.master_link) {
    r.has_master_link = true;
    r.master_link.stats = options_.master_link->stats();
    r.master_link.lost = options_.master_link->lostSoFar();
    if (arm_ && arm_->teleop()) r.master_link.watchdog_trips = arm_->teleop()->watchdogTrips();
  }
  if (options_.mirror) {
    r.has_mirror = true;
    r.mirror = options_.mirror->stats();
  }
  if (options_.link_stats) {
    r.has_link = true;
    r.link = *options_.link_stats;
  }
  if (options_.pacer) {
    r.has_realtime = true;
    r.realtime = options_.pacer->figures();
    r.realtime_policy = options_.pacer->policy();
  }
  if (arm_) {
    r.has_rccs = true;
    r.rccs_refused = arm_->controller().decisionMaker().rejectedCommands();
    r.rccs_refusals = refusals_;
  }
  judgeSummaryExpectations(sc_, r);  // the summary: kind, on the values written below
  r.passed = !interrupted_ && r.divergence.kind == PlantSide::Divergence::kNone &&
             r.output_errors.empty() && !r.lockstep_broken;
  for (const auto& e : r.expectations) r.passed = r.passed && e.passed;
  try {
    summary_->commit(summaryJson(sc_, r));
  } catch (const OutputError& e) {
    r.passed = false;
    r.output_errors.push_back(std::string(e.what()) +
                              "; the verdict is lost (a \"finished\": false placeholder "
                              "may be left there)");
  }
  return r;
}

void ScenarioRun::endTicks() {
  ticks_ended_ = true;
  if (options_.lockstep && metrics_.hal_errors > 0 && options_.hal_error_text) {
    lockstep_error_ = options_.hal_error_text();
  }
}

void ScenarioRun::setVideoResult(const VideoResult& video) {
  video_ = video;
}

std::string ScenarioRun::logLostText() const {
  const std::uint64_t kept = csv_->rowsWritten(), all = csv_->rows();
  std::string text = options_.out_dir + "/log.csv: " + errnoText(csv_->error()) + ": " +
                     std::to_string(kept) + " of " + std::to_string(all) + " rows written";
  if (kept > 0) {
    const double last =
        static_cast<double>((kept - 1) * static_cast<std::uint64_t>(sc_.decimate)) * kTickSeconds;
    text += " (t = 0 .. " + formatNumber(last) + " s)";
  }
  text += ", the " + std::to_string(all - kept) + " rows after them are lost";
  if (csv_->truncateError() != 0) {
    text += "; cutting the torn last row off failed too (" + errnoText(csv_->truncateError()) +
            "): the file ends in a partial row";
  } else {
    text += "; the file ends at a whole row";
  }
  return text;
}

RunResult runLoop(ScenarioRun& run, const LoopHooks& hooks) {
  hal::JointsController& board = run.board();
  try {
    if (board.configure() != hal::HalStatus::kOk || board.activate() != hal::HalStatus::kOk) {
      throw BoardError("the JointsController could not be configured and activated");
    }
    run.start();
    for (;;) {
      const bool more = run.tick();  // false after the last tick, which still ran
      if (run.interrupted()) break;  // stopped before this tick: nothing ran
      if (hooks.after_tick && !hooks.after_tick(run)) break;
      if (!more) break;
    }
    run.endTicks();
  } catch (...) {
    // The seam does not throw, but a deactivate() that did must not replace the error that
    // is on its way out.
    try {
      board.deactivate();
    } catch (...) {
    }
    throw;
  }
  // One drives-off command: the board falls back to drives off, brakes on. Its status is not
  // the run's verdict (the ticks are over; a lost command is covered by the board's own
  // watchdog).
  board.deactivate();
  if (hooks.after_ticks) hooks.after_ticks(run);
  return run.finish();
}

RunResult runScenario(const Scenario& sc, hal::JointsController& board, PlantSide* plant,
                      const RunOptions& options) {
  if (options.mirror && options.mirror->inner() != &board) {
    options.mirror->setInner(board);  // the mirror forwards to the board (issue 18)
    ScenarioRun run(sc, *options.mirror, plant, options);
    return runLoop(run);
  }
  ScenarioRun run(sc, board, plant, options);
  return runLoop(run);
}

RunResult runScenario(const Scenario& sc, const RunOptions& options) {
  sim::installMujocoWarningHandler();  // no MUJOCO_LOG.TXT in the working directory
  const int warnings_before = sim::mujocoWarningsSeen();
  sim::Plant plant = makeScenePlant(sc);         // with the obstacles of world events, if any
  sim::TissueContact tissue(plant, sc.patient);  // the probe on the patient's skin
  sim::SimJointsController board(plant, *sc.model, sc.firmware, sc.plant, sc.seed);
  board.reset(sc.q0, sc.initial != InitialCondition::kPowerOff);
  SilenceableBoard link(board);
  SimPlantSide side(board, link, tissue, warnings_before);
  // The ultrasound image (sim/ultrasound.hpp): log columns at imaging.log_rate when the
  // scenario turns imaging on; a still picture for `remedi snapshot --ultrasound`.
  std::unique_ptr<sim::UltrasoundImager> imager;
  const bool us_still = options.snapshot && !options.snapshot->ultrasound_path.empty();
  if (sc.patient.imaging.enabled || us_still) {
    imager = std::make_unique<sim::UltrasoundImager>(sim::makeImager(plant, sc.patient, sc.seed));
  }
  if (sc.patient.imaging.enabled) {
    side.enableImaging(
        imager.get(),
        static_cast<int>(std::lround(1.0 / (sc.patient.imaging.log_rate * kTickSeconds))));
  }
  if (!options.video && !options.snapshot) return runScenario(sc, link, &side, options);

  // With pictures: they only read the plant, after each tick (the log does not change).
  const std::string method = sc.master.enabled ? toString(sc.master.setpoint.method) : "";
  std::unique_ptr<VideoRecorder> video;
  std::unique_ptr<sim::Renderer> still;
  if (options.video) video = std::make_unique<VideoRecorder>(plant, *options.video, method);
  // The ultrasound image, picture in picture: formed on the run's thread from the plant the
  // frame shows, into the frame's slot, and drawn in by the encoder thread.
  std::array<std::unique_ptr<sim::UltrasoundImager>, 2> pip;
  if (video && sc.patient.imaging.enabled) {
    for (auto& im : pip) {
      im = std::make_unique<sim::UltrasoundImager>(sim::makeImager(plant, sc.patient, sc.seed));
    }
    video->setCapture([&](int slot) {
      pip[static_cast<std::size_t>(slot)]->form(sim::scanState(plant, tissue));
    });
    video->setCompositor([&](int slot, double, unsigned char* rgb, int width, int height) {
      sim::compositeUltrasound(*pip[static_cast<std::size_t>(slot)], rgb, width, height);
    });
  }
  if (options.snapshot && !options.snapshot->path.empty()) {
    still = std::make_unique<sim::Renderer>(plant.model(), options.snapshot->width,
                                            options.snapshot->height);
    still->setCamera(options.snapshot->camera);
  }
  // The run sees the caller's stop flag itself (RunOptions::stop): an interrupted run with
  // pictures is marked interrupted like one without.
  hal::JointsController* board_seen = &link;
  if (options.mirror) {
    options.mirror->setInner(link);  // the mirror forwards to the board (issue 18)
    board_seen = options.mirror;
  }
  ScenarioRun run(sc, *board_seen, &side, options);
  sim::OverlayInfo overlay;
  overlay.orientation_method = method;
  LoopHooks hooks;
  hooks.after_tick = [&](ScenarioRun& r) {
    const LogRow& row = r.lastRow();
    VideoTick vt;
    vt.t = row.v[col::kT];
    vt.state = row.state;
    vt.fc_S0 = Vector3d(row.v[col::kFc], row.v[col::kFc + 1], row.v[col::kFc + 2]);
    vt.pedal = row.v[col::kPedal] == 1.0;
    vt.coupled = row.v[col::kCoupled] == 1.0;
    vt.fault = row.fault.data();
    if (video) video->onTick(vt);  // a dead ffmpeg stops the video, not the run
    if (options.snapshot && vt.t + 1e-9 >= options.snapshot->at) {
      if (still) {
        fillOverlay(vt, overlay);
        still->render(plant.model(), plant.data(), &overlay);
        sim::writePng(options.snapshot->path, still->rgb(), still->width(), still->height());
        still.reset();
      }
      if (us_still) {
        imager->form(sim::scanState(plant, tissue));
        sim::writeUltrasoundPng(options.snapshot->ultrasound_path, *imager);
      }
      return false;  // the snapshot's instant: the run ends here
    }
    return true;
  };
  hooks.after_ticks = [&](ScenarioRun& r) {
    if (!video) return;
    video->close();
    r.setVideoResult(video->result());
  };
  return runLoop(run, hooks);
}

}  // namespace remedi::scenarios
