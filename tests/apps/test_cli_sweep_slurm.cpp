// remedi sweep --slurm against a real single-node Slurm (scripts/slurm-local.sh start, which
// .ci/run does around the suite): the sweep submitted as one job array, each task running
// `remedi run` for its index into the shared folder, then `remedi sweep collect`; the same
// sweep through the local executor must give the same sweep.csv, the same logs and the same
// summaries but for the wall-clock fields. Skipped, with a message, when no Slurm answers.
#include <catch2/catch.hpp>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <thread>

#include "support/run_command.hpp"
#include "support/scenario_cli.hpp"
#include "support/sweep_csv.hpp"

using remedi::test::readJsonFile;
using remedi::test::runRemedi;
using remedi::test::scenarioPath;
using remedi::test::slurp;
using remedi::test::tmpDirOf;
namespace fs = std::filesystem;

namespace {

std::string shell(const std::string& cmd) {
  std::string out;
  if (FILE* p = ::popen((cmd + " 2>/dev/null").c_str(), "r")) {
    char buf[256];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    if (::pclose(p) != 0) return "";
  }
  return out;
}

}  // namespace

TEST_CASE("sweep slurm: a job array gives the local executor's sweep.csv, logs and summaries") {
  const std::string state = shell("sinfo -h -o %T");
  if (state.find("idle") == std::string::npos && state.find("mix") == std::string::npos &&
      state.find("alloc") == std::string::npos) {
    WARN("skipped: no Slurm answers here (sinfo: '"
         << state << "'); as root, scripts/slurm-local.sh start runs a one-node Slurm");
    return;
  }
  const fs::path dir = tmpDirOf("remedi_cli_sweep_slurm");
  fs::remove_all(dir / "local");
  fs::remove_all(dir / "slurm");
  const fs::path file = dir / "four.yaml";
  std::ofstream(file)
      << "name: four\nscenario: " << scenarioPath("joint_hold.yaml")
      << "\nset: {duration: 1.2}\nseeds: [5, 6]\n"
      << "grid:\n  - {key: initial, values: [q_init_homed_enabled, q_init_homed_off]}\n"
      << "random:\n  samples: 1\n  axes:\n"
      << "    - {key: plant.ft.noise_force, uniform: [0.05, 0.2]}\n"
      << "metrics:\n  - {name: ticks, summary: metrics.ticks}\n"
      << "  - {name: fe_rms, summary: metrics.following_error_rms_all_joints_rad}\n";
  const auto local = runRemedi("sweep " + file.string() + " --out " + (dir / "local").string() +
                               " --jobs 2 --quiet --no-run-reports");
  REQUIRE(local.status == 1);  // the drives-off cell fails
  const auto sub =
      runRemedi("sweep " + file.string() + " --out " + (dir / "slurm").string() + " --slurm");
  INFO(sub.out << sub.err);
  REQUIRE(sub.status == 0);
  CHECK_THAT(sub.out, Catch::Contains("--array=0-3"));
  // Bounded wait for the four tasks (each records its run's status.json).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(90);
  auto done = [&] {
    for (const char* id : {"r0000", "r0001", "r0002", "r0003"}) {
      if (!fs::exists(dir / "slurm/runs" / id / "status.json")) return false;
    }
    return true;
  };
  while (!done() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  REQUIRE(done());
  const auto col = runRemedi("sweep collect " + (dir / "slurm").string() + " --no-run-reports");
  CHECK(col.status == 1);
  CHECK(slurp(dir / "slurm/sweep.csv") == slurp(dir / "local/sweep.csv"));
  CHECK(remedi::test::readSweepCsv(dir / "slurm/sweep.csv").size() == 4);
  for (const char* id : {"r0000", "r0001", "r0002", "r0003"}) {
    INFO(id);
    const fs::path a = dir / "local/runs" / id, b = dir / "slurm/runs" / id;
    CHECK(slurp(a / "log.csv") == slurp(b / "log.csv"));
    auto sa = readJsonFile(a / "summary.json"), sb = readJsonFile(b / "summary.json");
    for (const char* wall :
         {"wall_time_s", "realtime_factor", "cpu_time_s", "realtime_factor_cpu"}) {
      sa.erase(wall);
      sb.erase(wall);
    }
    CHECK(sa == sb);
    // The task ran in Slurm: its output file is there.
  }
  CHECK_FALSE(fs::is_empty(dir / "slurm/slurm"));
}
