// remedi sweep's local executor (docs/sweeps.md) on small sweeps of short runs: a failing
// and an invalid cell recorded beside the passing one, sweep.csv against each run's own
// summary.json and exit status, sweep.json's pass rates against the rows and Wilson's
// closed form, a run replayed alone, resume, SIGINT, bad input, the example sweeps.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <catch2/catch.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
#include <thread>

#include "support/run_command.hpp"
#include "support/scenario_cli.hpp"
#include "support/sweep_csv.hpp"

using remedi::test::readJsonFile;
using remedi::test::readSweepCsv;
using remedi::test::runRemedi;
using remedi::test::scenarioPath;
using remedi::test::slurp;
using remedi::test::tmpDirOf;
namespace fs = std::filesystem;

namespace {

// joint_hold for 1.2 s (a few tens of ms each): drives on (passes), drives off (its
// "drives enabled" expectation fails: exit 1), and no such initial condition (exit 2).
fs::path writeSmallSweep(const fs::path& dir, double duration = 1.2,
                         const std::string& extra = "") {
  const fs::path p = dir / "small.yaml";
  std::ofstream(p) << "name: small\n"
                   << "scenario: " << scenarioPath("joint_hold.yaml") << "\n"
                   << "set: {duration: " << duration << "}\n"
                   << "seeds: [1, 2, 3]\n"
                   << "grid:\n"
                   << "  - {key: initial, values: [q_init_homed_enabled, q_init_homed_off, "
                      "no_such_condition]}\n"
                   << "metrics:\n"
                   << "  - {name: ticks, summary: metrics.ticks}\n"
                   << "  - {name: fe_rms, summary: metrics.following_error_rms_all_joints_rad}\n"
                   << "  - {name: drives, expectation: drives enabled from the first period on}\n"
                   << extra;
  return p;
}

double wilsonClosedForm(double k, double n, bool upper) {
  const double z = 1.959963984540054;
  const double root = z * std::sqrt(z * z + 4.0 * k * (n - k) / n);
  const double v = (2 * k + z * z + (upper ? root : -root)) / (2 * (n + z * z));
  return std::min(1.0, std::max(0.0, v));
}

fs::file_time_type mtime(const fs::path& p) {
  return fs::last_write_time(p);
}

}  // namespace

TEST_CASE(
    "sweep: 9 short runs with a failing and an invalid cell, sweep.csv equals the runs' "
    "summaries") {
  const fs::path dir = tmpDirOf("remedi_cli_sweep") / "nine";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = writeSmallSweep(dir);
  const auto r =
      runRemedi("sweep " + file.string() + " --out " + (dir / "out").string() + " --jobs 2");
  INFO(r.out << r.err);
  CHECK(r.status == 1);  // not every run passed
  const fs::path out = dir / "out";
  const auto rows = readSweepCsv(out / "sweep.csv");
  REQUIRE(rows.size() == 9);
  std::map<std::string, int> passed_per_cell, runs_per_cell;
  for (const auto& row : rows) {
    const std::string id = row.at("id");
    INFO(id);
    const fs::path rd = out / "runs" / id;
    const auto status = readJsonFile(rd / "status.json");
    const int exit_code = status.at("exit").get<int>();
    const std::string& initial = row.at("initial");
    // Each run as its own process would tell it: the exit status of `remedi run`.
    CHECK(exit_code == (initial == "q_init_homed_enabled" ? 0
                        : initial == "q_init_homed_off"   ? 1
                                                          : 2));
    CHECK(row.at("outcome") == (exit_code == 0 ? "passed" : exit_code == 1 ? "failed" : "invalid"));
    CHECK(row.at("passed") == (exit_code == 0 ? "1" : "0"));
    ++runs_per_cell[initial];
    passed_per_cell[initial] += exit_code == 0;
    if (exit_code == 2) {
      CHECK_FALSE(fs::exists(rd / "summary.json"));
      CHECK_THAT(slurp(rd / "stderr.txt"), Catch::Contains("initial"));
      CHECK(row.at("ticks").empty());
      continue;
    }
    const auto summary = readJsonFile(rd / "summary.json");
    CHECK(summary.at("passed").get<bool>() == (exit_code == 0));
    CHECK(row.at("seed") == std::to_string(summary.at("seed").get<std::uint64_t>()));
    CHECK(std::stod(row.at("ticks")) == summary.at("metrics").at("ticks").get<double>());
    CHECK(std::stod(row.at("fe_rms")) ==
          summary.at("metrics").at("following_error_rms_all_joints_rad").get<double>());
    double drives = NAN;
    for (const auto& e : summary.at("expectations")) {
      if (e.at("name") == "drives enabled from the first period on") drives = e.at("value");
    }
    CHECK(std::stod(row.at("drives")) == drives);
    // The run's resolved scenario says what the sweep set.
    CHECK_THAT(slurp(rd / "scenario.yaml"), Catch::Contains("duration: 1.2"));
    if (exit_code == 1) CHECK(fs::exists(rd / "report.html"));  // the failed run's own report
  }
  // sweep.json: per cell, the pass rate and Wilson's interval of the rows.
  const auto sj = readJsonFile(out / "sweep.json");
  REQUIRE(sj.at("cells").size() == 3);
  for (const auto& c : sj.at("cells")) {
    const std::string initial = c.at("params").at("initial");
    const double k = passed_per_cell[initial], n = runs_per_cell[initial];
    CHECK(c.at("runs").get<double>() == n);
    CHECK(c.at("passed").get<double>() == k);
    CHECK(c.at("pass_rate").get<double>() == Approx(k / n));
    CHECK(c.at("wilson95")[0].get<double>() == Approx(wilsonClosedForm(k, n, false)).margin(1e-12));
    CHECK(c.at("wilson95")[1].get<double>() == Approx(wilsonClosedForm(k, n, true)).margin(1e-12));
  }
  CHECK(sj.at("passed") == 3);
  CHECK(sj.at("failed_runs").size() == 6);
  // The page links the failed run's own report.
  const std::string html = slurp(out / "sweep.html");
  CHECK_THAT(html, Catch::Contains("runs/r0003/report.html"));
  CHECK_THAT(html, Catch::Contains("remedi-sweep-data"));
  // Any run replays alone from its folder: the same log, byte for byte.
  const auto replay = runRemedi("run " + (out / "runs/r0004/scenario.yaml").string() + " --out " +
                                (dir / "replay").string() + " --quiet --no-report");
  CHECK(replay.status == 1);
  CHECK(slurp(dir / "replay/log.csv") == slurp(out / "runs/r0004/log.csv"));
}

TEST_CASE("sweep: a second call skips the finished runs and runs only the missing one") {
  const fs::path dir = tmpDirOf("remedi_cli_sweep") / "resume";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = writeSmallSweep(dir);
  const std::string cmd =
      "sweep " + file.string() + " --out " + (dir / "out").string() + " --jobs 2";
  REQUIRE(runRemedi(cmd).status == 1);
  const fs::path runs = dir / "out" / "runs";
  const auto kept = mtime(runs / "r0000" / "log.csv");
  const std::string csv = slurp(dir / "out" / "sweep.csv");
  fs::remove(runs / "r0004" / "status.json");  // as if that run had been interrupted
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto r = runRemedi(cmd);
  INFO(r.err);
  CHECK(r.status == 1);
  CHECK(mtime(runs / "r0000" / "log.csv") == kept);  // not run again
  CHECK(fs::exists(runs / "r0004" / "status.json"));
  CHECK(slurp(dir / "out" / "sweep.csv") == csv);
  CHECK_THAT(r.err, Catch::Contains("8/9 done"));  // the first progress line: 8 skipped
  // Another sweep into the same folder is refused (it would mix two sweeps' runs).
  const fs::path other = writeSmallSweep(dir, 1.3);
  const auto o = runRemedi("sweep " + other.string() + " --out " + (dir / "out").string());
  CHECK(o.status == 2);
  CHECK_THAT(o.err, Catch::Contains("--out " + (dir / "out").string() + ": expected a new folder"));
}

TEST_CASE("sweep: SIGINT stops the runs cleanly, and the same command resumes them") {
  const fs::path dir = tmpDirOf("remedi_cli_sweep") / "sigint";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // Six runs of 20 s simulated (a few tenths of a second each), one at a time.
  const fs::path file = dir / "long.yaml";
  std::ofstream(file) << "scenario: " << scenarioPath("joint_hold.yaml")
                      << "\nset: {duration: 20}\nseeds: {from: 1, to: 6}\n";
  const std::string out = (dir / "out").string();
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::freopen("/dev/null", "w", stderr);
    ::freopen("/dev/null", "w", stdout);
    ::execl(REMEDI_BINARY, REMEDI_BINARY, "sweep", file.c_str(), "--out", out.c_str(), "--jobs",
            "1", "--no-run-reports", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // Wait until the first run has started (its summary placeholder), then interrupt.
  const fs::path first = dir / "out/runs/r0000/summary.json";
  for (int i = 0; i < 500 && !fs::exists(first); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ::kill(pid, SIGINT);
  int st = 0;
  REQUIRE(::waitpid(pid, &st, 0) == pid);
  REQUIRE(WIFEXITED(st));
  CHECK(WEXITSTATUS(st) == 1);
  int recorded = 0, interrupted = 0;
  for (int i = 0; i < 6; ++i) {
    const fs::path rd = dir / "out/runs" / ("r000" + std::to_string(i));
    if (fs::exists(rd / "status.json")) {
      ++recorded;
      CHECK(readJsonFile(rd / "status.json").at("outcome") == "passed");
    } else if (fs::exists(rd / "summary.json")) {
      ++interrupted;  // the child ended at its next tick and said so
      CHECK(readJsonFile(rd / "summary.json").at("interrupted") == true);
    }
  }
  CHECK(recorded < 6);
  CHECK(interrupted == 1);
  const auto rows = readSweepCsv(dir / "out/sweep.csv");
  REQUIRE(rows.size() == 6);
  CHECK(rows.back().at("outcome") == "not_run");
  const auto r = runRemedi("sweep " + file.string() + " --out " + out + " --jobs 2 --quiet");
  CHECK(r.status == 0);
  for (const auto& row : readSweepCsv(dir / "out/sweep.csv")) CHECK(row.at("outcome") == "passed");
}

TEST_CASE("sweep: a run killed by a signal is recorded as crashed, and the others run on") {
  const fs::path dir = tmpDirOf("remedi_cli_sweep") / "crash";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = dir / "crash.yaml";
  std::ofstream(file) << "scenario: " << scenarioPath("joint_hold.yaml")
                      << "\nset: {duration: 20}\nseeds: {from: 1, to: 3}\n";
  const std::string out = (dir / "out").string();
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    ::freopen("/dev/null", "w", stderr);
    ::freopen("/dev/null", "w", stdout);
    ::execl(REMEDI_BINARY, REMEDI_BINARY, "sweep", file.c_str(), "--out", out.c_str(), "--jobs",
            "1", "--no-run-reports", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // The first run's process, from its folder's lock (which holds the owner's pid), dies of
  // SIGKILL mid-run, as an out-of-memory kill would end it.
  const fs::path first = dir / "out/runs/r0000";
  for (int i = 0; i < 500 && !fs::exists(first / "summary.json"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const pid_t run = static_cast<pid_t>(std::stol(slurp(first / ".remedi.lock")));
  REQUIRE(run > 0);
  REQUIRE(run != pid);
  ::kill(run, SIGKILL);
  int st = 0;
  REQUIRE(::waitpid(pid, &st, 0) == pid);
  REQUIRE(WIFEXITED(st));
  CHECK(WEXITSTATUS(st) == 1);
  const auto status = readJsonFile(first / "status.json");
  CHECK(status.at("outcome") == "crashed");
  CHECK(status.at("signal") == SIGKILL);
  CHECK(status.at("exit").is_null());
  const auto rows = readSweepCsv(dir / "out/sweep.csv");
  REQUIRE(rows.size() == 3);
  CHECK(rows[0].at("outcome") == "crashed");
  CHECK(rows[0].at("passed") == "0");
  CHECK(rows[1].at("outcome") == "passed");
  CHECK(rows[2].at("outcome") == "passed");
  // A crashed run counts as finished: a second call does not run it again.
  CHECK(runRemedi("sweep " + file.string() + " --out " + out + " --quiet").status == 1);
  CHECK(readJsonFile(first / "status.json").at("outcome") == "crashed");
}

TEST_CASE("sweep: bad input exits 2 with FILE:LINE: KEY: expected X, got Y") {
  const fs::path dir = tmpDirOf("remedi_cli_sweep") / "bad";
  fs::create_directories(dir);
  const fs::path file = writeSmallSweep(dir, 1.2, "heatmap: {x: initial, y: nope}\n");
  const auto r = runRemedi("sweep " + file.string() + " --out " + (dir / "out").string());
  CHECK(r.status == 2);
  CHECK_THAT(r.err, Catch::Contains(file.string() +
                                    ":11: heatmap.y: expected a grid axis's key, got 'nope'"));
  CHECK_FALSE(fs::exists(dir / "out"));
  CHECK(runRemedi("sweep collect " + (dir / "nothing").string()).status == 2);
  CHECK(runRemedi("sweep " + writeSmallSweep(dir).string() + " --jobs 2 --slurm").status == 2);
}

TEST_CASE("sweep: the example sweeps of scenarios/sweeps/ parse and plan") {
  int files = 0;
  for (const auto& e :
       fs::directory_iterator(std::string(REMEDI_TEST_ROOT) + "/scenarios/sweeps")) {
    if (e.path().extension() != ".yaml") continue;
    ++files;
    const auto r = runRemedi("sweep " + e.path().string() + " --dry-run");
    INFO(e.path() << ": " << r.err);
    CHECK(r.status == 0);
    CHECK_THAT(r.out, Catch::Contains(" runs in "));
  }
  CHECK(files >= 3);
}
