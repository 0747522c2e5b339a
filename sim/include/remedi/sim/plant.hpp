// The MuJoCo plant: the arm, its F/T sensor and probe, the bed and the patient, stepped
// at 1 ms. This class owns mjModel/mjData and is the only place that names MuJoCo
// joints, actuators, sites and sensors; everything above it sees Eigen types in S0.
#pragma once

#include <array>
#include <memory>
#include <stdexcept>
#include <string>

#include <mujoco/mujoco.h>

#include "remedi/controller/types.hpp"
#include "remedi/sim/contact_gate.hpp"

namespace remedi::sim {

/// Thrown when the scene cannot be loaded or lacks a required element.
class PlantError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A raw reading of the F/T sensor as MuJoCo's force/torque sensors give it: the wrench that
/// the sensor (parent side) exerts on the tool below it, expressed in the sensor's measuring
/// frame, torque about that frame's origin. At rest in free space it is minus the tool's
/// weight (measured on this MuJoCo 2.2.2 build; tests/sim/test_plant.cpp checks it).
struct FtSample {
  Vector3d force_ft = Vector3d::Zero();   ///< [N]
  Vector3d torque_ft = Vector3d::Zero();  ///< [N m], about the frame's origin
};

class Plant;
class StaticPoseCache;  // plant.cpp
class FtSensorPath;     // plant.cpp

/// Something that applies forces computed from the current state before each step (the
/// tissue contact). Called between mj_step1 and mj_step2, so positions and velocities are
/// those of the step being taken.
class StepHook {
 public:
  virtual ~StepHook() = default;
  virtual void beforeStep(Plant& plant) = 0;
};

class Plant {
 public:
  /// Loads an MJCF file. Throws PlantError naming the path and MuJoCo's message.
  explicit Plant(const std::string& scene_path);
  /// Loads MJCF text (tests); `source` names it in errors.
  static Plant fromXmlString(const std::string& mjcf, const std::string& source = "inline.xml");

  Plant(Plant&& other) noexcept;
  Plant& operator=(Plant&&) = delete;
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;
  ~Plant();

  /// Puts the arm at q [rad] at rest, time 0, and recomputes all derived quantities.
  void reset(const Vector7d& q);
  /// Joint torques [N m] applied through the motors for the next steps (clamped by MuJoCo to
  /// the actuators' ctrlrange).
  void setJointTorque(const Vector7d& tau);
  /// The torque range [N m] that each joint's motor can apply, from the MJCF: its ctrlrange
  /// (ctrllimited) intersected with its forcerange (forcelimited), -inf/+inf where neither
  /// limits it. The motors are direct-drive torque actuators (gear 1, gain 1: a control of
  /// 1 is 1 N m; the loader refuses others), so this is what setJointTorque() can apply.
  const Vector7d& jointTorqueLower() const { return tau_lower_; }
  const Vector7d& jointTorqueUpper() const { return tau_upper_; }
  /// Advances the simulation by one timestep (1 ms).
  void step();
  /// Replaces the mass properties of body `body` (an id(mjOBJ_BODY, ...), not the world):
  /// mass [kg], centre of mass in the body frame [m] (body_ipos) and principal moments of
  /// inertia about it [kg m^2] (body_inertia, along the MJCF's principal axes body_iquat,
  /// which are kept). Throws std::invalid_argument, the model unchanged, unless the mass and
  /// moments are finite and > 0, the moments satisfy the triangle inequality (A + B >= C, as
  /// MuJoCo's compiler requires) and the centre of mass is finite. The next step() uses them:
  /// MuJoCo computes the composite inertias, gravity and the F/T sensor's reading from these
  /// arrays at every step. The subtree masses (body_subtreemass, which MuJoCo's compiler sums
  /// and mj_comPos divides by) are summed again the compiler's way. mj_setConst is not
  /// called: the constraint scales it derives from the inertia at qpos0 (body_invweight0,
  /// dof_invweight0: how soft the joints' dry friction, the brakes, the joint limits and the
  /// contacts are) keep the scene's values, as tuned for the MJCF's probe. Calling it would
  /// change the physics after a tool change (measured on scenarios/tool_change.yaml: joint
  /// torques differ by up to 2.4 N m from the run without it).
  /// Allocation-free when the values are valid (a scenario's tool event, inside the tick).
  void setBodyInertia(int body, double mass, const Vector3d& com_body, const Vector3d& inertia);
  /// Sets the semi-axes [m] of an ellipsoid geom (the skin, which breathes) and its bounding
  /// sphere's radius (geom_rbound, the largest semi-axis, which the collision broad phase
  /// reads), as MuJoCo's compiler would have set both. Throws std::invalid_argument, the model
  /// unchanged, for a geom that is not an ellipsoid or semi-axes that are not finite and > 0.
  /// Allocation-free when the values are valid (it runs inside every step).
  void setEllipsoidSize(int geom, const Vector3d& semi_axes);
  /// Installs (or with nullptr removes) the hook called inside every step.
  void setStepHook(StepHook* hook) { hook_ = hook; }
  /// Engages or releases joint i's brake: while engaged the joint's dry friction becomes
  /// `holding_torque` [N m], through a friction constraint made stiff (kBrakeSolref,
  /// kBrakeSolimp) so that a load below the holding torque does not creep through it;
  /// released restores the MJCF's harmonic-gear friction and its constraint parameters.
  /// `slipping`: a failed brake (issue 15): its holding torque only, with the MJCF's soft
  /// friction constraint, so the joint creeps under any load above it.
  void setBrake(int joint, bool engaged, double holding_torque, bool slipping = false);
  /// A sound brake's friction constraint: time constant 2 ms (two steps, the stiffest
  /// MuJoCo integrates stably), damping ratio 1, impedance 0.99 at any violation.
  static constexpr std::array<double, 2> kBrakeSolref = {0.002, 1.0};
  static constexpr std::array<double, 5> kBrakeSolimp = {0.999, 0.999, 0.001, 0.5, 2.0};

  /// Scales joint i's friction in the plant (issue 18's `world` friction event): its dry
  /// friction (dof_frictionloss) and viscous damping (dof_damping) become `scale` times the
  /// MJCF's, now while its brake is released and on every release after. Allocation-free.
  void setFrictionScale(int joint, double scale);
  /// The MJCF's dry friction [N m] and damping [N m s/rad] of joint i, times its scale.
  double jointFrictionLoss(int joint) const {
    return frictionloss_[joint] * friction_scale_[joint];
  }
  double jointDamping(int joint) const { return damping_[joint] * friction_scale_[joint]; }
  /// Moves a geom of the world body to `pos_S0` [m] (an obstacle appearing). The collision
  /// gate sees the change (ContactGate::staticsUnchanged) and renews its bound. Allocation-free.
  void placeWorldGeom(int geom, const Vector3d& pos_S0);

  double time() const { return data_->time; }               ///< [s]
  double timestep() const { return model_->opt.timestep; }  ///< [s]
  Vector7d q() const;                                       ///< [rad]
  Vector7d dq() const;                                      ///< [rad/s]

  /// Poses in S0 (= MuJoCo's world frame) of the flange, the F/T frame and the tip P.
  Isometry3d X_S0_flange() const { return sitePose(site_flange_); }
  Isometry3d X_S0_ft() const { return sitePose(site_ft_); }
  Isometry3d X_S0_P() const { return sitePose(site_tip_); }
  /// The F/T sensor's ideal reading (no noise, no bias).
  FtSample ftSample() const;
  /// Jacobian of the tip site in S0, [linear; angular], from mj_jacSite.
  Matrix67d tipJacobian() const;
  /// Joint torques that hold the arm at q against gravity: qfrc_bias at zero velocity,
  /// computed on a scratch mjData (the simulation is untouched).
  Vector7d gravityTorque(const Vector7d& q) const;

  /// MuJoCo warnings raised so far in this plant's mjData (all kinds added up).
  int warningCount() const;
  /// A readable list of the warnings raised, empty when there are none.
  std::string warningSummary() const;

  /// The collision stage's gate (contact_gate.hpp): its counters.
  const ContactGate& contactGate() const { return *gate_; }

  const mjModel* model() const { return model_; }
  mjData* data() { return data_; }
  const mjData* data() const { return data_; }
  /// Index of a named MuJoCo object; throws PlantError when it is missing.
  int id(mjtObj type, const std::string& name) const;

 private:
  Plant(mjModel* model, const std::string& source);
  Isometry3d sitePose(int site) const;
  void resolveMotor(int joint_index, int joint);  // tau_lower_/tau_upper_, or PlantError

  mjModel* model_ = nullptr;
  mjData* data_ = nullptr;
  mutable mjData* scratch_ = nullptr;  // for gravityTorque(), made by its first call
  StepHook* hook_ = nullptr;
  std::unique_ptr<ContactGate> gate_;  // skips the collision stage where nothing can touch
  // mj_kinematics without recomputing the poses of what is welded to the world (plant.cpp)
  std::unique_ptr<StaticPoseCache> kinematics_;
  // mj_sensorAcc for the F/T sensor without every other body's rnePostConstraint (plant.cpp)
  std::unique_ptr<FtSensorPath> ft_;
  std::string source_;
  std::array<int, kNumJoints> qpos_adr_{};
  std::array<int, kNumJoints> dof_adr_{};
  std::array<int, kNumJoints> actuator_{};
  Vector7d tau_lower_ = Vector7d::Zero(), tau_upper_ = Vector7d::Zero();  // [N m]
  int site_flange_ = -1, site_ft_ = -1, site_tip_ = -1;
  std::array<double, kNumJoints> frictionloss_{};  // MJCF values, restored on brake release
  std::array<double, kNumJoints> damping_{};
  std::array<std::array<double, 2>, kNumJoints> solref_{};  // MJCF frictionloss solref
  std::array<std::array<double, 5>, kNumJoints> solimp_{};  // and solimp
  std::array<double, kNumJoints> friction_scale_ = {1, 1, 1, 1, 1, 1, 1};
  std::array<bool, kNumJoints> brake_engaged_{};
  int sensor_force_adr_ = -1, sensor_torque_adr_ = -1;
};

/// Installs (once per process) a MuJoCo warning handler that counts warnings and prints
/// them to stderr instead of appending to MUJOCO_LOG.TXT in the working directory.
/// It also gives MuJoCo an allocator that keeps its large freed blocks (an mjData's buffer
/// and stack) for the next mjData, whose pages are then already mapped.
void installMujocoWarningHandler();
/// Warnings that went through that handler since the process started.
int mujocoWarningsSeen();
/// The last message seen by the handler.
std::string lastMujocoWarning();
/// Copies the text of warning `number` (1 = the process's first; mujocoWarningsSeen() the
/// latest) into `out`, NUL-terminated and truncated to `size`; false when that warning is no
/// longer kept (only the last few are). Allocation-free: a run calls it inside its tick to
/// report a divergence.
bool copyMujocoWarning(int number, char* out, std::size_t size);

}  // namespace remedi::sim
