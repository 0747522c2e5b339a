#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "remedi/scenarios/arm_params_yaml.hpp"
#include "remedi/scenarios/params_yaml.hpp"
#include "remedi/scenarios/yaml_util.hpp"
#include "remedi/sim/sim_joints_controller.hpp"
#include "support/alloc_counter.hpp"
#include "support/mujoco_fixture.hpp"
#include "support/run_command.hpp"

using namespace remedi;
using hal::HalStatus;
using hal::JointsCommand;
using hal::JointsState;

namespace {

// The arm as the runner builds it: URDF model, MJCF plant, models/*.yaml parameters.
struct Rig {
  RobotModel model = RobotModel::fromUrdfFile(test::projectPath("models/remedi_arm.urdf"));
  sim::Plant plant{test::projectPath("models/remedi_scene.xml")};
  sim::PlantParams plant_params = scenarios::loadPlantParams(
      scenarios::loadYamlFile(test::projectPath("models/plant.yaml")), "plant.yaml");
  FirmwareParams firmware = scenarios::loadFirmwareParams(
      scenarios::loadYamlFile(test::projectPath("models/firmware.yaml")), "firmware.yaml", model,
      plant_params);
  Vector7d q_init = scenarios::loadArmParams(test::projectPath("models/arm_params.yaml")).q_init;
  sim::SimJointsController board{plant, model, firmware, plant_params, 42};
  JointsState state;
  JointsCommand command;

  Rig() {
    REQUIRE(board.configure() == HalStatus::kOk);
    REQUIRE(board.activate() == HalStatus::kOk);
  }
  /// The same arm on another MJCF scene (given as text).
  explicit Rig(const std::string& mjcf) : plant(sim::Plant::fromXmlString(mjcf, "scene.xml")) {
    REQUIRE(board.configure() == HalStatus::kOk);
    REQUIRE(board.activate() == HalStatus::kOk);
  }
  // One PC tick: read the state, then write the command.
  void tick() {
    REQUIRE(board.read(state) == HalStatus::kOk);
    ++command.sequence;
    REQUIRE(board.write(command) == HalStatus::kOk);
  }
};

double maxAbs(const Vector7d& v) {
  return v.cwiseAbs().maxCoeff();
}

// Holds q_init for `seconds` and returns the worst |q_sd - q_s| after the first second.
double holdError(Rig& rig, double seconds, std::uint8_t features) {
  rig.board.reset(rig.q_init, true);
  rig.command.c_js = JointSpaceCommand::kTrack;
  rig.command.q_sd = rig.q_init;
  rig.command.features = features;
  double worst = 0.0;
  const int ticks = static_cast<int>(seconds * 1000);
  for (int k = 0; k < ticks; ++k) {
    rig.tick();
    if (k >= 1000) worst = std::max(worst, maxAbs(rig.command.q_sd - rig.state.q_s));
  }
  return worst;
}

// Tracks 0.05 rad, 0.2 Hz sinusoids on every joint; returns the per-joint RMS error.
Vector7d trackingRms(Rig& rig, double seconds, std::uint8_t features) {
  rig.board.reset(rig.q_init, true);
  rig.command.c_js = JointSpaceCommand::kTrack;
  rig.command.features = features;
  const double w = 2.0 * std::numbers::pi * 0.2;
  Vector7d sum_sq = Vector7d::Zero();
  const int ticks = static_cast<int>(seconds * 1000);
  int n = 0;
  for (int k = 0; k < ticks; ++k) {
    const double t = 0.001 * k;
    rig.command.q_sd = rig.q_init + Vector7d::Constant(0.05 * std::sin(w * t));
    rig.command.dq_ff = Vector7d::Constant(0.05 * w * std::cos(w * t));
    rig.tick();
    if (k >= 1000) {
      // state at tick k answers the command written at tick k-1
      const double t_prev = 0.001 * (k - 1);
      const Vector7d q_prev = rig.q_init + Vector7d::Constant(0.05 * std::sin(w * t_prev));
      sum_sq += (q_prev - rig.state.q_s).cwiseAbs2();
      ++n;
    }
  }
  return (sum_sq / n).cwiseSqrt();
}

}  // namespace

TEST_CASE_METHOD(test::MujocoTest, "Holding q_init: following error below 0.2 mrad") {
  Rig rig;
  const double with_gravity = holdError(rig, 11.0, features::kDefault);
  const double without_gravity = holdError(rig, 11.0, features::kFrictionCompensation);
  INFO("hold error with gravity compensation " << with_gravity * 1e3 << " mrad, without "
                                               << without_gravity * 1e3 << " mrad");
  CHECK(with_gravity < 0.2e-3);
  CHECK(without_gravity > 5.0 * with_gravity);
  CHECK(without_gravity > 1.0e-3);
  requireNoWarnings(rig.plant);
}

TEST_CASE_METHOD(test::MujocoTest, "Friction compensation at least halves the tracking error") {
  Rig rig;
  const Vector7d with = trackingRms(rig, 10.0, features::kDefault);
  const Vector7d without = trackingRms(rig, 10.0, features::kGravityCompensation);
  INFO("RMS error with friction compensation [mrad] " << (with * 1e3).transpose());
  INFO("RMS error without                    [mrad] " << (without * 1e3).transpose());
  CHECK(with.norm() <= 0.5 * without.norm());
  for (int i = 0; i < kNumJoints; ++i) CHECK(with[i] <= 0.5 * without[i]);
}

// The reference the IK sends while its null-space posture motion dies out: every joint
// creeps 5 mrad towards a new posture with a 1 s time constant (5 mrad/s at first, well
// below 1 mrad/s after 2 s), the planned velocity as feed-forward. Static friction plus a
// compensation that switches on the position error made each joint limit-cycle by
// +-friction_threshold / kp_position (0.22-0.25 mrad) around such a reference; the joint
// must instead follow it within a quarter of that band (a still one: 0.02 mrad).
TEST_CASE_METHOD(test::MujocoTest,
                 "A slowly creeping reference is followed without a limit cycle") {
  Rig rig;
  rig.board.reset(rig.q_init, true);
  rig.command.c_js = JointSpaceCommand::kTrack;
  rig.command.features = features::kDefault;
  const double creep = 0.005, tau = 1.0;
  Vector7d worst = Vector7d::Zero();
  for (int k = 0; k < 6000; ++k) {
    const double t = 0.001 * k;
    rig.command.q_sd = rig.q_init + Vector7d::Constant(creep * (1.0 - std::exp(-t / tau)));
    rig.command.dq_ff = Vector7d::Constant(creep / tau * std::exp(-t / tau));
    const Vector7d q_sd_sent = rig.command.q_sd;
    rig.tick();
    // The state read at the next tick answers this command; compare from 2 s on.
    if (k >= 2000) {
      REQUIRE(rig.board.read(rig.state) == HalStatus::kOk);
      worst = worst.cwiseMax((q_sd_sent - rig.state.q_s).cwiseAbs());
    }
  }
  INFO("worst |q_sd - q_s| from 2 s on [mrad] " << (worst * 1e3).transpose());
  for (int i = 0; i < kNumJoints; ++i) {
    const JointLoopParams& p = rig.firmware.joints[i];
    CHECK(worst[i] < 0.25 * p.friction_threshold / p.kp_position);
  }
  requireNoWarnings(rig.plant);
}

TEST_CASE_METHOD(test::MujocoTest, "Brakes hold the arm against gravity - released it sags") {
  Rig rig;
  rig.board.reset(rig.q_init, true);
  rig.command.c_js = JointSpaceCommand::kDrivesOff;
  for (int k = 0; k < 10000; ++k) rig.tick();
  const double braked = maxAbs(rig.plant.q() - rig.q_init);
  INFO("drift with brakes on over 10 s: " << braked * 1e3 << " mrad");
  CHECK(braked < 1e-3);
  CHECK(rig.state.anyBrakeEngaged());
  CHECK_FALSE(rig.state.allEnabled());

  rig.board.reset(rig.q_init, true);
  rig.command.c_js = JointSpaceCommand::kRelax;
  for (int k = 0; k < 2000; ++k) rig.tick();
  const double relaxed = maxAbs(rig.plant.q() - rig.q_init);
  INFO("sag with brakes released over 2 s: " << relaxed << " rad");
  CHECK(relaxed > 0.05);
  CHECK_FALSE(rig.state.anyBrakeEngaged());
}

TEST_CASE_METHOD(
    test::MujocoTest,
    "Brakes engaging on an arm at rest: the F/T sensor still reads the tool's weight") {
  // The oracle: a braked arm at rest in free air. The force sensor carries the probe body's
  // weight only, m g from the model, before, at and after the step the brakes engage.
  Rig rig;
  rig.board.reset(rig.q_init, true);
  rig.command.c_js = JointSpaceCommand::kTrack;
  rig.command.q_sd = rig.q_init;
  for (int k = 0; k < 1000; ++k) rig.tick();  // settled on its drives
  const mjModel* m = rig.plant.model();
  const int probe = mj_name2id(m, mjOBJ_BODY, "probe");
  REQUIRE(probe >= 0);
  const double weight_N = m->body_subtreemass[probe] * -m->opt.gravity[2];
  rig.command.c_js = JointSpaceCommand::kDrivesOff;  // drives off, brakes on
  double worst_N = 0.0;
  for (int k = 0; k < 200; ++k) {
    rig.tick();
    worst_N = std::max(worst_N, std::abs(rig.plant.ftSample().force_ft.norm() - weight_N));
  }
  INFO("tool weight " << weight_N << " N; worst |F| - m g over 0.2 s after engaging: " << worst_N
                      << " N");
  CHECK(rig.state.anyBrakeEngaged());
  CHECK(worst_N < 0.5);
  // And the brakes still hold it where the drives left it.
  CHECK(maxAbs(rig.plant.q() - rig.q_init) < 1e-3);
}

TEST_CASE_METHOD(test::MujocoTest,
                 "Encoders are quantised, offset until homed, latched at the switch") {
  Rig rig;
  rig.board.reset(rig.q_init, false);
  rig.command.c_js = JointSpaceCommand::kDrivesOff;
  rig.tick();
  const Vector7d q_true = rig.plant.q();
  for (int i = 0; i < kNumJoints; ++i) {
    const double cpr = sim::countsPerRad(rig.plant_params, i);
    // One count = 2 pi / (gear x 4 x lines) of the joint.
    CHECK(cpr == Approx(rig.plant_params.gear_ratio[i] * 4 * 500 / (2 * std::numbers::pi)));
    // Unhomed: the angle is the motion since power-up, i.e. about 0 here, not q_true.
    CHECK(std::abs(rig.state.q_s[i]) < 2.0 / cpr);
    CHECK(std::abs(rig.state.q_s[i] - q_true[i]) > 0.01);
    CHECK_FALSE(rig.state.joint_flags[i] & joint_flags::kHomed);
    // Quantised: an integer number of counts from the power-up zero.
    const double counts = rig.state.q_s[i] * cpr;
    CHECK(std::abs(counts - std::round(counts)) < 1e-6);
  }

  // Homing joint 1: move it across its home-switch edge with the drives on.
  const double edge = rig.plant_params.home_angle[0];
  rig.board.reset((Vector7d() << edge + 0.05, 0.35, 0, -1.0, 0, -1.0, 0).finished(), false);
  rig.command.c_js = JointSpaceCommand::kHoming;
  rig.tick();
  rig.command.q_sd = rig.state.q_s;
  for (int k = 0; k < 4000 && !(rig.state.joint_flags[0] & joint_flags::kHomed); ++k) {
    rig.command.q_sd[0] -= 0.1 * 0.001;  // 0.1 rad/s towards the edge
    rig.tick();
  }
  REQUIRE(rig.state.joint_flags[0] & joint_flags::kHomed);
  rig.tick();
  rig.board.read(rig.state);  // the sample taken after the last step, as the plant is now
  const double cpr0 = sim::countsPerRad(rig.plant_params, 0);
  INFO("homed angle " << rig.state.q_s[0] << " true " << rig.plant.q()[0]);
  // The encoder interface captures the count at the edge: the latch is exact to a count.
  CHECK(std::abs(rig.state.q_s[0] - rig.plant.q()[0]) < 2.0 / cpr0);
  // Joints not yet homed keep their offset.
  CHECK(std::abs(rig.state.q_s[3] - rig.plant.q()[3]) > 0.5);
}

TEST_CASE_METHOD(test::MujocoTest, "The state echoes the command one tick later") {
  Rig rig;
  rig.board.reset(rig.q_init, true);
  rig.command.c_js = JointSpaceCommand::kTrack;
  rig.command.q_sd = rig.q_init;
  rig.tick();
  const std::uint32_t sent = rig.command.sequence;
  rig.tick();
  CHECK(rig.state.sequence_echo == sent);
  CHECK(rig.state.c_js == JointSpaceCommand::kTrack);
  CHECK(rig.state.allEnabled());
  CHECK(rig.state.allHomed());
}

TEST_CASE_METHOD(test::MujocoTest, "The joint-level tick allocates nothing") {
  Rig rig;
  rig.board.reset(rig.q_init, true);
  rig.command.c_js = JointSpaceCommand::kTrack;
  rig.command.q_sd = rig.q_init;
  rig.tick();
  test::AllocationCounter counter;
  for (int k = 0; k < 500; ++k) {
    rig.board.read(rig.state);
    rig.command.q_sd[0] = rig.q_init[0] + 1e-4 * k;
    rig.board.write(rig.command);
  }
  CHECK(counter.count() == 0);
}

TEST_CASE_METHOD(test::MujocoTest,
                 "The drives saturate at the plant's motor range, not the URDF's effort limit") {
  // The scene with a weaker motor on joint 1 (30 N m) than the controller's URDF says (80).
  std::string mjcf = test::slurp(test::projectPath("models/remedi_scene.xml"));
  const std::string strong = "name=\"motor1\" joint=\"joint1\" class=\"arm\" ctrlrange=\"-80 80\"";
  const auto at = mjcf.find(strong);
  REQUIRE(at != std::string::npos);
  mjcf.replace(at, strong.size(),
               "name=\"motor1\" joint=\"joint1\" class=\"arm\" ctrlrange=\"-30 30\"");
  Rig rig(mjcf);
  REQUIRE(rig.model.limits()[0].effort == 80.0);
  CHECK(rig.plant.jointTorqueLower()[0] == -30.0);
  CHECK(rig.plant.jointTorqueUpper()[0] == 30.0);
  CHECK(rig.plant.jointTorqueUpper()[1] == 120.0);  // the others as the MJCF has them
  // A step of 40 mrad (within the following-error limit): the firmware's velocity loop
  // demands its own torque limit (the URDF's 80 N m) at once.
  rig.board.reset(rig.q_init, true);
  rig.command.c_js = JointSpaceCommand::kTrack;
  rig.command.q_sd = rig.q_init;
  rig.command.q_sd[0] += 0.04;
  double demanded = 0.0, applied = 0.0;
  for (int k = 0; k < 20; ++k) {
    rig.tick();
    demanded = std::max(demanded, std::abs(rig.state.tau_d[0]));
    applied = std::max(applied, std::abs(rig.board.appliedTorque()[0]));
  }
  CHECK(demanded > 30.0);
  CHECK(applied == 30.0);
  requireNoWarnings(rig.plant);
}
