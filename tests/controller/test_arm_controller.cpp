// ArmController on its own, fed plain ArmFeedback (no board, no plant), starting with the
// safety stage that every command passes before it leaves the PC: finite check (a
// non-finite value is replaced, counted and reported to monitoring as command_not_finite),
// position limit, rate limit. The oracles are the URDF's limits, the last command sent and
// kRateLimitFactor x the URDF velocity limit x dt.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "remedi/controller/arm_controller.hpp"
#include "remedi/scenarios/arm_params_yaml.hpp"
#include "support/alloc_counter.hpp"
#include "support/arm_model.hpp"
#include "support/mujoco_fixture.hpp"

using namespace remedi;

namespace {

using test::armModel;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

ArmControllerParams defaultParams() {
  ArmControllerParams p;
  p.arm = scenarios::loadArmParams(test::projectPath("models/arm_params.yaml"));
  p.ik.q_posture = p.arm.q_init;
  p.monitoring.following_error_limit.fill(0.05);  // [rad]
  return p;
}

// The arm at q, every drive enabled and (unless `homed` is false) homed, a fresh state.
ArmFeedback feedbackAt(const Vector7d& q, bool homed = true) {
  ArmFeedback fb;
  fb.fresh = true;
  fb.q_s = q;
  for (auto& f : fb.joint_flags) f = joint_flags::kEnabled | (homed ? joint_flags::kHomed : 0);
  return fb;
}

// Ticks a controller, feeding back what it commanded as the measured angles (an ideal
// board: the joints follow q_sd at once) and a fresh F/T sample each tick (a real sensor's
// noise never repeats a sample: here +-0.1 mN alternating on f_z).
struct Rig {
  ArmControllerParams params = defaultParams();
  ArmController arm{armModel(), params};
  ArmFeedback fb = feedbackAt(params.arm.q_init);
  double t = 0.0;

  explicit Rig(const ArmControllerParams& p = defaultParams()) : params(p), arm(armModel(), p) {}
  const ArmOutputs& step() {
    ++fb.ft.counter;
    fb.ft.wrench_ft[2] = fb.ft.counter % 2 ? 1e-4 : -1e-4;
    ++fb.board_tick;
    const ArmOutputs& out = arm.step(t, fb);
    t += params.dt;
    return out;
  }
  const ArmOutputs& stepFollowing() {
    const ArmOutputs& out = step();
    fb.q_s = out.q_sd;
    return out;
  }
};

}  // namespace

TEST_CASE("A non-finite command goes out finite, counted, and faults the arm next tick") {
  Rig rig;
  rig.arm.startIn(ArmState::kStartup, rig.fb);  // drives off: the command follows the arm
  const Vector7d last = rig.arm.outputs().q_sd;
  REQUIRE(last == rig.params.arm.q_init);

  // A state that is not fresh (so monitoring does not look at its angles) with joint 4's
  // angle not a number: the command that follows the arm would carry it.
  rig.fb.fresh = false;
  rig.fb.q_s[3] = kNaN;
  const ArmOutputs& out = rig.step();
  CHECK(out.q_sd.allFinite());
  CHECK(out.dq_ff.allFinite());
  CHECK(out.q_sd[3] == last[3]);  // replaced by the last command: the joint holds
  CHECK(rig.arm.safetyCounts().non_finite == 1);
  CHECK(out.state == ArmState::kStartup);  // the stage ran after this tick's decision

  // The next tick's monitoring reports it, with its joint, and the arm goes to Failure.
  rig.fb = feedbackAt(rig.params.arm.q_init);
  const ArmOutputs& next = rig.step();
  CHECK(next.fault.code == FaultCode::kCommandNotFinite);
  CHECK(next.fault.joint == 3);
  CHECK(next.state == ArmState::kFailure);
  CHECK(next.c_js == JointSpaceCommand::kDrivesOff);
  CHECK(std::string(toString(FaultCode::kCommandNotFinite)) == "command_not_finite");
  CHECK(rig.arm.safetyCounts().non_finite == 1);
}

TEST_CASE("An infinite command holds the joint: it is not clamped into a full-rate move") {
  // Homing drives the joints at homing_speed; an infinite speed makes q_sd and dq_ff
  // infinite on every joint that has not homed. Were the clamps first, +inf would become
  // a step of the rate limit towards the limit; the finite check first holds the joint.
  ArmControllerParams p = defaultParams();
  p.homing_speed = kInf;
  Rig rig(p);
  rig.fb = feedbackAt(rig.params.arm.q_init, false);
  rig.arm.startIn(ArmState::kHoming, rig.fb);
  const ArmOutputs& out = rig.step();
  REQUIRE(out.c_js == JointSpaceCommand::kHoming);
  CHECK(out.q_sd == rig.params.arm.q_init);  // the last command, exactly
  CHECK(out.dq_ff == Vector7d::Zero());
  CHECK(rig.arm.safetyCounts().non_finite == 14);  // 7 angles and 7 feed-forwards
  CHECK(rig.arm.safetyCounts().rate_limited == 0);
  CHECK(rig.step().fault.code == FaultCode::kCommandNotFinite);
}

TEST_CASE("With no finite command to hold, the command goes out as drives off") {
  // A non-finite angle taken as the last command (here at start-up) leaves nothing to hold.
  Rig rig;
  ArmFeedback bad = rig.fb;
  bad.q_s[2] = kNaN;
  rig.arm.startIn(ArmState::kHoldPose, bad);
  const ArmOutputs& out = rig.step();  // Hold repeats the last command: NaN on joint 3
  CHECK(out.q_sd.allFinite());
  CHECK(out.c_js == JointSpaceCommand::kDrivesOff);
  CHECK(rig.arm.safetyCounts().forced_off == 1);
  CHECK(rig.arm.safetyCounts().non_finite == 1);
  const ArmOutputs& next = rig.step();
  CHECK(next.fault.code == FaultCode::kCommandNotFinite);
  CHECK(next.fault.joint == 2);
}

TEST_CASE("The command stays within the URDF's joint limits") {
  // GoTo Init Pose towards a goal beyond joint 4's upper limit: the trajectory asks for
  // it, the safety stage stops the command at the limit.
  ArmControllerParams p = defaultParams();
  const JointLimits& lim = armModel().limits()[3];
  p.arm.q_init[3] = lim.upper + 0.3;
  Rig rig(p);
  Vector7d q0 = p.arm.q_init;
  q0[3] = lim.upper - 0.2;
  rig.fb = feedbackAt(q0);
  rig.arm.startIn(ArmState::kGoToInitPose, rig.fb);
  double highest = -kInf;
  for (int k = 0; k < 5000; ++k) {
    const ArmOutputs& out = rig.stepFollowing();
    INFO("tick " << k << ": fault " << toString(out.fault.code) << " joint " << out.fault.joint);
    REQUIRE(out.state == ArmState::kGoToInitPose);
    highest = std::max(highest, out.q_sd[3]);
    for (int i = 0; i < kNumJoints; ++i) {
      REQUIRE(out.q_sd[i] >= armModel().limits()[i].lower);
      REQUIRE(out.q_sd[i] <= armModel().limits()[i].upper);
    }
  }
  CHECK(highest == lim.upper);  // reached, and held there
  CHECK(rig.arm.safetyCounts().limited > 0);
  CHECK(rig.arm.safetyCounts().rate_limited == 0);
  CHECK(rig.arm.safetyCounts().non_finite == 0);
}

TEST_CASE("A jump of the command is cut to the rate limit") {
  // Homing at 100 rad/s asks for 0.1 rad per tick; the stage lets each joint move
  // kRateLimitFactor x its URDF velocity limit x dt, away from the switch (which is off).
  ArmControllerParams p = defaultParams();
  p.homing_speed = 100.0;
  Rig rig(p);
  rig.fb = feedbackAt(rig.params.arm.q_init, false);
  rig.arm.startIn(ArmState::kHoming, rig.fb);
  Vector7d last = rig.params.arm.q_init;
  for (int k = 1; k <= 3; ++k) {
    const ArmOutputs& out = rig.stepFollowing();
    for (int i = 0; i < kNumJoints; ++i) {
      const double step =
          ArmController::kRateLimitFactor * armModel().limits()[i].velocity * rig.params.dt;
      INFO("tick " << k << " joint " << i + 1);
      CHECK(out.q_sd[i] - last[i] == Approx(step).epsilon(1e-12));
    }
    CHECK(rig.arm.safetyCounts().rate_limited == static_cast<std::uint64_t>(7 * k));
    last = out.q_sd;
  }
  CHECK(rig.arm.safetyCounts().non_finite == 0);
  CHECK_FALSE(rig.arm.outputs().fault.active());
}

TEST_CASE("A normal GoTo Init Pose passes the safety stage untouched, without allocating") {
  Rig rig;
  Vector7d q0 = rig.params.arm.q_init;
  q0[0] += 0.3;
  q0[5] -= 0.2;
  rig.fb = feedbackAt(q0);
  rig.arm.startIn(ArmState::kGoToInitPose, rig.fb);
  for (int k = 0; k < 10; ++k) rig.stepFollowing();
  std::size_t allocations = 0;
  {
    test::AllocationCounter counter;
    for (int k = 0; k < 3000; ++k) rig.stepFollowing();
    allocations = counter.count();
  }
  CHECK(allocations == 0);
  CHECK(rig.arm.outputs().state == ArmState::kHoldPose);  // arrived
  const SafetyCounts& c = rig.arm.safetyCounts();
  CHECK(c.non_finite == 0);
  CHECK(c.limited == 0);
  CHECK(c.rate_limited == 0);
  CHECK(c.forced_off == 0);
}
