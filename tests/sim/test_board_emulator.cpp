// The emulated board over UDP on loopback against the in-process simulated board: same
// commands, same states, bit for bit (lockstep); and the board-side watchdog (realtime).
#include <catch2/catch.hpp>

#include <atomic>
#include <cmath>
#include <thread>

#include "remedi/hal/udp_joints_controller.hpp"
#include "remedi/scenarios/arm_params_yaml.hpp"
#include "remedi/scenarios/params_yaml.hpp"
#include "remedi/scenarios/yaml_util.hpp"
#include "remedi/sim/board_emulator.hpp"
#include "remedi/sim/tissue.hpp"
#include "support/mujoco_fixture.hpp"
#include "support/sim_board.hpp"

using namespace remedi;

namespace {

struct Board : test::SimBoard {
  Board() : SimBoard(99) {}
};

void storePort(std::uint16_t port, void* user) {
  static_cast<std::atomic<int>*>(user)->store(port);
}

// Runs an emulator thread on an ephemeral loopback port; stops it on destruction.
struct EmulatorThread {
  Board emulated;
  std::atomic<bool> stop{false};
  std::atomic<int> port{0};
  sim::EmulatorReport report;
  std::thread thread;
  explicit EmulatorThread(bool lockstep, double hold_ms = 10, double brake_ms = 100) {
    sim::EmulatorOptions o;
    o.endpoint.listen_host = "127.0.0.1";
    o.lockstep = lockstep;
    o.hold_after_ms = hold_ms;
    o.brake_after_ms = brake_ms;
    o.stop = &stop;
    o.duration_s = 30.0;  // a bound, whatever happens
    o.on_listening = storePort;
    o.user = &port;
    thread = std::thread([this, o] {
      sim::BoardEmulator emulator(emulated.board, o);
      report = emulator.run();
    });
    for (int k = 0; k < 2000 && port.load() == 0; ++k) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    REQUIRE(port.load() != 0);
  }
  ~EmulatorThread() {
    stop = true;
    thread.join();
  }
};

hal::JointsCommand sineCommand(const Vector7d& q0, int k) {
  hal::JointsCommand c;
  c.sequence = static_cast<std::uint32_t>(k + 1);
  c.c_js = JointSpaceCommand::kTrack;
  const double w = 2.0 * 3.141592653589793 * 0.5;
  c.q_sd = q0 + Vector7d::Constant(0.05 * std::sin(w * 0.001 * k));
  c.dq_ff = Vector7d::Constant(0.05 * w * std::cos(w * 0.001 * k));
  return c;
}

}  // namespace

TEST_CASE_METHOD(test::MujocoTest,
                 "Lockstep over UDP gives the in-process board's states bit for bit") {
  EmulatorThread emu(true);
  hal::UdpJointsControllerConfig cfg;
  cfg.board_port = static_cast<std::uint16_t>(emu.port.load());
  cfg.receive_wait_us = 200000;  // lockstep: wait for the state of the command just sent
  hal::UdpJointsController udp(cfg);
  REQUIRE(udp.configure() == hal::HalStatus::kOk);
  REQUIRE(udp.activate() == hal::HalStatus::kOk);

  Board local;
  REQUIRE(local.board.configure() == hal::HalStatus::kOk);
  REQUIRE(local.board.activate() == hal::HalStatus::kOk);
  hal::JointsState a, b;
  int compared = 0;
  for (int k = 0; k < 1500; ++k) {
    REQUIRE(udp.read(a) == hal::HalStatus::kOk);
    REQUIRE(local.board.read(b) == hal::HalStatus::kOk);
    // Everything the PC side knows is equal, to the bit.
    REQUIRE(a.q_s == b.q_s);
    REQUIRE(a.dq_s == b.dq_s);
    REQUIRE(a.tau_d == b.tau_d);
    REQUIRE(a.joint_flags == b.joint_flags);
    REQUIRE(a.digital_inputs == b.digital_inputs);
    REQUIRE(a.ft.wrench_ft == b.ft.wrench_ft);
    REQUIRE(a.c_js == b.c_js);
    ++compared;
    const hal::JointsCommand cmd = sineCommand(local.q_init, k);
    REQUIRE(udp.write(cmd) == hal::HalStatus::kOk);
    REQUIRE(local.board.write(cmd) == hal::HalStatus::kOk);
  }
  CHECK(compared == 1500);
  // The last command's state too (reading it waits until the emulator has stepped).
  REQUIRE(udp.read(a) == hal::HalStatus::kOk);
  REQUIRE(local.board.read(b) == hal::HalStatus::kOk);
  CHECK(a.q_s == b.q_s);
}

TEST_CASE_METHOD(test::MujocoTest, "A silent PC: the emulated board holds, then brakes") {
  EmulatorThread emu(false, 10.0, 100.0);
  hal::UdpJointsControllerConfig cfg;
  cfg.board_port = static_cast<std::uint16_t>(emu.port.load());
  hal::UdpJointsController udp(cfg);
  REQUIRE(udp.configure() == hal::HalStatus::kOk);
  REQUIRE(udp.activate() == hal::HalStatus::kOk);
  hal::JointsState s;
  udp.read(s);
  // 300 ms of tracking at 1 kHz, then silence.
  for (int k = 0; k < 300; ++k) {
    udp.read(s);
    udp.write(sineCommand(emu.emulated.q_init, k));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  emu.stop = true;
  emu.thread.join();
  emu.thread = std::thread([] {});
  INFO(sim::emulatorReportJson(emu.report, false));
  CHECK(emu.report.watchdog_holds >= 1);
  CHECK(emu.report.watchdog_brakes == 1);
  CHECK(emu.emulated.board.firmware().mode() == JointSpaceCommand::kDrivesOff);
  hal::JointsState last;
  emu.emulated.board.read(last);
  CHECK(last.anyBrakeEngaged());
  CHECK_FALSE(last.allEnabled());
}
