// The PC-side ArmController closed around the simulated board: the paths of issue 6's
// acceptance, at the level of the library (scenarios repeat them from the command line).
#include <catch2/catch.hpp>

#include <vector>

#include "remedi/controller/arm_controller.hpp"
#include "remedi/hal/arm_bridge.hpp"
#include "remedi/scenarios/arm_params_yaml.hpp"
#include "remedi/scenarios/params_yaml.hpp"
#include "remedi/scenarios/yaml_util.hpp"
#include "remedi/sim/sim_joints_controller.hpp"
#include "remedi/sim/tissue.hpp"
#include "support/alloc_counter.hpp"
#include "support/mujoco_fixture.hpp"

using namespace remedi;

namespace {

struct Loop {
  RobotModel model = RobotModel::fromUrdfFile(test::projectPath("models/remedi_arm.urdf"));
  sim::Plant plant{test::projectPath("models/remedi_scene.xml")};
  sim::PlantParams plant_params = scenarios::loadPlantParams(
      scenarios::loadYamlFile(test::projectPath("models/plant.yaml")), "plant.yaml");
  FirmwareParams firmware = scenarios::loadFirmwareParams(
      scenarios::loadYamlFile(test::projectPath("models/firmware.yaml")), "firmware.yaml", model,
      plant_params);
  sim::PatientParams patient = scenarios::loadPatientParams(
      scenarios::loadYamlFile(test::projectPath("models/patient.yaml")), "patient.yaml");
  sim::TissueContact tissue{plant, patient};
  sim::SimJointsController board{plant, model, firmware, plant_params, 7};
  ArmControllerParams params = [this] {
    ArmControllerParams p;
    p.arm = scenarios::loadArmParams(test::projectPath("models/arm_params.yaml"));
    p.ik.q_posture = p.arm.q_init;
    for (int i = 0; i < kNumJoints; ++i) {
      p.monitoring.following_error_limit[i] = firmware.joints[i].following_error_limit;
    }
    return p;
  }();
  ArmController arm{model, params};
  hal::JointsState state;
  hal::JointsCommand cmd;
  ArmFeedback fb;
  double t = 0.0;
  std::vector<ArmState> visited;

  Loop() {
    REQUIRE(board.configure() == hal::HalStatus::kOk);
    REQUIRE(board.activate() == hal::HalStatus::kOk);
  }
  void tick() {
    const hal::HalStatus status = board.read(state);
    hal::toArmFeedback(state, status, fb);
    const ArmOutputs& out = arm.step(t, fb);
    if (visited.empty() || visited.back() != out.state) visited.push_back(out.state);
    hal::toJointsCommand(out, cmd.sequence + 1, cmd);
    board.write(cmd);
    t += 0.001;
  }
  void run(double seconds) {
    for (int k = 0; k < static_cast<int>(seconds * 1000); ++k) tick();
  }
  // Runs until `s` is reached (or the time is up); returns whether it was.
  bool runUntil(ArmState s, double seconds) {
    for (int k = 0; k < static_cast<int>(seconds * 1000); ++k) {
      tick();
      if (arm.outputs().state == s) return true;
    }
    return false;
  }
};

}  // namespace

TEST_CASE_METHOD(test::MujocoTest, "Power on at the parking support through to Hold Pose") {
  Loop loop;
  loop.board.reset(loop.params.arm.q_park, false);
  loop.board.setDigitalInput(digital_inputs::kArmSecured, true);
  loop.run(0.05);
  loop.arm.command(RccsCommand::kStartup);
  loop.run(0.2);
  CHECK(loop.arm.outputs().state == ArmState::kWaitForArmUnsecure);
  loop.board.setDigitalInput(digital_inputs::kArmSecured, false);  // the assistant unlocks
  REQUIRE(loop.runUntil(ArmState::kGoToInitPose, 10.0));
  // Never fast before homed: the homing speed is 0.05 rad/s.
  REQUIRE(loop.runUntil(ArmState::kHoldPose, 15.0));
  const std::vector<ArmState> expected = {ArmState::kStartup, ArmState::kWaitForArmUnsecure,
                                          ArmState::kHoming, ArmState::kGoToInitPose,
                                          ArmState::kHoldPose};
  CHECK(loop.visited == expected);
  CHECK((loop.plant.q() - loop.params.arm.q_init).cwiseAbs().maxCoeff() < 0.003);
  loop.run(1.0);
  // The tare averages its window of samples at rest after entering Hold Pose.
  CHECK(loop.arm.ft().status().tared);
  // Tared at the end of GoTo Init Pose: the processed wrench is near zero in free space.
  CHECK(loop.arm.outputs().h_s.head<3>().norm() < 0.5);
  CHECK_FALSE(loop.arm.outputs().fault.active());
  requireNoWarnings(loop.plant);
}

TEST_CASE_METHOD(test::MujocoTest,
                 "The emergency button: Failure, drives off and brakes on within 2 ms") {
  Loop loop;
  loop.board.reset(loop.params.arm.q_init, true);
  loop.tick();
  loop.arm.startIn(ArmState::kHoldPose, loop.fb);
  loop.run(0.5);
  loop.board.setDigitalInput(digital_inputs::kEmergencyButton, true);
  // Count 1 ms board periods until the published state has every drive off, brakes on.
  int periods = 0;
  hal::JointsState now;
  do {
    loop.tick();
    ++periods;
    loop.board.read(now);
  } while (!(now.anyBrakeEngaged() && !now.allEnabled()) && periods < 10);
  CHECK(periods <= 2);
  loop.tick();
  CHECK(loop.arm.outputs().state == ArmState::kFailure);
  CHECK(loop.arm.outputs().c_js == JointSpaceCommand::kDrivesOff);
  loop.board.setDigitalInput(digital_inputs::kEmergencyButton, false);
  loop.run(1.0);
  CHECK(loop.arm.outputs().state == ArmState::kFailure);  // never leaves by itself
}

TEST_CASE_METHOD(test::MujocoTest, "Parking: Rest Mode only once the arm is secured") {
  Loop loop;
  loop.board.reset(loop.params.arm.q_init, true);
  loop.tick();
  loop.arm.startIn(ArmState::kHoldPose, loop.fb);
  loop.arm.command(RccsCommand::kParking);
  REQUIRE(loop.runUntil(ArmState::kParking, 0.1));
  loop.run(8.0);
  CHECK(loop.arm.outputs().state == ArmState::kParking);  // at the pose, waiting
  CHECK((loop.plant.q() - loop.params.arm.q_park).cwiseAbs().maxCoeff() < 0.003);
  loop.board.setDigitalInput(digital_inputs::kArmSecured, true);
  REQUIRE(loop.runUntil(ArmState::kRestMode, 0.1));
  loop.run(0.1);
  CHECK(loop.state.anyBrakeEngaged());
}

TEST_CASE_METHOD(test::MujocoTest, "Hand lead: a push on the probe moves it along the push") {
  Loop loop;
  loop.board.reset(loop.params.arm.q_init, true);
  loop.tick();
  loop.arm.startIn(ArmState::kHoldPose, loop.fb);
  loop.run(0.3);
  loop.arm.command(RccsCommand::kHandLead);
  loop.run(0.2);
  REQUIRE(loop.arm.outputs().state == ArmState::kHandLead);
  const Vector3d p0 = loop.plant.X_S0_P().translation();
  // The assistant pushes the probe with 8 N along +y for 1 s.
  loop.tissue.setPush(Vector3d(0, 8.0, 0));
  loop.run(1.0);
  loop.tissue.setPush(Vector3d::Zero());
  const Vector3d moved = loop.plant.X_S0_P().translation() - p0;
  INFO("moved " << moved.transpose());
  CHECK(moved.y() > 0.05);
  CHECK(std::abs(moved.x()) < 0.3 * moved.y());
  CHECK(std::abs(moved.z()) < 0.3 * moved.y());
  // Let go: it stops.
  loop.run(0.5);
  const Vector3d p1 = loop.plant.X_S0_P().translation();
  loop.run(0.5);
  CHECK((loop.plant.X_S0_P().translation() - p1).norm() < 0.002);
}

TEST_CASE_METHOD(test::MujocoTest, "The PC-side tick allocates nothing") {
  Loop loop;
  loop.board.reset(loop.params.arm.q_init, true);
  loop.tick();
  loop.arm.startIn(ArmState::kRemoteExamination, loop.fb);
  loop.run(0.1);
  Vector3d x_d = loop.arm.outputs().X_S0_P.translation();
  const Matrix3d R_d = loop.arm.outputs().X_S0_P.linear();
  test::AllocationCounter counter;
  for (int k = 0; k < 300; ++k) {
    x_d.z() -= 0.0001;
    loop.arm.setReference(x_d, R_d);
    const hal::HalStatus status = loop.board.read(loop.state);
    hal::toArmFeedback(loop.state, status, loop.fb);
    const ArmOutputs& out = loop.arm.step(loop.t, loop.fb);
    hal::toJointsCommand(out, loop.cmd.sequence + 1, loop.cmd);
    loop.board.write(loop.cmd);
    loop.t += 0.001;
  }
  CHECK(counter.count() == 0);
}
