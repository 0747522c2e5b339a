// The PC side of a run with pc_side: arm_manager: the ArmController (decision maker,
// monitoring, trajectory generators, homing, hand lead, tool change, and setpoint -> 40 N cap
// -> admittance -> IK) between the board's state and its command, as on the real PC. Per
// tick: read -> hal::toArmFeedback -> ArmController::step -> hal::toJointsCommand -> write.
// The timeline's RCCS commands, Cartesian references, admittance and feature events reach
// the controller through it. Allocation-free per tick (events included).
#pragma once

#include <array>
#include <cstdint>

#include "remedi/controller/arm_controller.hpp"
#include "remedi/controller/kinematics.hpp"
#include "remedi/hal/joints_controller.hpp"
#include "remedi/scenarios/log.hpp"
#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/teleop.hpp"

#include <memory>

namespace remedi::scenarios {

class ArmDriver {
 public:
  /// Builds the controller from sc.controller (merged models/controller.yaml). The
  /// decision maker starts in Startup; the first fresh state starts it in
  /// sc.initial_state (ArmController::startIn) unless that is Startup.
  explicit ArmDriver(const Scenario& sc);
  /// With `remote` (not owned), the master messages come from the doctor's station over
  /// the network (remedi run --master-listen) instead of the simulated doctor.
  ArmDriver(const Scenario& sc, hal::mlink::MasterLinkArm* remote);

  // Events at tick k, after that tick's state was read.
  void apply(const RccsEvent& e) { arm_.command(e.command); }
  /// The reference moves from the current one (the last one the scenario set, else the
  /// controller's x_d while it has one, else the measured tip pose) to the event's target.
  void apply(const ReferenceEvent& e, std::int64_t k, const hal::JointsState& state);
  void apply(const AdmittanceEvent& e);
  void apply(const FeaturesEvent& e);
  /// The new tool's mass parameters for TOOL_CHANGE_DONE (only when e.declare).
  void apply(const ToolEvent& e);
  /// The master link is down until time `until` [s] (LinkEvent).
  void linkOutage(double until) {
    if (teleop_) teleop_->linkOutage(until);
  }
  /// The haptic device's position encoder jumps by step [m] (M0) from now on (FaultEvent).
  void hapticJump(const Vector3d& step_M0) {
    if (teleop_) teleop_->hapticJump(step_M0);
  }

  /// This tick's command from the state just read and what read() returned.
  void command(std::int64_t k, const hal::JointsState& state, hal::HalStatus status,
               hal::JointsCommand& cmd);

  /// The log's state column: stateName() of the decision maker's state.
  const char* stateName() const { return remedi::stateName(arm_.outputs().state); }
  /// The log's fault column: formatFault() of the latched fault, "" when none.
  const char* faultText() const { return fault_text_.data(); }
  const ArmOutputs& outputs() const { return arm_.outputs(); }
  const ArmController& controller() const { return arm_; }
  /// The doctor's side, when the scenario has a `master:` section.
  const TeleopDriver* teleop() const { return teleop_.get(); }
  /// The reference the scenario commands at tick k; false before any reference event.
  bool reference(std::int64_t k, Vector3d& x_d, Matrix3d& R_d) const;

 private:
  const Scenario& sc_;
  ArmController arm_;
  std::unique_ptr<TeleopDriver> teleop_;
  AdmittanceParams admittance_;
  std::uint8_t features_ = features::kDefault;
  ArmFeedback fb_;
  KinematicsData kin_;
  bool started_ = false;

  // The reference: x(k) = x0 + (x1 - x0) s, R(k) = Exp(s phi) R0, s the quintic of
  // (k - k0) / ticks (1 from k0 on for a step).
  bool ref_active_ = false;
  std::int64_t ref_k0_ = 0, ref_ticks_ = 0;
  Vector3d x0_ = Vector3d::Zero(), x1_ = Vector3d::Zero();
  Matrix3d R0_ = Matrix3d::Identity();
  Vector3d phi_S0_ = Vector3d::Zero();  // rotation from R0 to R1, in S0 [rad]

  FaultCode fault_code_ = FaultCode::kNone;
  int fault_joint_ = -1;
  std::array<char, kFaultTextSize> fault_text_{};
};

}  // namespace remedi::scenarios
