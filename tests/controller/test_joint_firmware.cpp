// The firmware twin's static-friction compensation (controller/joint_firmware.cpp): a
// feed-forward of the identified friction along the PC's planned velocity, checked against
// its closed form. A compensation switched by the position loop's demand (kp e + dq_ff)
// limit-cycled the joints around a slowly moving reference (docs/model-parameters.md).
#include <catch2/catch.hpp>

#include <string>

#include "remedi/controller/joint_firmware.hpp"
#include "remedi/controller/robot_model.hpp"

using namespace remedi;

namespace {

struct Board {
  RobotModel model =
      RobotModel::fromUrdfFile(std::string(REMEDI_TEST_ROOT) + "/models/remedi_arm.urdf");
  FirmwareParams params = [] {
    FirmwareParams p;
    for (auto& j : p.joints) {
      j.kp_position = 40.0;
      j.static_friction = 2.0;
      j.friction_threshold = 0.01;
      j.counts_per_rad = 1.0e6;
    }
    return p;
  }();
  JointFirmware firmware{model, params};
  FirmwareSample sample;  // every joint at count 0: q_s = 0, at rest
  FirmwareOutput out;

  Board() { firmware.setHomed(sample, Vector7d::Zero()); }
  // One period with the arm still at q = 0: the compensation part of the torque demand.
  Vector7d tauF(const Vector7d& q_sd, const Vector7d& dq_ff,
                std::uint8_t features = features::kFrictionCompensation,
                JointSpaceCommand mode = JointSpaceCommand::kTrack) {
    FirmwareCommand c;
    c.c_js = mode;
    c.q_sd = q_sd;
    c.dq_ff = dq_ff;
    c.features = features;
    // Ten PC ticks between these commands: their steps of q_sd stay within what the
    // velocity limits allow, so the board applies them (it refuses larger steps).
    sequence += 10;
    c.sequence = sequence;
    firmware.step(sample, c, out);
    REQUIRE_FALSE(firmware.commandFaulted());
    return out.tau_f;
  }
  std::uint32_t sequence = 0;
};

}  // namespace

TEST_CASE("Friction compensation does not switch on the position error") {
  Board b;
  // A position error of +-1 mrad makes the position loop demand kp e = +-40 mrad/s, four
  // times the threshold; with the reference standing still (no planned velocity) there is
  // no motion to compensate, whatever the sign of the error.
  for (double e : {1e-3, -1e-3, 0.3e-3, -0.3e-3, 1e-3}) {
    const Vector7d tau_f = b.tauF(Vector7d::Constant(e), Vector7d::Zero());
    INFO("position error " << e * 1e3 << " mrad");
    CHECK(tau_f.cwiseAbs().maxCoeff() == 0.0);
  }
}

TEST_CASE("Friction compensation is static_friction x clamp(dq_ff / threshold, -1, 1)") {
  Board b;
  const Vector7d q_sd = Vector7d::Zero();
  // (planned velocity [rad/s], expected fraction of static_friction)
  const std::pair<double, double> cases[] = {{0.005, 0.5}, {0.02, 1.0},    {-0.0025, -0.25},
                                             {-0.5, -1.0}, {0.01, 1.0},    {0.0, 0.0},
                                             {0.001, 0.1}, {-0.009, -0.9}, {0.005, 0.5}};
  for (const auto& [ff, fraction] : cases) {
    const Vector7d tau_f = b.tauF(q_sd, Vector7d::Constant(ff));
    INFO("dq_ff " << ff << " rad/s");
    for (int i = 0; i < kNumJoints; ++i) CHECK(tau_f[i] == Approx(2.0 * fraction).margin(1e-12));
  }
  // It is part of the torque demand: the same command without the feature differs by it.
  Board on, off;
  on.tauF(q_sd, Vector7d::Constant(0.005));
  off.tauF(q_sd, Vector7d::Constant(0.005), 0);
  CHECK(off.out.tau_f.isZero());
  for (int i = 0; i < kNumJoints; ++i) {
    CHECK(on.out.tau_d[i] - off.out.tau_d[i] == Approx(1.0).margin(1e-9));
  }
  // Off with the feature off, and in Hold (the board holds still: no planned motion).
  CHECK(b.tauF(q_sd, Vector7d::Constant(0.02), 0).isZero());
  CHECK(b.tauF(q_sd, Vector7d::Constant(0.02), features::kFrictionCompensation,
               JointSpaceCommand::kHold)
            .isZero());
}

// ---- The board's limits on what it is told (issue 15) ----------------------------------

namespace {

// The firmware at q = 0, homed, tracking q = 0 for a while.
struct LimitBoard {
  RobotModel model =
      RobotModel::fromUrdfFile(std::string(REMEDI_TEST_ROOT) + "/models/remedi_arm.urdf");
  FirmwareParams params = [] {
    FirmwareParams p;
    for (auto& j : p.joints) j.counts_per_rad = 1.0e6;
    return p;
  }();
  JointFirmware firmware{model, params};
  FirmwareSample sample;
  FirmwareOutput out;
  std::uint32_t sequence = 0;

  LimitBoard() {
    firmware.setHomed(sample, Vector7d::Zero());
    for (int k = 0; k < 5; ++k) apply(track(Vector7d::Zero()));
    REQUIRE(out.drives_enabled);
  }
  FirmwareCommand track(const Vector7d& q, std::uint32_t step = 1) {
    FirmwareCommand c;
    c.c_js = JointSpaceCommand::kTrack;
    c.q_sd = q;
    sequence += step;
    c.sequence = sequence;
    return c;
  }
  void apply(const FirmwareCommand& c) { firmware.step(sample, c, out); }
  double v(int joint) const { return model.limits()[joint].velocity; }
};

}  // namespace

TEST_CASE("Board limits: each kind of refusal is counted by reason and faults its joint") {
  LimitBoard b;
  const double dt = b.params.dt;
  FirmwareCommand c = b.track(Vector7d::Zero());
  CommandLimit expected = CommandLimit::kNone;
  SECTION("position") {
    c.q_sd[3] = b.model.limits()[3].upper + 1e-3;  // joint 4's upper limit is 10 deg
    expected = CommandLimit::kPosition;
  }
  SECTION("velocity feed-forward") {
    c.dq_ff[3] = -1.01 * b.v(3);
    expected = CommandLimit::kVelocity;
  }
  SECTION("step") {
    c.q_sd[3] = -1.01 * b.v(3) * dt;  // just over one period's worth
    expected = CommandLimit::kStep;
  }
  b.apply(c);
  const CommandRejections& r = b.firmware.commandRejections();
  CHECK(r.total() == 1);
  CHECK(r.position == (expected == CommandLimit::kPosition ? 1u : 0u));
  CHECK(r.velocity == (expected == CommandLimit::kVelocity ? 1u : 0u));
  CHECK(r.step == (expected == CommandLimit::kStep ? 1u : 0u));
  CHECK(b.firmware.commandFault(3) == expected);
  for (int j : {0, 1, 2, 4, 5, 6}) CHECK(b.firmware.commandFault(j) == CommandLimit::kNone);
  // The board stopped: no torque, brakes on; joint 4 reports the fault, the others none.
  CHECK_FALSE(b.out.drives_enabled);
  CHECK(b.out.brakes_engaged);
  CHECK(b.out.tau_d.isZero());
  CHECK((b.firmware.sensedFlags(3) & joint_flags::kFaultCommand) != 0);
  CHECK((b.firmware.sensedFlags(3) & joint_flags::kFaultDrive) != 0);
  CHECK((b.firmware.sensedFlags(2) & joint_flags::kFaultCommand) == 0);
  // The same command applied again (no new one this period) is not counted again.
  b.apply(c);
  CHECK(b.firmware.commandRejections().total() == 1);
  // A good command does not restart the drives; one that clears the faults does.
  b.apply(b.track(Vector7d::Zero()));
  CHECK_FALSE(b.out.drives_enabled);
  FirmwareCommand clear = b.track(Vector7d::Zero());
  clear.features = features::kDefault | features::kClearFaults;
  b.apply(clear);
  CHECK(b.out.drives_enabled);
  CHECK(b.firmware.commandFault(3) == CommandLimit::kNone);
}

TEST_CASE("Board limits: a step may span the periods the sequence says elapsed") {
  LimitBoard b;
  const double dt = b.params.dt;
  // 0.99 of the limit per period for 5 periods, in one command 5 sequence numbers on: fine.
  Vector7d q = Vector7d::Zero();
  q[0] = 5 * 0.99 * b.v(0) * dt;
  b.apply(b.track(q, 5));
  CHECK(b.firmware.commandRejections().total() == 0);
  CHECK(b.out.drives_enabled);
  // The same step in one sequence number: refused.
  q[0] += 5 * 0.99 * b.v(0) * dt;
  b.apply(b.track(q, 1));
  CHECK(b.firmware.commandRejections().step == 1);
  CHECK_FALSE(b.out.drives_enabled);
}

TEST_CASE("Board limits: a gap in the sequence counts at most 100 periods") {
  LimitBoard b;
  Vector7d q = Vector7d::Zero();
  q[0] = 150 * b.v(0) * b.params.dt;  // what 150 periods would allow
  b.apply(b.track(q, 1000));
  CHECK(b.firmware.commandRejections().step == 1);
}

TEST_CASE("Board limits: a reference exactly at a joint limit, and Hold with any q_sd, pass") {
  LimitBoard b;
  // Walk joint 4 up to its upper limit (10 deg) at 0.9 of its velocity limit.
  const double upper = b.model.limits()[3].upper;
  Vector7d q = Vector7d::Zero();
  while (q[3] < upper) {
    q[3] = std::min(upper, q[3] + 0.9 * b.v(3) * b.params.dt);
    b.apply(b.track(q));
  }
  CHECK(b.firmware.commandRejections().total() == 0);
  CHECK(b.out.drives_enabled);
  // Hold uses no q_sd: whatever it carries is not a reason to refuse it.
  FirmwareCommand hold = b.track(Vector7d::Constant(1e300));
  hold.c_js = JointSpaceCommand::kHold;
  b.apply(hold);
  CHECK(b.firmware.commandRejections().total() == 0);
  CHECK(b.out.drives_enabled);
  // Tracking again starts from what it held (the arm of this test stays at 0: the
  // encoders read 0), within the following-error limit; not from the last reference.
  SECTION("from where it holds") {
    b.apply(b.track(Vector7d::Zero()));
    CHECK(b.firmware.commandRejections().total() == 0);
    CHECK(b.out.drives_enabled);
  }
  SECTION("from the last reference, 10 deg away") {
    b.apply(b.track(q));
    CHECK(b.firmware.commandRejections().step == 1);
  }
}

TEST_CASE("Board limits: an unhomed joint has no position limits, but steps are checked") {
  LimitBoard b;
  b.firmware.powerUp(b.sample);  // not homed: angles relative to the power-up count
  FirmwareCommand c = b.track(Vector7d::Constant(4.0));  // past every limit, if homed
  c.c_js = JointSpaceCommand::kHoming;
  SECTION("far from where it is: a step") {
    b.apply(c);
    CHECK(b.firmware.commandRejections().step == 1);
  }
  SECTION("where it is") {
    b.sample.encoder_counts.fill(4'000'000);  // 4 rad turned since power-up
    b.apply(c);
    CHECK(b.firmware.commandRejections().total() == 0);
    CHECK(b.out.drives_enabled);
  }
}
