// The arm manager in the runner, at the level of the library: the new vocabulary read into
// SI and written back, the new expectation statistics against direct computations, the
// Cartesian reference against its formulas, the tick against the allocation counter, and
// a lockstep run over UDP against the emulated board against the same run in process.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <thread>

#include "remedi/controller/admittance.hpp"
#include "remedi/hal/udp_joints_controller.hpp"
#include "remedi/scenarios/runner.hpp"
#include "remedi/scenarios/yaml_util.hpp"
#include "remedi/sim/board_emulator.hpp"
#include "remedi/sim/sim_joints_controller.hpp"
#include "remedi/sim/tissue.hpp"
#include "support/alloc_counter.hpp"
#include "support/mujoco_fixture.hpp"

using namespace remedi;
using namespace remedi::scenarios;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

fs::path tmpDir() {
  const fs::path dir = fs::temp_directory_path() / ("remedi_arm_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

Scenario load(const std::string& name, const std::string& text, LoadOptions opt = {}) {
  const fs::path p = tmpDir() / name;
  std::ofstream(p) << text;
  opt.root = REMEDI_TEST_ROOT;
  return loadScenario(p.string(), opt);
}

std::vector<std::string> lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const auto comma = line.find(',', start);
    out.push_back(line.substr(start, comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

// The simulated plant side as runScenario() builds it, for runs driven tick by tick here.
struct SimSide : PlantSide {
  sim::SimJointsController& board;
  sim::TissueContact& tissue;
  SimSide(sim::SimJointsController& b, sim::TissueContact& t) : board(b), tissue(t) {}
  void setDigitalInput(std::uint32_t bit, bool on) override { board.setDigitalInput(bit, on); }
  void setPush(const Vector3d& f) override { tissue.setPush(f); }
  void injectFault(const FaultEvent& f) override {
    if (f.type == FaultType::kDrive) board.injectDriveFault(f.joint, sim::DriveFault::kDriveError);
  }
  void groundTruth(GroundTruth& out) const override {
    out.fc_S0 = tissue.truth().f_S0;
    out.indent = tissue.truth().in_contact ? tissue.truth().indentation : 0.0;
  }
};

// A scenario on the simulated arm, run to the end tick by tick: every row kept, and the
// allocations of every tick after the first 10 (warm-up) counted.
struct CountedRun {
  sim::Plant plant;
  sim::TissueContact tissue;
  sim::SimJointsController board;
  SimSide side;
  RunOptions options;
  std::unique_ptr<ScenarioRun> run;
  std::vector<LogRow> rows;
  std::size_t allocations = 0;

  CountedRun(const Scenario& sc, const std::string& name)
      : plant(sc.scene_path),
        tissue(plant, sc.patient),
        board(plant, *sc.model, sc.firmware, sc.plant, sc.seed),
        side(board, tissue) {
    board.reset(sc.q0, true);
    options.out_dir = (tmpDir() / name).string();
    // The rows formatted in the tick, so that every allocation of the process is the tick's:
    // a writer thread would add the sanitizer runtime's own bookkeeping on that thread
    // (tests/scenarios/test_log_writer_thread.cpp covers the threaded log).
    options.log_thread = LogThread::kCaller;
    run = std::make_unique<ScenarioRun>(sc, board, &side, options);
    REQUIRE(board.configure() == hal::HalStatus::kOk);  // by hand: runLoop() is not ticking it
    REQUIRE(board.activate() == hal::HalStatus::kOk);
    run->start();
    for (int k = 0; k < 10; ++k) run->tick();
    rows.reserve(static_cast<std::size_t>(sc.ticks) + 1);
    test::AllocationCounter counter;
    while (run->tick()) rows.push_back(run->lastRow());
    allocations = counter.count();
  }
};

}  // namespace

TEST_CASE("Arm-manager events and keys are read into SI and written back") {
  const Scenario sc = load("vocab.yaml", R"yaml(duration: 3
initial: power_off
timeline:
  - {t: 0, event: input, arm_secured: true}
  - {t: 0.1, event: rccs, command: STARTUP}
  - {t: 0.2, event: reference, offset_mm: [0, 10, -20], rotation_deg: [0, 0, 30], duration: 0.5}
  - {t: 0.3, event: reference, position_m: [0.6, 0.2, 0.05], orientation: [0, 1, 0, 0], duration: 0}
  - {t: 0.4, event: admittance, enabled: false, stiffness_N_m: 300, damping_Nms_rad: 2}
  - {t: 0.5, event: push, force_N: [1, 2, 3], duration: 0.25}
  - {t: 0.6, event: tool, mass_kg: 0.5, com_mm: [0, 5, 80], declare: false}
  - {t: 0.7, event: fault, type: encoder_jump, joint: 4, jump_deg: 2}
  - {t: 0.8, event: fault, type: board_silent}
  - {t: 0.9, event: features, gravity_compensation: false}
controller:
  admittance: {mass: 3}
  monitoring: {following_error_limit_deg: 2}
expect:
  - {signal: state, stat: in_order, equals: [Startup, Active.WaitForArmUnsecure]}
  - {signal: state, equals: Failure, stat: latency, since: {signal: "norm(f)", above_N: 40}, within: 0.002}
  - {signal: drives, below: 0.5, stat: latency, since: 0.5, within: 0.002}
  - {signal: state, equals: Active.RestMode, stat: enters_only_when, when: {signal: arm_secured, equals: 1}}
  - {signal: "distance(tip, sd)", stat: max, below_mm: 3}
  - {signal: fault, equals: "", stat: stays}
)yaml");
  CHECK(sc.pc_side == PcSide::kArmManager);
  CHECK(sc.initial == InitialCondition::kPowerOff);
  CHECK(sc.q0 == sc.q_park);  // the arm manager powers on at the parking support
  CHECK(sc.initial_state == ArmState::kStartup);
  REQUIRE(sc.timeline.size() == 10);
  CHECK(std::get<RccsEvent>(sc.timeline[1].action).command == RccsCommand::kStartup);
  const auto& ref = std::get<ReferenceEvent>(sc.timeline[2].action);
  CHECK(ref.position_mode == ReferenceEvent::Position::kOffset);
  CHECK(ref.position.isApprox(Vector3d(0, 0.01, -0.02)));
  CHECK(ref.rotation_mode == ReferenceEvent::Rotation::kRelative);
  CHECK(ref.rotation.z() == Approx(30 * kDeg));
  CHECK(ref.duration_s == 0.5);
  const auto& abs = std::get<ReferenceEvent>(sc.timeline[3].action);
  CHECK(abs.position_mode == ReferenceEvent::Position::kAbsolute);
  CHECK(abs.rotation_mode == ReferenceEvent::Rotation::kAbsolute);
  CHECK(abs.orientation.x() == 1.0);
  const auto& adm = std::get<AdmittanceEvent>(sc.timeline[4].action);
  CHECK(adm.enabled == 0);
  CHECK(adm.stiffness == 300.0);
  CHECK(adm.damping_o == 2.0);
  CHECK(std::isnan(adm.mass));
  CHECK(std::get<PushEvent>(sc.timeline[5].action).force == Vector3d(1, 2, 3));
  CHECK(std::get<PushEvent>(sc.timeline[5].action).duration_s == 0.25);
  const auto& tool = std::get<ToolEvent>(sc.timeline[6].action);
  CHECK(tool.com.isApprox(Vector3d(0, 0.005, 0.08)));
  CHECK_FALSE(tool.declare);
  const auto& jump = std::get<FaultEvent>(sc.timeline[7].action);
  CHECK(jump.type == FaultType::kEncoderJump);
  CHECK(jump.joint == 3);
  CHECK(jump.jump_rad == Approx(2 * kDeg));
  CHECK(std::get<FaultEvent>(sc.timeline[8].action).joint == -1);
  CHECK(sc.timeline[8].line == 12);
  // controller: merged onto models/controller.yaml
  CHECK(sc.controller.admittance.mass == 3.0);
  CHECK(sc.controller.admittance.stiffness == 500.0);
  CHECK(sc.controller.monitoring.following_error_limit[6] == Approx(2 * kDeg));
  CHECK(sc.controller.ik.q_posture == sc.q_init);
  CHECK(sc.controller.arm.q_park == sc.q_park);
  REQUIRE(sc.expectations.size() == 6);
  CHECK(sc.expectations[0].sequence.size() == 2);
  CHECK(sc.expectations[1].since_is_condition);
  CHECK(sc.expectations[1].since.limit == 40.0);
  CHECK(sc.expectations[2].since_tick == 500);
  CHECK(sc.expectations[3].when.compare == Compare::kEquals);
  CHECK(sc.expectations[4].ref.kind == SignalRef::Kind::kDistance);
  CHECK(sc.expectations[4].limit == Approx(0.003));

  // Written back in SI, it reads back to the same scenario.
  const std::string text = resolvedScenarioYaml(sc);
  CHECK_THAT(text, Contains("pc_side: arm_manager") && Contains("initial_state: Startup") &&
                       Contains("offset_m: [0, 0.01, -0.02]") && Contains("event: fault"));
  const Scenario back = load("vocab_back.yaml", text);
  auto body = [](const std::string& s) { return s.substr(s.find('\n')); };
  CHECK(body(resolvedScenarioYaml(back)) == body(text));
  CHECK(std::get<ReferenceEvent>(back.timeline[2].action).rotation ==
        std::get<ReferenceEvent>(sc.timeline[2].action).rotation);
  CHECK(back.expectations[1].since.limit == 40.0);

  // The joint-level bench mode keeps q_init for power_off, and its state name.
  const Scenario bench =
      load("bench.yaml", "duration: 1\npc_side: joint_level\ninitial: power_off\n");
  CHECK(bench.q0 == bench.q_init);
  const Scenario re = load("re.yaml", "duration: 1\ninitial_state: Active.RemoteExamination\n");
  CHECK(re.initial_state == ArmState::kRemoteExamination);
}

TEST_CASE("Latency, stays, enters_only_when, in_order, norm and distance against direct sums") {
  Scenario sc = load("cond.yaml", R"yaml(duration: 0.02
expect:
  - {signal: state, equals: Failure, stat: latency, since: {signal: estop, above: 0.5}, within: 0.002}
  - {signal: drives, below: 0.5, stat: latency, since: 0.005, within: 0.001}
  - {signal: state, equals: Failure, stat: stays}
  - {signal: state, equals: Failure, stat: stays, to: 0.015}
  - {signal: state, equals: Active.RestMode, stat: enters_only_when, when: {signal: arm_secured, equals: 1}}
  - {signal: state, stat: in_order, equals: [Active.HoldPose, Active.Parking, Failure]}
  - {signal: state, stat: in_order, equals: [Active.Parking, Active.HoldPose, Active.Parking]}
  - {signal: "norm(fc)", stat: max, below_N: 5.01}
  - {signal: "distance(tip, sd)", stat: max, below_mm: 1}
  - {signal: fault, equals: "drive_fault:j3", stat: latency, since: 0.008, within: 0}
)yaml");
  ExpectationChecker checker(sc.expectations);
  LogRow row;
  // 0..3 HoldPose, 4..5 Parking, 6 HoldPose, 7 Parking, 8..9 RestMode (arm_secured from 9),
  // 10 Failure, 11 RestMode (secured), 12.. Failure; estop from 10; drives 0 from 7.
  using S = ArmState;
  const S states[] = {S::kHoldPose, S::kHoldPose, S::kHoldPose, S::kHoldPose,
                      S::kParking,  S::kParking,  S::kHoldPose, S::kParking,
                      S::kRestMode, S::kRestMode, S::kFailure,  S::kRestMode};
  Fault drive_j3;
  drive_j3.code = FaultCode::kDriveFault;
  drive_j3.joint = 2;
  for (int k = 0; k <= 20; ++k) {
    row.v.fill(0.0);
    row.setState(k < 12 ? states[k] : S::kFailure);
    row.v[col::kEstop] = k >= 10 ? 1.0 : 0.0;
    row.v[col::kArmSecured] = k >= 9 ? 1.0 : 0.0;
    row.v[col::kDrives] = k >= 7 ? 0.0 : 1.0;
    row.v[col::kFc + 0] = 3.0;
    row.v[col::kFc + 2] = 4.0 + 0.001 * k;  // |fc| = 5.0 .. 5.016
    row.v[col::kTip + 1] = 0.0005 * k;      // the tip drifts from sd along y
    row.setFault(k >= 9 ? drive_j3 : Fault{});
    if (k >= 9) REQUIRE(std::string(row.fault.data()) == "drive_fault:j3");
    checker.update(k, row);
  }
  const auto r = checker.results();
  REQUIRE(r.size() == 10);
  CHECK(r[0].passed);  // estop at 10, Failure at 10
  CHECK(r[0].value == Approx(0.0));
  CHECK(r[1].value == Approx(0.002));  // since 5 ms, drives 0 at 7 ms
  CHECK_FALSE(r[1].passed);
  CHECK_FALSE(r[2].passed);  // Failure at 10, left at 11
  CHECK(r[2].detail == "left at 0.011 s");
  CHECK_FALSE(r[3].passed);
  CHECK(r[4].value == Approx(0.008));  // entries at 8 (unsecured) and 11 (secured)
  CHECK_FALSE(r[4].passed);
  CHECK(r[4].detail == "2 entries, 1 without arm_secured (first at 0.008 s)");
  CHECK(r[5].passed);
  CHECK(r[5].value == Approx(0.010));
  CHECK(r[6].passed);  // Parking 4, HoldPose 6, Parking 7
  CHECK(r[6].value == Approx(0.007));
  CHECK(r[7].value == Approx(std::sqrt(9.0 + 4.02 * 4.02)));  // norm(3, 0, 4.02) at k = 20
  CHECK_FALSE(r[7].passed);
  CHECK(r[8].value == Approx(0.010));  // 0.5 mm x 20
  CHECK_FALSE(r[8].passed);
  CHECK(r[9].value == Approx(0.001));  // the fault from 9, since 8
}

TEST_CASE("The Cartesian reference follows its quintic in position and orientation") {
  const Scenario sc = load("ref.yaml", R"yaml(duration: 2
initial_state: Active.RemoteExamination
timeline:
  - {t: 0.1, event: reference, offset_mm: [10, -20, 30], rotation_deg: [0, 0, 40], duration: 0.8}
)yaml");
  ArmDriver driver(sc);
  hal::JointsState state;
  state.q_s = sc.q0;
  for (auto& f : state.joint_flags) f = joint_flags::kHomed;
  hal::JointsCommand cmd;
  driver.command(0, state, hal::HalStatus::kOk, cmd);  // startIn(RemoteExamination)
  const Vector3d x0 = driver.outputs().x_d;
  const Matrix3d R0 = driver.outputs().R_d;
  const auto& e = std::get<ReferenceEvent>(sc.timeline[0].action);
  driver.apply(e, 100, state);
  Vector3d x;
  Matrix3d R;
  auto s = [](double tau) { return tau * tau * tau * (10 - 15 * tau + 6 * tau * tau); };
  for (std::int64_t k : {100, 300, 500, 700, 900, 1500}) {
    REQUIRE(driver.reference(k, x, R));
    const double tau = std::clamp((static_cast<double>(k) - 100) / 800.0, 0.0, 1.0);
    INFO("k = " << k);
    CHECK((x - (x0 + s(tau) * e.position)).norm() < 1e-12);
    // About the probe's own z axis: R = R0 Rz(s 40 deg)
    const Matrix3d expected =
        R0 * Eigen::AngleAxisd(s(tau) * 40 * kDeg, Vector3d::UnitZ()).matrix();
    CHECK((R - expected).norm() < 1e-12);
  }
  // A step to an absolute orientation, relative to where the reference is now.
  ReferenceEvent step;
  step.rotation_mode = ReferenceEvent::Rotation::kAbsolute;
  step.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(1.0, Vector3d(1, 2, 3).normalized()));
  step.duration_s = 0.0;
  driver.apply(step, 1000, state);
  REQUIRE(driver.reference(1000, x, R));
  CHECK((R - step.orientation.toRotationMatrix()).norm() < 1e-12);
  CHECK((x - (x0 + e.position)).norm() < 1e-12);  // position kept
}

TEST_CASE_METHOD(test::MujocoTest, "A teleoperated tick allocates nothing, outages included") {
  const Scenario sc = load("teleop_tick.yaml", R"yaml(duration: 2
master:
  orientation_method: mixed
  channel: {mode: wave, latency_ms: 30, jitter_ms: 5, loss: 0.05, wave_impedance_Ns_m: 80}
  hand:
    - {t: 0, position_mm: [0, 0, 0], euler_deg: [0, 90, 90], pedal: false}
    - {t: 0.3, pedal: true}
    - {t: 1.5, position_mm: [0, 10, -20], euler_deg: [30, 90, 90]}
  regulate_force: {target_N: 3, from_s: 1.0}
timeline:
  - {t: 0.05, event: rccs, command: GOTO_INIT_POSE}
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 1.0, event: link, outage: 0.1}
expect:
  - {signal: coupled, stat: at, at: 0.5, above: 0.5}
)yaml");
  CountedRun counted(sc, "teleop_tick");
  CHECK(counted.allocations == 0);
  const RunResult r = counted.run->finish();
  REQUIRE(r.has_teleop);
  CHECK(r.teleop.couplings == 1);
  for (const auto& e : r.expectations) CHECK(e.passed);
}

TEST_CASE_METHOD(test::MujocoTest, "An arm-manager tick allocates nothing, its events included") {
  const Scenario sc = load("arm_tick.yaml", R"yaml(duration: 1
timeline:
  - {t: 0.05, event: rccs, command: GOTO_INIT_POSE}
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 0.25, event: reference, offset_mm: [0, 0, -20], rotation_deg: [0, 5, 0], duration: 0.3}
  - {t: 0.3, event: admittance, stiffness_N_m: 400, enabled: true}
  - {t: 0.35, event: push, force_N: [0, 1, 0], duration: 0.1}
  - {t: 0.4, event: features, friction_compensation: false}
  - {t: 0.9, event: fault, type: drive, joint: 3}
expect:
  - {signal: state, stat: in_order, equals: [Active.HoldPose, Active.GoToInitPose, Active.HoldPose, Active.RemoteExamination, Failure]}
  - {signal: fault, equals: "drive_fault:j3", stat: latency, since: 0.9, within: 0.002}
)yaml");
  CountedRun counted(sc, "arm_tick");
  const std::vector<LogRow>& rows = counted.rows;
  CHECK(counted.allocations == 0);
  const RunResult r = counted.run->finish();
  for (const auto& e : r.expectations) {
    INFO(e.name << ": " << e.value << " " << e.detail);
    CHECK(e.passed);
  }
  auto at = [&](double t) { return rows[static_cast<std::size_t>(std::lround(t * 1000)) - 10]; };
  CHECK(std::string(at(0.3).state) == "Active.RemoteExamination");
  CHECK(std::isfinite(at(0.3).v[col::kRef]));
  CHECK(counted.run->armDriver()->controller().admittance().params().stiffness == 400.0);
  CHECK(std::string(at(0.95).fault.data()) == "drive_fault:j3");
  CHECK(std::isnan(at(0.1).v[col::kRef]));  // Hold Pose: no reference
  requireNoWarnings(counted.plant);
}

TEST_CASE_METHOD(
    test::MujocoTest,
    "Over UDP, lockstep against the emulated board, the log equals the in-process one") {
  const Scenario sc = load("udp.yaml", R"yaml(duration: 1.5
timeline:
  - {t: 0.05, event: rccs, command: GOTO_INIT_POSE}
  - {t: 0.3, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 0.4, event: reference, offset_mm: [20, 0, 0], duration: 0.5}
expect:
  - {signal: sd_x, stat: final, equals_mm: 619.6, tolerance_mm: 2}
)yaml");
  RunOptions in_process;
  in_process.out_dir = (tmpDir() / "udp_sim").string();
  const RunResult a = runScenario(sc, in_process);
  CHECK(a.passed);
  CHECK_FALSE(a.has_link);

  // The emulator serves a board set up from the same scenario, as `remedi emulate
  // --scenario` does.
  sim::Plant plant(sc.scene_path);
  sim::TissueContact tissue(plant, sc.patient);
  sim::SimJointsController emulated(plant, *sc.model, sc.firmware, sc.plant, sc.seed);
  emulated.reset(sc.q0, true);
  std::atomic<bool> stop{false};
  std::atomic<int> port{0};
  sim::EmulatorOptions eo;
  eo.endpoint.listen_host = "127.0.0.1";
  eo.lockstep = true;
  eo.stop = &stop;
  eo.duration_s = 60.0;  // a bound, whatever happens
  eo.on_listening = [](std::uint16_t p, void* user) {
    static_cast<std::atomic<int>*>(user)->store(p);
  };
  eo.user = &port;
  std::thread thread([&] {
    sim::BoardEmulator emulator(emulated, eo);
    emulator.run();
  });
  for (int i = 0; i < 500 && port.load() == 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  REQUIRE(port.load() != 0);
  hal::UdpJointsControllerConfig cfg;
  cfg.board_host = "127.0.0.1";
  cfg.board_port = static_cast<std::uint16_t>(port.load());
  // Lockstep is about equal logs, not timing: wait as long as a loaded CI machine needs
  // for each echo (at 5 ms, one late reply under ctest -j2 and a parallel build cost a tick).
  cfg.receive_wait_us = 200000;
  hal::UdpJointsController udp(cfg);
  RunOptions over_udp;
  over_udp.out_dir = (tmpDir() / "udp_link").string();
  over_udp.link_stats = &udp.stats();
  const RunResult b = runScenario(sc, udp, nullptr, over_udp);
  udp.deactivate();
  stop.store(true);
  thread.join();
  CHECK(b.passed);
  REQUIRE(b.has_link);
  CHECK(b.link.accepted >= 1501);
  CHECK(b.link.lost == 0);
  CHECK(b.metrics.hal_errors == 0);

  const auto la = lines(fs::path(in_process.out_dir) / "log.csv");
  const auto lb = lines(fs::path(over_udp.out_dir) / "log.csv");
  REQUIRE(la.size() == lb.size());
  const auto header = cells(la[0]);
  for (std::size_t r = 0; r < la.size(); ++r) {
    const auto ca = cells(la[r]), cb = cells(lb[r]);
    REQUIRE(ca.size() == cb.size());
    for (std::size_t c = 0; c < ca.size(); ++c) {
      // No plant behind the link: its ground truth is nan there.
      if (header[c].rfind("fc_", 0) == 0 || header[c] == "indent") continue;
      INFO("row " << r << " column " << header[c]);
      REQUIRE(ca[c] == cb[c]);
    }
  }
  std::ifstream s(fs::path(over_udp.out_dir) / "summary.json");
  const std::string json((std::istreambuf_iterator<char>(s)), std::istreambuf_iterator<char>());
  CHECK_THAT(json, Contains("\"link\"") && Contains("\"rtt_s\"") && Contains("\"accepted\""));
}
