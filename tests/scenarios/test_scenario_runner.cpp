// The runner's parts against independent computations: the CSV number format against
// printf, the reference profiles against their formulas, the expectation statistics
// against direct sums, and the tick against the allocation counter.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include "remedi/scenarios/runner.hpp"
#include "remedi/scenarios/yaml_util.hpp"
#include "remedi/sim/sim_joints_controller.hpp"
#include "remedi/sim/tissue.hpp"
#include "support/alloc_counter.hpp"
#include "support/mujoco_fixture.hpp"

using namespace remedi;
using namespace remedi::scenarios;
namespace fs = std::filesystem;

namespace {

fs::path tmpDir() {
  const fs::path dir = fs::temp_directory_path() / ("remedi_runner_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

Scenario load(const std::string& name, const std::string& text) {
  const fs::path p = tmpDir() / name;
  std::ofstream(p) << text;
  LoadOptions opt;
  opt.root = REMEDI_TEST_ROOT;
  return loadScenario(p.string(), opt);
}

std::vector<std::string> lines(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::string cell(const std::string& line, int index) {
  std::size_t start = 0;
  for (int i = 0; i < index; ++i) start = line.find(',', start) + 1;
  return line.substr(start, line.find(',', start) - start);
}

// A board that writes its lifecycle into `events` ('c'onfigure, 'a'ctivate, 'r'ead,
// 'w'rite, 'd'eactivate) and can fail to configure or throw inside a read().
class RecordingBoard : public hal::JointsController {
 public:
  std::string events;
  bool fail_configure = false;
  int throw_at_read = -1;  // the read (0-based) that throws, -1 none

  hal::HalStatus configure() override {
    events += 'c';
    return fail_configure ? hal::HalStatus::kError : hal::HalStatus::kOk;
  }
  hal::HalStatus activate() override {
    events += 'a';
    active_ = true;
    return hal::HalStatus::kOk;
  }
  hal::HalStatus deactivate() override {
    events += 'd';
    active_ = false;
    return hal::HalStatus::kOk;
  }
  hal::HalStatus read(hal::JointsState& state) override {
    events += 'r';
    if (!active_) return hal::HalStatus::kNotActive;
    if (reads_++ == throw_at_read) throw std::runtime_error("the board's driver threw");
    state.sequence_echo = sequence_;
    return hal::HalStatus::kOk;
  }
  hal::HalStatus write(const hal::JointsCommand& command) override {
    events += 'w';
    if (!active_) return hal::HalStatus::kNotActive;
    sequence_ = command.sequence;
    return hal::HalStatus::kOk;
  }

 private:
  bool active_ = false;
  int reads_ = 0;
  std::uint32_t sequence_ = 0;
};

std::string ticks(int n) {
  std::string s;
  for (int k = 0; k < n; ++k) s += "rw";
  return s;
}

}  // namespace

TEST_CASE("The loop brings the board up before the first tick and down after the last") {
  const Scenario sc = load("lifecycle.yaml", "duration: 0.05\npc_side: joint_level\n");
  RecordingBoard board;
  RunOptions opt;
  opt.out_dir = (tmpDir() / "lifecycle").string();
  const RunResult r = runScenario(sc, board, nullptr, opt);
  CHECK(r.ticks == 51);
  CHECK(r.metrics.hal_errors == 0);
  CHECK(board.events == "ca" + ticks(51) + "d");
}

TEST_CASE("A board that throws inside a tick is deactivated before the error goes on") {
  const Scenario sc = load("throwing.yaml", "duration: 0.05\npc_side: joint_level\n");
  RecordingBoard board;
  board.throw_at_read = 10;
  RunOptions opt;
  opt.out_dir = (tmpDir() / "throwing").string();
  CHECK_THROWS_WITH(runScenario(sc, board, nullptr, opt), "the board's driver threw");
  CHECK(board.events == "ca" + ticks(10) + "r" + "d");
}

TEST_CASE("A board that does not come up is refused, deactivated, and nothing is written") {
  const Scenario sc = load("absent.yaml", "duration: 0.05\npc_side: joint_level\n");
  RecordingBoard board;
  board.fail_configure = true;
  RunOptions opt;
  opt.out_dir = (tmpDir() / "absent").string();
  fs::remove_all(opt.out_dir);
  CHECK_THROWS_AS(runScenario(sc, board, nullptr, opt), std::runtime_error);
  CHECK(board.events == "cd");
  CHECK_FALSE(fs::exists(fs::path(opt.out_dir) / "log.csv"));
}

TEST_CASE("An output folder another run holds: the board goes down again, untouched") {
  const Scenario sc = load("locked.yaml", "duration: 0.05\npc_side: joint_level\n");
  RecordingBoard board;
  RunOptions opt;
  opt.out_dir = (tmpDir() / "locked").string();
  fs::create_directories(opt.out_dir);
  const FolderLock other_run(opt.out_dir);
  CHECK_THROWS_AS(runScenario(sc, board, nullptr, opt), InputError);
  CHECK(board.events == "cad");
}

TEST_CASE("A hook that throws ends the loop with the board deactivated") {
  const Scenario sc = load("hook.yaml", "duration: 0.05\npc_side: joint_level\n");
  RecordingBoard board;
  RunOptions opt;
  opt.out_dir = (tmpDir() / "hook").string();
  ScenarioRun run(sc, board, nullptr, opt);
  LoopHooks hooks;
  int seen = 0;
  hooks.after_tick = [&](ScenarioRun&) {
    if (++seen == 5) throw std::runtime_error("the video died");
    return true;
  };
  bool after_ticks = false;
  hooks.after_ticks = [&](ScenarioRun&) { after_ticks = true; };
  CHECK_THROWS_WITH(runLoop(run, hooks), "the video died");
  CHECK(board.events == "ca" + ticks(5) + "d");
  CHECK_FALSE(after_ticks);

  // A hook that says stop ends the run there, as a snapshot does; the board goes down.
  RecordingBoard board2;
  opt.out_dir = (tmpDir() / "hook_stop").string();  // `run` still holds its folder's lock
  ScenarioRun run2(sc, board2, nullptr, opt);
  hooks.after_tick = [&](ScenarioRun& r) { return r.lastRow().v[col::kT] < 0.0195; };
  const RunResult result = runLoop(run2, hooks);
  CHECK(result.ticks == 21);  // t = 0 .. 0.020 s: the tick that said stop ran
  CHECK(board2.events == "ca" + ticks(21) + "d");
  CHECK(after_ticks);
}

TEST_CASE("log.csv numbers are printf's %.9g byte for byte") {
  const fs::path p = tmpDir() / "format.csv";
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> mantissa(-10.0, 10.0);
  std::uniform_int_distribution<int> exponent(-12, 12);
  std::vector<double> values = {0.0, -0.0, 1.0, 0.001, 1e-300, 123456789.0, 1234567891.0};
  for (int i = 0; i < 2000; ++i) values.push_back(mantissa(rng) * std::pow(10.0, exponent(rng)));
  {
    CsvLogWriter w(p.string(), 8192);  // small buffer: many flushes
    LogRow row;
    test::AllocationCounter counter;  // writing and flushing rows allocates nothing
    for (double v : values) {
      row.v.fill(v);
      w.write(row);
    }
    CHECK(counter.count() == 0);
    CHECK(w.rows() == values.size());
  }
  const auto text = lines(p);
  REQUIRE(text.size() == values.size() + 1);
  CHECK(text[0] == csvHeader());
  for (std::size_t i = 0; i < values.size(); ++i) {
    char expected[64];
    std::snprintf(expected, sizeof expected, "%.9g", values[i]);
    INFO(values[i]);
    REQUIRE(cell(text[i + 1], 0) == expected);
    REQUIRE(cell(text[i + 1], 5) == expected);
  }
  LogRow nan_row;
  nan_row.v.fill(-std::numeric_limits<double>::quiet_NaN());
  {
    CsvLogWriter w(p.string());
    w.write(nan_row);
  }
  CHECK(cell(lines(p)[1], 3) == "nan");  // never "-nan"
}

TEST_CASE("Joint references follow the quintic and sinusoid formulas") {
  Scenario sc = load("profiles.yaml", "duration: 1\n");
  JointLevelDriver d;
  d.start(sc);
  hal::JointsState state;
  hal::JointsCommand cmd;
  JointMoveEvent move;
  move.joints = 0b0000001;
  move.q[0] = 0.3;
  move.duration_s = 0.8;
  d.apply(move, 100);
  const double q0 = sc.q0[0], dq = 0.3 - q0;
  auto at = [&](std::int64_t k) {
    d.command(k, state, cmd);
    return std::pair{cmd.q_sd[0], cmd.dq_ff[0]};
  };
  CHECK(at(100).first == Approx(q0));
  CHECK(at(100).second == 0.0);
  CHECK(at(500).first == Approx(q0 + 0.5 * dq));      // symmetric
  CHECK(at(500).second == Approx(1.875 * dq / 0.8));  // peak velocity of the quintic
  CHECK(at(900).first == Approx(0.3));
  CHECK(at(900).second == 0.0);
  CHECK(at(1000).first == Approx(0.3));
  // The velocity feed-forward is the derivative of the position.
  const double numeric = (at(301).first - at(299).first) / 0.002;
  CHECK(at(300).second == Approx(numeric).epsilon(1e-5));
  CHECK(cmd.q_sd[1] == sc.q0[1]);  // other joints hold

  JointSineEvent sine;
  sine.joints = 0b0000010;
  sine.amplitude[1] = 0.1;
  sine.frequency_hz[1] = 2.0;
  sine.phase[1] = 0.3;
  d.apply(sine, 200);
  const double w = 2 * std::numbers::pi * 2.0;
  d.command(325, state, cmd);
  CHECK(cmd.q_sd[1] == Approx(sc.q0[1] + 0.1 * std::sin(w * 0.125 + 0.3)));
  CHECK(cmd.dq_ff[1] == Approx(0.1 * w * std::cos(w * 0.125 + 0.3)));

  // Leaving Track: the reference follows the measured angles, then restarts from them.
  state.q_s = Vector7d::Constant(0.01);
  d.apply(JointCommandEvent{JointSpaceCommand::kHold}, 400, state);
  d.command(400, state, cmd);
  CHECK(cmd.c_js == JointSpaceCommand::kHold);
  CHECK(cmd.q_sd == state.q_s);
  d.apply(JointCommandEvent{JointSpaceCommand::kTrack}, 450, state);
  d.command(600, state, cmd);
  CHECK(cmd.q_sd == state.q_s);
  CHECK(cmd.dq_ff.isZero());

  d.apply(FeaturesEvent{0, -1});
  d.command(601, state, cmd);
  CHECK(cmd.features == features::kGravityCompensation);
}

TEST_CASE("Expectation statistics match direct computations over their window") {
  Scenario sc = load("stats.yaml", R"(duration: 0.01
pc_side: joint_level
expect:
  - {signal: q2, stat: max, from: 0.002, to: 0.005, below_rad: 10}
  - {signal: q2, stat: min, from: 0.002, to: 0.005, above_rad: 3}
  - {signal: q2, stat: rms, from: 0.002, to: 0.005, below_rad: 4}
  - {signal: q2, stat: mean, below_rad: 100}
  - {signal: q2, stat: final, to: 0.007, equals_rad: 7, tolerance_rad: 0}
  - {signal: q2, stat: at, at: 0.003, equals_rad: 3}
  - {signal: following_error, joints: [1, 3], stat: max_abs, below_rad: 0.5}
  - {signal: state, stat: always, equals: JointLevel}
  - {signal: state, stat: never, equals: JointLevel, from: 0.004}
)");
  ExpectationChecker checker(sc.expectations);
  LogRow row;
  row.setJointLevelState();
  for (int k = 0; k <= 10; ++k) {
    row.v.fill(0.0);
    row.v[col::kQ + 1] = k;           // q2 = k
    row.v[col::kQd + 0] = 0.1 * k;    // following error joint 1 = 0.1 k
    row.v[col::kQd + 2] = -0.05 * k;  // joint 3 = -0.05 k
    checker.update(k, row);
  }
  const auto r = checker.results();
  REQUIRE(r.size() == 9);
  CHECK(r[0].value == 5.0);
  CHECK(r[1].value == 2.0);
  CHECK(r[2].value == Approx(std::sqrt((4.0 + 9 + 16 + 25) / 4)));
  CHECK(r[2].passed);
  CHECK(r[3].value == 5.0);
  CHECK(r[4].value == 7.0);
  CHECK(r[4].passed);
  CHECK(r[5].value == 3.0);
  CHECK(r[5].passed);
  CHECK(r[6].value == Approx(1.0));  // worst joint: joint 1 at k = 10
  CHECK(r[6].detail == "worst joint 1");
  CHECK_FALSE(r[6].passed);
  CHECK(r[7].passed);
  CHECK_FALSE(r[8].passed);
  CHECK(r[8].value == Approx(0.004));  // first seen at the window's start
}

TEST_CASE_METHOD(test::MujocoTest, "A run's tick allocates nothing and its events reach the log") {
  const Scenario sc = load("tick.yaml", R"(duration: 1
pc_side: joint_level
timeline:
  - {t: 0.1, event: joint_sine, amplitude_deg: 1, frequency_hz: 1}
  - {t: 0.2, event: features, friction_compensation: false}
  - {t: 0.3, event: input, arm_secured: true}
  - {t: 0.5, event: joint_command, mode: drives_off}
  - {t: 0.7, event: joint_command, mode: relax}
  - {t: 0.8, event: joint_command, mode: hold}
  - {t: 0.95, event: input, emergency_button: true}
expect:
  - {signal: following_error, stat: rms, below_mrad: 1}
  - {signal: state, stat: reaches, equals: JointLevel}
)");
  sim::Plant plant(sc.scene_path);
  sim::TissueContact tissue(plant, sc.patient);  // as runScenario() builds it
  sim::SimJointsController board(plant, *sc.model, sc.firmware, sc.plant, sc.seed);
  board.reset(sc.q0, true);
  struct Side : PlantSide {
    sim::SimJointsController& b;
    explicit Side(sim::SimJointsController& board_) : b(board_) {}
    void setDigitalInput(std::uint32_t bit, bool on) override { b.setDigitalInput(bit, on); }
    void groundTruth(GroundTruth& out) const override { out = GroundTruth{}; }
  } side(board);
  RunOptions opt;
  opt.out_dir = (tmpDir() / "tick").string();
  // The rows formatted in the tick: every allocation of the process is then the tick's (a
  // writer thread would add the sanitizer runtime's own on that thread).
  opt.log_thread = LogThread::kCaller;
  ScenarioRun run(sc, board, &side, opt);
  REQUIRE(board.configure() == hal::HalStatus::kOk);  // by hand: runLoop() is not ticking it
  REQUIRE(board.activate() == hal::HalStatus::kOk);
  run.start();
  for (int k = 0; k < 10; ++k) run.tick();
  std::size_t allocations = 0;
  std::vector<LogRow> rows;
  rows.reserve(1001);
  {
    test::AllocationCounter counter;
    while (run.tick()) {
      rows.push_back(run.lastRow());  // reserved: no allocation
    }
    allocations = counter.count();
  }
  CHECK(allocations == 0);
  const RunResult r = run.finish();
  CHECK(r.ticks == 1001);
  CHECK(r.log_rows == 1001);
  auto at = [&](double t) { return rows[static_cast<std::size_t>(std::lround(t * 1000)) - 10]; };
  CHECK(at(0.29).v[col::kArmSecured] == 0.0);
  CHECK(at(0.301).v[col::kArmSecured] == 1.0);  // read one tick after it was set
  CHECK(at(0.301).v[col::kEstop] == 0.0);
  CHECK(at(0.45).v[col::kDrives] == 1.0);
  CHECK(at(0.6).v[col::kDrives] == 0.0);
  CHECK(at(0.6).v[col::kBrakes] == 1.0);
  CHECK(at(0.75).v[col::kBrakes] == 0.0);
  CHECK(at(0.75).v[col::kDrives] == 0.0);
  CHECK(at(0.9).v[col::kDrives] == 1.0);
  CHECK(at(0.951).v[col::kEstop] == 1.0);
  CHECK(at(0.96).v[col::kDrives] == 0.0);  // the board's hard-wired emergency stop
  CHECK(at(0.96).v[col::kBrakes] == 1.0);
  CHECK(std::isnan(at(0.9).v[col::kRef]));
  CHECK(std::string(at(0.9).state) == "JointLevel");
  CHECK(r.expectations[1].passed);
  requireNoWarnings(plant);
}

TEST_CASE_METHOD(test::MujocoTest, "Pressing the probe into the abdomen shows in fc and indent") {
  // A joint move that lowers the tip 7 cm (it starts 4.9 cm above the skin), from the
  // linearised kinematics at q_init: dq = J^+ [0 0 -0.07 0 0 0].
  const Scenario probe = load("press_probe.yaml", "duration: 0.001\n");
  KinematicsData kin;
  forwardKinematics(*probe.model, probe.q_init, kin);
  Vector6d dx = Vector6d::Zero();
  dx[2] = -0.07;
  const Vector7d dq = tipJacobian(kin).completeOrthogonalDecomposition().solve(dx);
  std::string list;
  for (int j = 0; j < kNumJoints; ++j) list += (j ? ", " : "") + std::to_string(dq[j]);
  const Scenario sc =
      load("press.yaml",
           "duration: 2\npc_side: joint_level\ntimeline:\n  - {t: 0.2, event: joint_move, "
           "relative: true, duration: 1, q_rad: [" +
               list + "]}\n");
  RunOptions opt;
  opt.out_dir = (tmpDir() / "press").string();
  const RunResult r = runScenario(sc, opt);
  CHECK(r.metrics.physics_warnings == 0);
  const auto rows = lines(tmpDir() / "press" / "log.csv");
  REQUIRE(rows.size() == 2002);
  const auto header = rows[0];
  auto column = [&](const std::string& name) {
    for (int i = 0; i < 62; ++i) {
      if (cell(header, i) == name) return i;
    }
    FAIL("no column " << name);
    return -1;
  };
  const int indent = column("indent"), fc_z = column("fc_z"), tip_z = column("tip_z");
  CHECK(std::stod(cell(rows[100], indent)) == 0.0);
  CHECK(std::stod(cell(rows[100], fc_z)) == 0.0);
  const double d = std::stod(cell(rows.back(), indent));
  const double f = std::stod(cell(rows.back(), fc_z));
  INFO("indentation " << d * 1e3 << " mm, contact force " << f << " N, tip z "
                      << cell(rows.back(), tip_z));
  CHECK(d > 0.005);
  CHECK(f > 2.0);  // pushes the probe up
}
