#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>

#include "remedi/controller/ft_processing.hpp"
#include "remedi/controller/joint_command.hpp"
#include "remedi/controller/monitoring.hpp"
#include "support/mujoco_fixture.hpp"

using namespace remedi;

namespace {

struct Rig {
  RobotModel model = RobotModel::fromUrdfFile(test::projectPath("models/remedi_arm.urdf"));
  MonitoringParams params;
  Vector7d q = Vector7d::Constant(-0.3);
  Vector7d q_sd = Vector7d::Constant(-0.3);
  std::array<std::uint16_t, kNumJoints> flags{};
  MonitoringInputs in;
  Rig() {
    params.following_error_limit.fill(0.05);
    flags.fill(joint_flags::kHomed);
    in.q_s = &q;
    in.q_sd = &q_sd;
    in.joint_flags = &flags;
    in.tracking = true;
    in.homed = true;
  }
};

std::string name(const Fault& f) {
  char buf[64];
  formatFault(f, buf, sizeof buf);
  return buf;
}

}  // namespace

TEST_CASE("A healthy tick raises nothing") {
  Rig rig;
  Monitoring mon(rig.model, rig.params);
  for (int k = 0; k < 100; ++k) CHECK_FALSE(mon.check(rig.in).active());
}

TEST_CASE("Each fault is detected and isolated to its joint") {
  Rig rig;
  struct Case {
    std::string expected;
    std::function<void(Rig&)> inject;
  };
  const std::vector<Case> cases = {
      {"emergency_button", [](Rig& r) { r.in.emergency_button = true; }},
      {"drive_fault:j3", [](Rig& r) { r.flags[2] |= joint_flags::kFaultDrive; }},
      {"over_current:j2", [](Rig& r) { r.flags[1] |= joint_flags::kFaultOverCurrent; }},
      {"encoder_fault:j6", [](Rig& r) { r.flags[5] |= joint_flags::kFaultEncoder; }},
      {"encoder_jump:j4",
       [](Rig& r) {
         r.q[3] += 0.1;
         r.q_sd[3] += 0.1;
       }},
      {"following_error:j5", [](Rig& r) { r.q_sd[4] += 0.06; }},
      {"ft_saturated", [](Rig& r) { r.in.ft_faults = ft_fault::kSaturated; }},
      {"ft_not_finite", [](Rig& r) { r.in.ft_faults = ft_fault::kNotFinite; }},
      {"ft_frozen", [](Rig& r) { r.in.ft_faults = ft_fault::kFrozen; }},
      {"ft_sensor_error", [](Rig& r) { r.in.ft_faults = ft_fault::kSensorStatus; }},
      {"contact_force", [](Rig& r) { r.in.contact_force = 40.5; }},
      {"board_error", [](Rig& r) { r.in.board_error = true; }},
      {"command_not_finite:j2",
       [](Rig& r) {
         r.in.command_not_finite = 2;
         r.in.command_not_finite_joint = 1;
       }},
  };
  for (const auto& c : cases) {
    Rig r;
    Monitoring mon(r.model, r.params);
    REQUIRE_FALSE(mon.check(r.in).active());
    c.inject(r);
    const Fault& f = mon.check(r.in);
    const std::string expected = c.expected == "board_error" ? "board_silent" : c.expected;
    CHECK(name(f) == expected);
  }
}

TEST_CASE("Joint limits: beyond the margin is a fault, within it is not") {
  Rig rig;
  Monitoring mon(rig.model, rig.params);
  const double upper = rig.model.limits()[3].upper;
  // Creep there slowly so that no encoder jump is seen.
  for (double q = -0.3; q < upper + 0.02; q += 0.001) {
    rig.q[3] = rig.q_sd[3] = q;
    REQUIRE_FALSE(mon.check(rig.in).active());
  }
  for (double q = upper + 0.02; q < upper + 0.05; q += 0.001) {
    rig.q[3] = rig.q_sd[3] = q;
    mon.check(rig.in);
  }
  CHECK(name(mon.latched()) == "joint_limit:j4");
}

TEST_CASE("Watchdogs: a silent board or master is a fault after the timeout only") {
  Rig rig;
  Monitoring mon(rig.model, rig.params);
  rig.in.board_fresh = false;
  for (int k = 0; k < rig.params.board_timeout_ticks; ++k)
    REQUIRE_FALSE(mon.check(rig.in).active());
  CHECK(name(mon.check(rig.in)) == "board_silent");

  Monitoring mon2(rig.model, rig.params);
  rig.in.board_fresh = true;
  rig.in.master_required = true;
  rig.in.master_fresh = false;
  for (int k = 0; k < rig.params.master_timeout_ticks; ++k)
    REQUIRE_FALSE(mon2.check(rig.in).active());
  CHECK(name(mon2.check(rig.in)) == "master_silent");
  // Not coupled: a silent master does not matter.
  Monitoring mon3(rig.model, rig.params);
  rig.in.master_required = false;
  for (int k = 0; k < 1000; ++k) REQUIRE_FALSE(mon3.check(rig.in).active());
}

TEST_CASE("A homing latch is not an encoder jump") {
  Rig rig;
  rig.flags[2] = 0;  // joint 3 not yet homed
  Monitoring mon(rig.model, rig.params);
  mon.check(rig.in);
  rig.flags[2] = joint_flags::kHomed;  // latched: its angle's zero moves by a lot
  rig.q[2] += 1.0;
  rig.q_sd[2] += 1.0;
  CHECK_FALSE(mon.check(rig.in).active());
  rig.q[2] += 0.1;  // but a jump after that is one
  rig.q_sd[2] += 0.1;
  CHECK(name(mon.check(rig.in)) == "encoder_jump:j3");
}

TEST_CASE("The first fault stays latched until reset") {
  Rig rig;
  Monitoring mon(rig.model, rig.params);
  rig.flags[0] |= joint_flags::kFaultDrive;
  mon.check(rig.in);
  rig.flags[0] = joint_flags::kHomed;
  rig.in.contact_force = 50.0;
  CHECK(name(mon.check(rig.in)) == "drive_fault:j1");
  CHECK(name(mon.current()) == "contact_force");
  rig.in.contact_force = 0.0;
  mon.reset();
  CHECK_FALSE(mon.check(rig.in).active());
}

TEST_CASE("Task-space error: a fault once over its bound for longer than its time") {
  // Oracle: the parameters themselves. time / dt = 100 ticks over the bound are allowed;
  // the 101st consecutive one (the error then lasted 0.1 s after the first) is the fault.
  Rig rig;
  rig.params.task_space_error_limit = 0.02;
  rig.params.task_space_orientation_limit = 0.1;
  rig.params.task_space_error_time = 0.1;
  const int allowed = 100;  // 0.1 s / 1 ms
  rig.in.task_space = true;

  SECTION("position: just below the bound never trips, above it trips after the time") {
    Monitoring mon(rig.model, rig.params);
    rig.in.task_space_error = 0.0199;
    for (int k = 0; k < 5000; ++k) REQUIRE_FALSE(mon.check(rig.in).active());
    rig.in.task_space_error = 0.0201;
    for (int k = 0; k < allowed; ++k) REQUIRE_FALSE(mon.check(rig.in).active());
    const Fault& f = mon.check(rig.in);
    CHECK(name(f) == "task_space_error");
    CHECK(f.value == 0.0201);
    CHECK(f.limit == 0.02);
  }
  SECTION("orientation alone trips the same way") {
    Monitoring mon(rig.model, rig.params);
    rig.in.task_space_orientation_error = 0.11;
    for (int k = 0; k < allowed; ++k) REQUIRE_FALSE(mon.check(rig.in).active());
    const Fault& f = mon.check(rig.in);
    CHECK(name(f) == "task_space_error");
    CHECK(f.value == 0.11);
    CHECK(f.limit == 0.1);
  }
  SECTION("the time counts consecutive ticks: one tick back within the bound restarts it") {
    Monitoring mon(rig.model, rig.params);
    for (int round = 0; round < 20; ++round) {
      rig.in.task_space_error = 0.05;
      for (int k = 0; k < allowed; ++k) REQUIRE_FALSE(mon.check(rig.in).active());
      rig.in.task_space_error = 0.001;
      REQUIRE_FALSE(mon.check(rig.in).active());
    }
  }
  SECTION("outside the task-space modes the error is not looked at") {
    Monitoring mon(rig.model, rig.params);
    rig.in.task_space = false;
    rig.in.task_space_error = 1.0;
    rig.in.task_space_orientation_error = 3.0;
    for (int k = 0; k < 5000; ++k) REQUIRE_FALSE(mon.check(rig.in).active());
    // ... and leaving them forgets the count.
    rig.in.task_space = true;
    for (int k = 0; k < allowed; ++k) REQUIRE_FALSE(mon.check(rig.in).active());
    rig.in.task_space = false;
    REQUIRE_FALSE(mon.check(rig.in).active());
    rig.in.task_space = true;
    for (int k = 0; k < allowed; ++k) REQUIRE_FALSE(mon.check(rig.in).active());
    CHECK(name(mon.check(rig.in)) == "task_space_error");
  }
  SECTION("a non-finite error counts as over; a RESET forgets the count") {
    Monitoring mon(rig.model, rig.params);
    rig.in.task_space_error = std::nan("");
    for (int k = 0; k < allowed; ++k) REQUIRE_FALSE(mon.check(rig.in).active());
    mon.reset();
    for (int k = 0; k < allowed; ++k) REQUIRE_FALSE(mon.check(rig.in).active());
    CHECK(name(mon.check(rig.in)) == "task_space_error");
  }
  SECTION("time 0: the first tick over is the fault") {
    rig.params.task_space_error_time = 0.0;
    Monitoring mon(rig.model, rig.params);
    rig.in.task_space_error = 0.03;
    CHECK(name(mon.check(rig.in)) == "task_space_error");
  }
}

// The encoder jump limit is factor x velocity limit x dt x (ticks between the two samples),
// at least the floor. Oracle: the URDF's velocity limit of joint 7 (2.5 rad/s) and the
// parameters, so a move at the velocity limit over the elapsed ticks is always plausible.
namespace {
double jumpLimit(const Rig& r, int joint, int ticks) {
  return std::max(
      r.params.encoder_jump_floor,
      r.params.encoder_jump_factor * r.model.limits()[joint].velocity * r.params.dt * ticks);
}
}  // namespace

TEST_CASE("Encoder jump after a stall of the board's states: the limit scales with the ticks") {
  Rig rig;
  REQUIRE(rig.model.limits()[6].velocity == 2.5);  // models/remedi_arm.urdf, joint 7
  const double v7 = rig.model.limits()[6].velocity;
  // The states of 4 ticks do not arrive; the 5th shows the motion of 5 ticks.
  const auto stall = [&](Monitoring& mon, double move) {
    REQUIRE_FALSE(mon.check(rig.in).active());
    rig.in.board_fresh = false;
    for (int k = 0; k < 4; ++k) REQUIRE_FALSE(mon.check(rig.in).active());
    rig.in.board_fresh = true;
    rig.q[6] += move;
    rig.q_sd[6] += move;
    return mon.check(rig.in);
  };
  SECTION("the issue's case: 8.2 mrad at 1.6 rad/s after 4 ticks without a state") {
    Monitoring mon(rig.model, rig.params);
    CHECK_FALSE(stall(mon, 0.0082).active());
  }
  SECTION("joint 7 at its velocity limit for 5 ticks, times the factor, is not a jump") {
    Monitoring mon(rig.model, rig.params);
    CHECK_FALSE(stall(mon, 0.99 * rig.params.encoder_jump_factor * v7 * 0.005).active());
  }
  SECTION("beyond factor x velocity limit x 5 ticks it is one") {
    Monitoring mon(rig.model, rig.params);
    const Fault& f = stall(mon, 1.01 * rig.params.encoder_jump_factor * v7 * 0.005);
    CHECK(name(f) == "encoder_jump:j7");
    CHECK(f.limit == Approx(jumpLimit(rig, 6, 5)));
  }
  SECTION("one tick after a fresh state the limit is one tick's again") {
    Monitoring mon(rig.model, rig.params);
    REQUIRE_FALSE(stall(mon, 0.0082).active());
    rig.q[6] += 0.0082;  // the same move, now within one tick
    rig.q_sd[6] += 0.0082;
    const Fault& f = mon.check(rig.in);
    CHECK(name(f) == "encoder_jump:j7");
    CHECK(f.limit == Approx(jumpLimit(rig, 6, 1)));
  }
}

TEST_CASE("Encoder jump: the board's tick counter gives the time between the samples") {
  // The PC saw a fresh state every tick, but the board ran 6 periods between two of them
  // (the PC was late): the angle moved by 6 periods of motion.
  Rig rig;
  const double v7 = rig.model.limits()[6].velocity;
  const double factor = rig.params.encoder_jump_factor;
  const auto move = [&](Monitoring& mon, std::uint64_t ticks, double dq) {
    rig.in.board_tick = 100;
    REQUIRE_FALSE(mon.check(rig.in).active());
    rig.in.board_tick = 100 + ticks;
    rig.q[6] += dq;
    rig.q_sd[6] += dq;
    return mon.check(rig.in);
  };
  SECTION("within factor x velocity limit x 6 board ticks") {
    Monitoring mon(rig.model, rig.params);
    CHECK_FALSE(move(mon, 6, 0.99 * factor * v7 * 0.006).active());
  }
  SECTION("beyond it") {
    Monitoring mon(rig.model, rig.params);
    const Fault& f = move(mon, 6, 1.01 * factor * v7 * 0.006);
    CHECK(name(f) == "encoder_jump:j7");
    CHECK(f.limit == Approx(jumpLimit(rig, 6, 6)));
  }
  SECTION("a board tick that did not advance leaves the PC's one tick") {
    Monitoring mon(rig.model, rig.params);
    CHECK(name(move(mon, 0, 1.01 * factor * v7 * 0.001)) == "encoder_jump:j7");
  }
}

TEST_CASE("Issue 15: the board's new joint flags have their own fault codes") {
  struct Case {
    std::uint16_t flag;
    const char* expected;
  };
  for (const Case& c :
       {Case{joint_flags::kFaultOverTemperature, "over_temperature:j2"},
        Case{joint_flags::kFaultHoming, "homing_fault:j2"},
        // a refused command is reported with the drive-fault bit: named as
        // the refusal (bit 9), not as a drive fault
        Case{static_cast<std::uint16_t>(joint_flags::kFaultCommand | joint_flags::kFaultDrive),
             "command_refused:j2"}}) {
    Rig rig;
    Monitoring mon(rig.model, rig.params);
    CHECK_FALSE(mon.check(rig.in).active());
    rig.flags[1] |= c.flag;
    CHECK(name(mon.check(rig.in)) == c.expected);
  }
}

TEST_CASE("Issue 15: a braked joint that moves beyond brake_slip_limit is brake_slip") {
  Rig rig;
  rig.in.tracking = false;  // drives off, brakes on
  rig.flags.fill(joint_flags::kHomed | joint_flags::kBrakeEngaged);
  Monitoring mon(rig.model, rig.params);
  REQUIRE(rig.params.brake_slip_limit == 0.01);
  CHECK_FALSE(mon.check(rig.in).active());  // the brakes engaged here: q = -0.3
  // Creeping by less than the limit, a tick at a time below the encoder-jump bound: nothing.
  for (int k = 0; k < 3; ++k) {
    rig.q[3] -= 0.003;
    CHECK_FALSE(mon.check(rig.in).active());
  }
  rig.q[3] -= 0.0015;  // 0.0105 from where the brake caught it
  const Fault& f = mon.check(rig.in);
  CHECK(name(f) == "brake_slip:j4");
  CHECK(f.value == Approx(0.0105));
  CHECK(f.limit == 0.01);
}

TEST_CASE("Issue 15: a brake released and engaged again starts from its new angle") {
  Rig rig;
  rig.in.tracking = false;
  rig.flags.fill(joint_flags::kHomed | joint_flags::kBrakeEngaged);
  Monitoring mon(rig.model, rig.params);
  CHECK_FALSE(mon.check(rig.in).active());
  rig.flags[1] = joint_flags::kHomed;  // joint 2 released (Relax): it may move
  for (int k = 0; k < 10; ++k) {
    rig.q[1] += 0.004;
    CHECK_FALSE(mon.check(rig.in).active());
  }
  rig.flags[1] |= joint_flags::kBrakeEngaged;  // caught again, 0.04 rad further
  CHECK_FALSE(mon.check(rig.in).active());
  rig.q[1] += 0.004;
  CHECK_FALSE(mon.check(rig.in).active());
  rig.q[1] += 0.004;
  CHECK_FALSE(mon.check(rig.in).active());  // 0.008 from where it was caught again
  rig.q[1] += 0.003;
  CHECK(name(mon.check(rig.in)) == "brake_slip:j2");
}

TEST_CASE("Issue 15: a moment at the tip that no tip contact makes is ft_implausible") {
  Rig rig;
  Monitoring mon(rig.model, rig.params);
  REQUIRE(rig.params.tip_moment_limit == 1.0);
  rig.in.tip_moment = 0.99;
  CHECK_FALSE(mon.check(rig.in).active());
  rig.in.drives_active = false;  // like the contact force: not with drives off
  rig.in.tip_moment = 1.5;
  CHECK_FALSE(mon.check(rig.in).active());
  rig.in.drives_active = true;
  CHECK(name(mon.check(rig.in)) == "ft_implausible");
}

TEST_CASE("A haptic device jump is haptic_jump in Remote Examination only, with its step") {
  Rig rig;
  rig.in.master_jump = true;
  rig.in.master_step = 0.04;
  rig.in.master_step_limit = 0.005;
  Monitoring idle(rig.model, rig.params);  // not in Remote Examination: the arm ignores x_m
  CHECK_FALSE(idle.check(rig.in).active());
  rig.in.master_in_use = true;
  Monitoring mon(rig.model, rig.params);
  const Fault& f = mon.check(rig.in);
  CHECK(name(f) == "haptic_jump");
  CHECK(f.value == 0.04);
  CHECK(f.limit == 0.005);
  rig.in.master_jump = false;  // one jumped sample is enough: latched
  CHECK(name(mon.check(rig.in)) == "haptic_jump");
}
