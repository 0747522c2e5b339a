// The shadow twin (issue 18): the plant model running beside a working arm on the commands
// and states its mirror sends (hal/mirror.hpp), predicting each tick from the last measured
// one and comparing prediction with measurement. docs/shadow.md has the method, the gains
// and where the thresholds come from. The shadow only reports: nothing here commands an arm.
//
// One observer step per mirrored tick (Shadow::onTick):
//  - the MuJoCo plant of the believed scene is put at the observer's state (q, v) of tick k
//    and stepped 1 ms, driven by the torque the drives applied in that period (the measured
//    demand tau_d through the drives' current-loop lag), the external wrench the F/T sensor
//    measured on the probe (an input, never a residual there, so contact with the patient or
//    the assistant's hand explains itself) and the observer's disturbance estimate d;
//  - the innovation e = q_s(k+1) - q_pred corrects (q, v, d): q += l0 e, v += l1 e / dt,
//    d += l2 (M + h D) e / dt^2, the gains placing the error dynamics' three poles at
//    exp(-omega dt) (observerGains). d is the external joint torque the model misses (the
//    disturbance-observer form of De Luca's momentum residual, driven by the encoder angles
//    instead of the board's velocity estimate);
//  - an encoder step shows as a jump of the innovation in one tick, which no torque makes;
//  - the F/T residual (free space) is the measured wrench minus the shadow's own tare minus
//    the model's reading;
//  - the firmware twin (firmware_twin.hpp) runs the board's JointFirmware on the mirrored
//    command and the measured angles: the measured demand tau_d minus its prediction is the
//    firmware residual (a wrong gain, another firmware, an unexpected saturation).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "remedi/controller/joint_firmware.hpp"
#include "remedi/controller/robot_model.hpp"
#include "remedi/controller/types.hpp"
#include "remedi/hal/mirror.hpp"
#include "remedi/sim/plant_params.hpp"

namespace remedi::sim {
class Plant;
}

namespace remedi::shadow {

class FirmwareTwin;

/// Gains and thresholds (docs/shadow.md says where each number comes from).
struct ShadowParams {
  /// The observer's bandwidth [rad/s]: its error dynamics' three poles at exp(-omega dt).
  double omega = 150.0;
  int settle_ticks = 100;  ///< after a (re)start of observation no alarm for this long [ticks]
  int tare_ticks = 200;    ///< F/T bias: the mean residual over this many free ticks [ticks]
  /// ... in a row, each within this of the model (a larger one is a contact, not a bias) [N]
  double tare_max_force = 3.0;
  double tare_spread = 0.5;  ///< ... and the window's force within this on each axis [N]
  /// collision: |r_j| above this on >= 2 joints, or above 3x it on one, for
  /// `collision_ticks` ticks in a row [N m]
  std::array<double, kNumJoints> collision_torque{1.8, 0.9, 1.3, 0.35, 0.1, 0.1, 0.05};
  int collision_ticks = 3;
  /// A joint "takes part" in a collision (the link attributed is the most distal one) when
  /// its |r_j| exceeds this fraction of its threshold.
  double collision_part = 0.5;
  /// encoder: a position residual doublet (+d then about -d) above this [counts]
  double encoder_counts = 3.0;
  /// ... from an innovation below this fraction of the threshold the tick before [-]
  double encoder_quiet = 0.5;
  /// friction: the mean of r_j sign(dq_j) over moving ticks (|dq_j| > friction_velocity),
  /// an exponential average with `friction_tau` of motion, above this [N m]
  std::array<double, kNumJoints> friction_torque{0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1};
  double friction_velocity = 0.02;  ///< [rad/s]
  double friction_tau = 0.3;        ///< [s] of motion
  int friction_min_ticks = 300;     ///< moving ticks since the observation began [ticks]
  /// payload: a sustained, vertical F/T residual force in free space (supporting a weight)
  double payload_force = 1.5;     ///< [N] (0.15 kg)
  double payload_vertical = 0.9;  ///< its upward component / its magnitude [-]
  double payload_tau = 0.05;      ///< its exponential filter [s]
  int payload_ticks = 150;        ///< held this long [ticks]
  /// contact: an F/T residual above this that is not a weight [N]
  double contact_force = 1.5;
  /// drive: |measured tau_d - the firmware twin's prediction| above this on a joint, for
  /// `drive_ticks` compared periods in a row [N m]
  std::array<double, kNumJoints> drive_torque{1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3};
  int drive_ticks = 3;
  /// An alarm of a kind and joint is raised again only after its residual stayed below
  /// half its threshold for this long [ticks].
  int rearm_ticks = 500;
};

struct Alarm {
  double t = 0.0;  ///< run time [s]
  std::uint64_t tick = 0;
  std::string kind;  ///< collision, payload, friction, encoder, drive
  int joint = 0;     ///< 1-based, 0 = none
  int link = 0;      ///< 1-based, 0 = none
  double residual = 0.0;
  double threshold = 0.0;
  std::string unit;
  double estimate = 0.0;  ///< payload: mass [kg]; encoder: slip [counts]
};

struct Resync {
  double t = 0.0;
  std::uint64_t tick = 0;
  std::string reason;  ///< start, late_start, lost, new_run
  std::uint64_t lost = 0;
};

/// What one tick gave (a residuals.csv row).
struct Residuals {
  std::uint64_t tick = 0;
  double t = 0.0;
  int mode = 0;  ///< 0 not observed (homing, drives off, brakes), 1 settling, 2 observing
  bool contact = false;
  bool hand_lead = false;
  Vector7d e_q = Vector7d::Zero();     ///< position residual [rad]
  Vector7d e_dq = Vector7d::Zero();    ///< velocity residual [rad/s]
  Vector7d r = Vector7d::Zero();       ///< external joint torque estimate [N m]
  Vector7d fric = Vector7d::Zero();    ///< mean r_j sign(dq_j) over motion [N m]
  Vector3d e_f_S0 = Vector3d::Zero();  ///< F/T force residual in S0 [N] (nan in contact)
  /// Firmware residual: measured tau_d - the firmware twin's demand [N m] (nan when the twin
  /// is not in sync: not observed, or the period it synchronised on)
  Vector7d tau_fw = Vector7d::Zero();
};

/// The shadow's model: the scene, the hardware parameters, the RCCS hand-lead periods.
struct ShadowConfig {
  std::string scene_path;
  sim::PlantParams plant;
  ShadowParams params;
  /// [from, to) run-time intervals [s] in which the assistant leads the arm by hand (the
  /// central system's HAND_LEAD command until its next one): the F/T then measures a hand.
  std::vector<std::pair<double, double>> hand_lead;
  /// A declared tool change: from run time `t` on (the TOOL_CHANGE_DONE that applies it, as
  /// the controller does) the model's probe has this mass [kg] and centre of mass (F/T
  /// frame) [m]. Undeclared ones (`declare: false`) are not here: nobody was told.
  struct Tool {
    double t = 0.0;
    double mass = 0.0;
    Vector3d com_ft = Vector3d::Zero();
  };
  std::vector<Tool> tools;  ///< in time order
  /// The board's robot model (its gravity compensation) and firmware parameters, for the
  /// firmware twin; no twin without a model.
  std::shared_ptr<const RobotModel> model;
  FirmwareParams firmware;
};

/// The observer's gains on (e, e / dt, M e / dt^2) for a triple pole at exp(-omega dt).
std::array<double, 3> observerGains(double omega, double dt);

class Shadow {
 public:
  explicit Shadow(const ShadowConfig& config);
  ~Shadow();
  Shadow(const Shadow&) = delete;
  Shadow& operator=(const Shadow&) = delete;

  void onStart(const hal::mirror::StartInfo& start);
  /// One mirrored tick. `out` gets its residuals. Alarms and resyncs are appended to the
  /// lists below (the only allocation, when something happens). False: a duplicate or a
  /// late (reordered) datagram, ignored.
  bool onTick(const hal::mirror::TickInfo& tick, Residuals& out);

  const std::vector<Alarm>& alarms() const { return alarms_; }
  const std::vector<Resync>& resyncs() const { return resyncs_; }
  std::uint64_t ticksReceived() const { return received_; }
  std::uint64_t ticksObserved() const { return observed_; }
  std::uint64_t lostTotal() const { return lost_total_; }
  std::uint64_t alarmCount() const { return alarm_count_; }
  std::uint64_t resyncCount() const { return resync_count_; }
  bool haveStart() const { return have_start_; }
  const hal::mirror::StartInfo& start() const { return start_; }
  bool tared() const { return tared_; }
  const Vector6d& ftBias() const { return bias_; }
  /// Largest |residual| while observing (after settling), per joint: for the calibration.
  const Vector7d& maxAbsR() const { return max_r_; }
  const Vector7d& maxAbsEqCounts() const { return max_eq_counts_; }
  const Vector7d& maxAbsFric() const { return max_fric_; }
  double maxPayloadForce() const { return max_payload_f_; }
  /// Largest |firmware residual| per joint over the compared periods [N m].
  const Vector7d& maxAbsTauFw() const { return max_fw_; }
  /// Periods whose demand the firmware twin predicted; times it synchronised.
  std::uint64_t firmwareCompared() const { return fw_compared_; }
  std::uint64_t firmwareSyncs() const;
  bool hasFirmwareTwin() const { return twin_ != nullptr; }
  const ShadowConfig& config() const { return config_; }

 private:
  void restartObservation();
  void resync(const hal::mirror::TickInfo& tick, const char* reason, std::uint64_t lost);
  bool handLead(double t) const;
  void setModelTool(double mass, const Vector3d& com_ft);  // the probe body's mass properties
  void raise(const hal::mirror::TickInfo& tick, const char* kind, int joint, int link,
             double residual, double threshold, const char* unit, double estimate);
  void rearm(int kind, int joint, bool below);
  int attributeLink() const;
  void checkFirmware(const hal::mirror::TickInfo& tick, Residuals& out);
  static constexpr std::size_t kMaxListed = 1000;  // alarms and resyncs kept in the lists

  ShadowConfig config_;
  std::unique_ptr<sim::Plant> plant_;
  std::unique_ptr<FirmwareTwin> twin_;
  std::uint64_t fw_compared_ = 0;
  std::array<int, kNumJoints> drive_count_{};
  Vector7d max_fw_ = Vector7d::Zero();
  std::array<int, kNumJoints> qadr_{}, dadr_{};
  int probe_body_ = -1, ft_site_ = -1;
  double probe_mass0_ = 0.0;  // the MJCF probe's mass [kg]
  Vector3d probe_com0_ = Vector3d::Zero(), probe_inertia0_ = Vector3d::Zero();
  std::size_t next_tool_ = 0;  // the first of config_.tools not applied yet
  hal::mirror::StartInfo start_;
  bool have_start_ = false;
  std::uint64_t alarm_count_ = 0, resync_count_ = 0;
  std::vector<double> vec_nv_, out_nv_;
  std::array<double, kNumJoints> cpr_{};

  bool have_prev_ = false;
  hal::mirror::TickInfo prev_;
  Vector7d q_hat_ = Vector7d::Zero(), v_hat_ = Vector7d::Zero();
  std::array<double, 3> gain_{};
  Vector7d e_last_ = Vector7d::Zero();
  Vector3d tare_min_ = Vector3d::Zero(), tare_max_ = Vector3d::Zero();
  bool was_settled_ = false;
  Vector7d tau_current_ = Vector7d::Zero();
  Vector7d r_ = Vector7d::Zero();
  Vector7d fric_ = Vector7d::Zero();
  std::array<int, kNumJoints> moving_ticks_{};
  std::array<std::uint16_t, kNumJoints> brake_model_{};
  std::int64_t observing_ticks_ = -1;  // ticks since the observation (re)started, -1 none
  // F/T
  bool tared_ = false;
  int tare_n_ = 0;
  Vector6d tare_sum_ = Vector6d::Zero();
  Vector6d bias_ = Vector6d::Zero();
  Vector6d ft_free_prev_ = Vector6d::Zero();  // the model's free-space reading, sensor frame
  bool have_ft_free_ = false;
  Vector3d payload_filt_ = Vector3d::Zero();
  int payload_hold_ = 0;
  // alarms
  int collision_count_ = 0;
  std::int64_t encoder_quiet_until_ = 0;  // observing tick before which no collision alarm
  std::array<std::array<int, kNumJoints + 1>, 5> quiet_{};  // per kind, joint: ticks below
  std::array<std::array<bool, kNumJoints + 1>, 5> latched_{};
  std::vector<Alarm> alarms_;
  std::vector<Resync> resyncs_;
  std::uint64_t run_id_ = 0;
  bool have_run_ = false;
  std::uint64_t received_ = 0, observed_ = 0, lost_total_ = 0;
  Vector7d max_r_ = Vector7d::Zero(), max_eq_counts_ = Vector7d::Zero(),
           max_fric_ = Vector7d::Zero();
  double max_payload_f_ = 0.0;
};

}  // namespace remedi::shadow
