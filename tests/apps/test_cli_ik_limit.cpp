// ik_limit: the IK gives up position at the wrist's limit; monitoring's task-space check
// (models/controller.yaml: 20 mm for longer than 0.1 s) must see it. Recomputed from log.csv:
// the error as monitoring forms it, the tip measured at t against x_sd of the tick before
// (the pose the command being tracked came from), and the reaction after it.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "support/log_csv.hpp"
#include "support/run_command.hpp"

using remedi::test::Log;
using remedi::test::readLog;
using remedi::test::runRemedi;
namespace fs = std::filesystem;

namespace {

constexpr double kLimit = 0.02;  // monitoring.task_space_error_limit [m]
constexpr int kTicks = 100;      // monitoring.task_space_error_time 0.1 s at 1 kHz

double error(const Log& log, std::size_t r) {
  double s = 0.0;
  for (const char* c : {"_x", "_y", "_z"}) {
    const double d = log(r, std::string("tip") + c) - log(r - 1, std::string("sd") + c);
    s += d * d;
  }
  return std::sqrt(s);
}

}  // namespace

TEST_CASE(
    "ik_limit: task_space_error 0.1 s after |tip - x_sd| passed 20 mm and safe the next tick") {
  const fs::path out =
      fs::temp_directory_path() / ("remedi_cli_ik_limit_" + std::to_string(::getpid()));
  const auto r = runRemedi("run " + std::string(REMEDI_TEST_ROOT) + "/scenarios/ik_limit.yaml" +
                           " --out " + out.string() + " --quiet");
  INFO(r.err);
  REQUIRE(r.status == 0);
  const Log log = readLog(out / "log.csv");

  // The first tick of the run of ticks over the bound that ends in the fault.
  const std::size_t failure =
      log.first(0, [&](std::size_t k) { return log.state[k] == "Failure"; });
  REQUIRE(failure < log.rows());
  std::size_t over = failure;
  while (over > 1 && !std::isnan(log(over - 2, "sd_x")) && error(log, over - 1) > kLimit) --over;
  INFO("over the bound from row " << over << " (" << error(log, over) << " m), Failure at row "
                                  << failure << ", fault '" << log.fault[failure] << "'");
  CHECK(log.fault[failure] == "task_space_error");
  CHECK(log.state[failure - 1] == "Active.RemoteExamination");
  CHECK(error(log, over - 1) <= kLimit);  // the run really starts there
  // Failure exactly when the error has been over the bound for the time: not before, not later.
  CHECK(failure - over == static_cast<std::size_t>(kTicks));
  // Every joint tracked its q_sd meanwhile: it is the task space that failed, not a joint.
  double worst_joint = 0.0;
  for (std::size_t k = over; k < failure; ++k) {
    for (int j = 1; j <= 7; ++j) {
      const std::string n = std::to_string(j);
      worst_joint = std::max(worst_joint, std::abs(log(k, "qd" + n) - log(k, "q" + n)));
    }
  }
  CHECK(worst_joint < 0.02);
  // Drives off and brakes on from the next tick on, for good.
  bool safe = true;
  for (std::size_t k = failure + 1; k < log.rows(); ++k) {
    safe = safe && log(k, "drives") == 0.0 && log(k, "brakes") == 1.0 && log.state[k] == "Failure";
  }
  CHECK(safe);
  fs::remove_all(out);
}
