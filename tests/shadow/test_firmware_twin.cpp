// The shadow's firmware twin (shadow/firmware_twin.hpp, docs/shadow.md): a twin that starts
// in the middle of a run, synchronised from one published state and the measured demand
// (JointFirmware::syncLoopState, the velocity loop's integral back-solved), must predict the
// board's demand and follow its integral as a firmware that ran from the start does. The
// oracle is that firmware itself, run from power-on on the same inputs; and a twin with one
// gain changed must not agree with it (on that joint only).
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "remedi/controller/joint_firmware.hpp"
#include "remedi/controller/robot_model.hpp"
#include "remedi/hal/firmware_command.hpp"
#include "remedi/hal/joints_controller.hpp"
#include "remedi/shadow/firmware_twin.hpp"

using namespace remedi;

namespace {

std::shared_ptr<const RobotModel> urdfModel() {
  return std::make_shared<const RobotModel>(
      RobotModel::fromUrdfFile(std::string(REMEDI_TEST_ROOT) + "/models/remedi_arm.urdf"));
}

FirmwareParams boardParams(const RobotModel& model) {
  // models/firmware.yaml's gains; the limits of the URDF; 2^14 counts per turn through a
  // 100:1 gear.
  const double kp[] = {40, 40, 40, 40, 45, 45, 45}, kv[] = {120, 120, 50, 50, 8, 8, 3},
               ki[] = {1800, 1800, 750, 750, 120, 120, 45}, il[] = {12, 12, 8, 8, 3, 3, 1.5},
               fs[] = {3.6, 3.6, 2.25, 2.25, 0.9, 0.9, 0.45};
  FirmwareParams p;
  for (int j = 0; j < kNumJoints; ++j) {
    JointLoopParams& l = p.joints[static_cast<std::size_t>(j)];
    l.kp_position = kp[j];
    l.kp_velocity = kv[j];
    l.ki_velocity = ki[j];
    l.integral_limit = il[j];
    l.static_friction = fs[j];
    l.friction_threshold = 0.01;
    l.following_error_limit = 0.05;
    l.velocity_limit = model.limits()[static_cast<std::size_t>(j)].velocity;
    l.torque_limit = model.limits()[static_cast<std::size_t>(j)].effort;
    l.counts_per_rad = 100.0 * 16384.0 / (2.0 * M_PI);
  }
  return p;
}

// A board run from power-on (homed at t = 0): the arm follows a reference with a lag and an
// offset that the integral has to hold (the angles are synthetic, not a plant's: the firmware
// is a function of its inputs). Returns the published states and the commands, as the
// mirror sends them: state k (sampled before command k), command k.
struct BoardRun {
  std::vector<hal::JointsState> states;
  std::vector<hal::JointsCommand> commands;
  std::vector<Vector7d> integrals;  // the board's integral after command k
};

BoardRun runBoard(const RobotModel& model, const FirmwareParams& params, int periods) {
  JointFirmware board(model, params);
  BoardRun run;
  const double cpr = params.joints[0].counts_per_rad;
  auto q_at = [](int k, int j) {
    // Within every joint's limits (joint 4 bends one way only).
    const double base[] = {0.1, 0.3, -0.2, -1.2, 0.2, 0.4, -0.3};
    return 0.3 * std::sin(1.1 * 0.001 * k + 0.4 * j) + base[j];
  };
  FirmwareSample sample;
  auto sampleAt = [&](int k) {
    for (int j = 0; j < kNumJoints; ++j) {
      sample.encoder_counts[static_cast<std::size_t>(j)] =
          std::llround(q_at(k, j) * cpr) + 12345 * (j + 1);  // arbitrary power-up counts
    }
  };
  sampleAt(0);
  Vector7d q0;
  for (int j = 0; j < kNumJoints; ++j) q0[j] = q_at(0, j);
  board.setHomed(sample, q0);
  FirmwareOutput out;
  hal::JointsState s;
  auto publish = [&](std::uint32_t sequence) {
    s.sequence_echo = sequence;
    s.c_js = board.mode();
    s.q_s = board.q_s();
    s.dq_s = board.dq_s();
    s.tau_d = out.tau_d;
    for (int j = 0; j < kNumJoints; ++j) {
      s.joint_flags[static_cast<std::size_t>(j)] =
          static_cast<std::uint16_t>(board.sensedFlags(j) | joint_flags::kEnabled);
    }
  };
  publish(0);
  for (int k = 0; k < periods; ++k) {
    run.states.push_back(s);
    hal::JointsCommand c;
    c.sequence = static_cast<std::uint32_t>(k + 1);
    c.c_js = JointSpaceCommand::kTrack;
    c.features = features::kGravityCompensation | features::kFrictionCompensation;
    for (int j = 0; j < kNumJoints; ++j) {
      // The reference leads the arm by 20 ms and sits 2 mrad above it.
      c.q_sd[j] = q_at(k + 20, j) + 0.002;
      c.dq_ff[j] = 0.3 * 1.1 * std::cos(1.1 * 0.001 * (k + 20) + 0.4 * j);
    }
    run.commands.push_back(c);
    board.control(hal::firmwareCommand(c), out);
    REQUIRE_FALSE(board.commandFaulted());
    run.integrals.push_back(board.velocityIntegral());
    sampleAt(k + 1);
    board.sense(sample);
    publish(c.sequence);
  }
  run.states.push_back(s);
  return run;
}

}  // namespace

TEST_CASE("firmware twin: started mid-run, it predicts the board's demand after one sync") {
  const auto model = urdfModel();
  const FirmwareParams params = boardParams(*model);
  const int n = 3000, from = 1200;
  const BoardRun run = runBoard(*model, params, n);
  // The integral is working (a 2 mrad offset and the lag): the sync has something to find.
  REQUIRE(run.integrals[from].cwiseAbs().maxCoeff() > 0.1);
  shadow::FirmwareTwin twin(model, params);
  Vector7d predicted;
  int compared = 0;
  double worst_tau = 0.0, worst_integral = 0.0;
  for (int k = from; k < n; ++k) {
    const shadow::TwinStatus st =
        twin.step(run.states[k], run.commands[k], run.states[k + 1], predicted);
    if (k == from) {
      REQUIRE(st == shadow::TwinStatus::kSynced);
    } else {
      REQUIRE(st == shadow::TwinStatus::kCompared);
    }
    worst_tau = std::max(worst_tau, (predicted - run.states[k + 1].tau_d).cwiseAbs().maxCoeff());
    worst_integral =
        std::max(worst_integral,
                 (twin.firmware().velocityIntegral() - run.integrals[k]).cwiseAbs().maxCoeff());
    compared += st == shadow::TwinStatus::kCompared;
  }
  CHECK(compared == n - from - 1);
  // Without the integral's sync, a firmware started at the same state (homed there, the
  // velocity estimate set, the integral zero) misses the integral's torque.
  JointFirmware late(*model, params);
  FirmwareSample sample;
  for (int j = 0; j < kNumJoints; ++j) {
    sample.encoder_counts[static_cast<std::size_t>(j)] =
        std::llround(run.states[from].q_s[j] * params.joints[0].counts_per_rad);
  }
  late.setHomed(sample, run.states[from].q_s);
  late.syncLoopState(run.states[from].dq_s, Vector7d::Zero());
  FirmwareOutput unsynced;
  late.control(hal::firmwareCommand(run.commands[from]), unsynced);
  CHECK((unsynced.tau_d - run.states[from + 1].tau_d).cwiseAbs().maxCoeff() > 0.1);
  CHECK(worst_tau < 1e-9);
  CHECK(worst_integral < 1e-9);
  CHECK(twin.syncCount() == 1);
}

TEST_CASE("firmware twin: a gain the board does not have shows on that joint only") {
  const auto model = urdfModel();
  const FirmwareParams params = boardParams(*model);
  const BoardRun run = runBoard(*model, params, 2000);
  FirmwareParams other = params;
  other.joints[2].kp_velocity *= 1.2;  // joint 3
  shadow::FirmwareTwin twin(model, other);
  Vector7d predicted, worst = Vector7d::Zero();
  for (int k = 500; k < 2000; ++k) {
    const auto st = twin.step(run.states[k], run.commands[k], run.states[k + 1], predicted);
    if (st == shadow::TwinStatus::kCompared) {
      worst = worst.cwiseMax((predicted - run.states[k + 1].tau_d).cwiseAbs());
    }
  }
  INFO(worst.transpose());
  CHECK(worst[2] > 1e-3);
  for (int j : {0, 1, 3, 4, 5, 6}) CHECK(worst[j] < 1e-9);
}

TEST_CASE("firmware twin: a period the board applied another command breaks the sync") {
  const auto model = urdfModel();
  const FirmwareParams params = boardParams(*model);
  const BoardRun run = runBoard(*model, params, 600);
  shadow::FirmwareTwin twin(model, params);
  Vector7d predicted;
  REQUIRE(twin.step(run.states[100], run.commands[100], run.states[101], predicted) ==
          shadow::TwinStatus::kSynced);
  hal::JointsCommand stale = run.commands[101];
  stale.sequence -= 1;  // the state's echo says the board applied another one
  CHECK(twin.step(run.states[101], stale, run.states[102], predicted) ==
        shadow::TwinStatus::kNotSynced);
  CHECK_FALSE(twin.synced());
  CHECK(twin.step(run.states[200], run.commands[200], run.states[201], predicted) ==
        shadow::TwinStatus::kSynced);
  CHECK(twin.step(run.states[201], run.commands[201], run.states[202], predicted) ==
        shadow::TwinStatus::kCompared);
  CHECK((predicted - run.states[202].tau_d).cwiseAbs().maxCoeff() < 1e-9);
}
