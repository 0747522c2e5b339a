// Issue 5's task-space bounds at every seed 1-20, not only at the scenario's own: the seed
// changes the F/T noise and the encoders' power-up counts, and a bound that holds at one
// seed only hid the board's friction-relay limit cycle (6 of 10 seeds for admittance_step,
// 8 of 10 for press_abdomen). Each run's acceptance is recomputed here from log.csv.
// scripts/seed-check.sh does the same from the shell, for any scenario.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "support/scenario_cli.hpp"

using remedi::test::Log;
using remedi::test::runScenarioOk;
using remedi::test::scenarioPath;
using remedi::test::tmpDirOf;

namespace {

constexpr int kSeeds = 20;

}  // namespace

TEST_CASE("admittance_step: the tip within 0.2 mm of x_sd from 1 s after the step, seeds 1-20") {
  const auto dir = tmpDirOf("remedi_cli_seeds");
  std::ostringstream figures;
  int passed = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const Log log =
        runScenarioOk(dir, scenarioPath("admittance_step.yaml"),
                      "admittance_step_" + std::to_string(seed), "--seed " + std::to_string(seed));
    double after = 0.0;
    for (std::size_t r = log.at(5.0); r < log.rows(); ++r) {
      after = std::max(after, log.dist3(r, "tip", "sd"));
    }
    figures << " " << seed << ":" << after * 1e3;
    if (after < 0.2e-3) ++passed;
  }
  INFO("max |tip - x_sd| after the step per seed [mm]:" << figures.str());
  CHECK(passed == kSeeds);
}

TEST_CASE("press_abdomen: the equilibrium f_s = -K (x_d - x_sd) within 5 % + 0.2 N, seeds 1-20") {
  const auto dir = tmpDirOf("remedi_cli_seeds");
  std::ostringstream figures;
  int passed = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const Log log =
        runScenarioOk(dir, scenarioPath("press_abdomen.yaml"),
                      "press_abdomen_" + std::to_string(seed), "--seed " + std::to_string(seed));
    const double ratio =  // over the last 0.5 s
        remedi::test::equilibriumRatio(log, 500.0, log.rows() - 500, log.rows());
    double ft_error = 0.0;
    for (std::size_t r = log.rows() - 500; r < log.rows(); ++r) {
      ft_error = std::max(ft_error, log.dist3(r, "f", "fc"));
    }
    figures << " " << seed << ":" << ratio;
    if (ratio < 1.0 && ft_error < 0.5) ++passed;
  }
  INFO("equilibrium residual / bound per seed:" << figures.str());
  CHECK(passed == kSeeds);
}
