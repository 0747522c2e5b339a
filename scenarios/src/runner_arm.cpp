#include "remedi/scenarios/runner_arm.hpp"

#include <algorithm>
#include <cmath>

#include "remedi/controller/admittance.hpp"
#include "remedi/controller/joint_trajectory.hpp"
#include "remedi/hal/arm_bridge.hpp"

namespace remedi::scenarios {
namespace {

void setIfGiven(double value, double& target) {
  if (!std::isnan(value)) target = value;
}

}  // namespace

ArmDriver::ArmDriver(const Scenario& sc) : ArmDriver(sc, nullptr) {}

ArmDriver::ArmDriver(const Scenario& sc, hal::mlink::MasterLinkArm* remote)
    : sc_(sc), arm_(*sc.model, sc.controller), admittance_(sc.controller.admittance) {
  arm_.setFeatures(features_);
  if (sc.master.enabled) {
    // The doctor's side and the network: simulated, or a station over the master link.
    teleop_ = std::make_unique<TeleopDriver>(sc.master, remote);
    arm_.enableTeleoperation(teleopSlaveParams(sc.master));  // the PC's
  }
}

bool ArmDriver::reference(std::int64_t k, Vector3d& x_d, Matrix3d& R_d) const {
  if (!ref_active_) return false;
  double s = 1.0;
  if (ref_ticks_ > 0) {
    const double tau =
        std::clamp(static_cast<double>(k - ref_k0_) / static_cast<double>(ref_ticks_), 0.0, 1.0);
    s = quintic(tau);  // rest to rest
  }
  x_d = x0_ + (x1_ - x0_) * s;
  R_d = rotationFromVector(phi_S0_ * s) * R0_;
  return true;
}

void ArmDriver::apply(const ReferenceEvent& e, std::int64_t k, const hal::JointsState& state) {
  // Where the reference is now.
  Vector3d x0;
  Matrix3d R0;
  if (!reference(k, x0, R0)) {
    const ArmOutputs& out = arm_.outputs();
    if (out.reference_valid && out.x_d.allFinite()) {
      x0 = out.x_d;
      R0 = out.R_d;
    } else {
      forwardKinematics(*sc_.model, state.q_s, kin_);
      x0 = kin_.X_S0_P.translation();
      R0 = kin_.X_S0_P.linear();
    }
  }
  using P = ReferenceEvent::Position;
  using R = ReferenceEvent::Rotation;
  x0_ = x0;
  R0_ = R0;
  x1_ = e.position_mode == P::kAbsolute ? e.position
        : e.position_mode == P::kOffset ? Vector3d(x0 + e.position)
                                        : x0;
  switch (e.rotation_mode) {
    case R::kKeep:
      phi_S0_.setZero();
      break;
    case R::kRelative:  // about the probe's own axes: R1 = R0 Exp(r) = Exp(R0 r) R0
      phi_S0_ = R0 * e.rotation;
      break;
    case R::kAbsolute:
      phi_S0_ = orientationError(e.orientation.toRotationMatrix(), R0);
      break;
  }
  ref_k0_ = k;
  ref_ticks_ = std::llround(e.duration_s / kTickSeconds);
  ref_active_ = true;
}

void ArmDriver::apply(const AdmittanceEvent& e) {
  if (e.enabled >= 0) arm_.setAdmittanceEnabled(e.enabled > 0);
  AdmittanceParams p = admittance_;
  setIfGiven(e.mass, p.mass);
  setIfGiven(e.damping, p.damping);
  setIfGiven(e.stiffness, p.stiffness);
  setIfGiven(e.inertia_o, p.inertia_o);
  setIfGiven(e.damping_o, p.damping_o);
  setIfGiven(e.stiffness_o, p.stiffness_o);
  if (p.mass != admittance_.mass || p.damping != admittance_.damping ||
      p.stiffness != admittance_.stiffness || p.inertia_o != admittance_.inertia_o ||
      p.damping_o != admittance_.damping_o || p.stiffness_o != admittance_.stiffness_o) {
    admittance_ = p;  // every value > 0 (checked when the scenario was read): never throws
    arm_.setAdmittanceParams(admittance_);
  }
}

void ArmDriver::apply(const FeaturesEvent& e) {
  auto set = [this](std::int8_t flag, std::uint8_t bit) {
    if (flag > 0) features_ = static_cast<std::uint8_t>(features_ | bit);
    if (flag == 0) features_ = static_cast<std::uint8_t>(features_ & ~bit);
  };
  set(e.friction_compensation, features::kFrictionCompensation);
  set(e.gravity_compensation, features::kGravityCompensation);
  arm_.setFeatures(features_);
}

void ArmDriver::apply(const ToolEvent& e) {
  if (!e.declare) return;
  BodyInertia tool = sc_.model->toolBelowFt();
  // The new probe's inertia: the old one's shape scaled by mass (the F/T processing uses only
  // mass and centre of mass).
  const double scale = tool.mass > 0.0 ? e.mass / tool.mass : 1.0;
  tool.inertia_com *= scale;
  tool.mass = e.mass;
  tool.com = e.com;
  arm_.setNextTool(tool);
}

void ArmDriver::command(std::int64_t k, const hal::JointsState& state, hal::HalStatus status,
                        hal::JointsCommand& cmd) {
  hal::toArmFeedback(state, status, fb_);
  if (!started_ && fb_.fresh) {
    if (sc_.initial_state != ArmState::kStartup) arm_.startIn(sc_.initial_state, fb_);
    started_ = true;
  }
  Vector3d x_d;
  Matrix3d R_d;
  if (reference(k, x_d, R_d)) arm_.setReference(x_d, R_d);
  const double t = static_cast<double>(k) * kTickSeconds;
  // With a master, the doctor's side and the network around the PC's step.
  const ArmOutputs& out = teleop_ ? teleop_->step(t, fb_, arm_) : arm_.step(t, fb_);
  hal::toJointsCommand(out, cmd.sequence, cmd);
  if (out.fault.code != fault_code_ || out.fault.joint != fault_joint_) {
    fault_code_ = out.fault.code;
    fault_joint_ = out.fault.joint;
    if (out.fault.active()) {
      formatFault(out.fault, fault_text_.data(), fault_text_.size());  // only when it changes
    } else {
      fault_text_[0] = '\0';
    }
  }
}

}  // namespace remedi::scenarios
