// The processed F/T against the plant's ground truth, recomputed from log.csv: the brake
// jolt of an emergency stop in contact (held, docs/task-space.md) and the tare at rest
// (averaged over ft.tare_samples), both through `remedi run` as a user runs it.
#include <catch2/catch.hpp>

#include <Eigen/Core>
#include <fstream>
#include <string>

#include "support/scenario_cli.hpp"

using remedi::test::Log;
namespace fs = std::filesystem;

namespace {

fs::path tmpDir() {
  static const fs::path dir = remedi::test::tmpDirOf("remedi_cli_ft");
  return dir;
}

}  // namespace

TEST_CASE("estop_in_contact: the F/T follows the true force through the brakes' engagement") {
  const Log log = remedi::test::runScenarioOk(
      tmpDir(), remedi::test::scenarioPath("estop_in_contact.yaml"), "estop_in_contact");
  const std::size_t engaged =
      log.first(log.at(3.9), [&](std::size_t r) { return log(r, "brakes") > 0.5; });
  REQUIRE(engaged < log.rows());
  INFO("brakes engage at t = " << log(engaged, "t") << " s");
  CHECK(log(engaged, "t") == Approx(4.0).margin(0.003));
  // While in contact (the true force above 5 N), from 0.1 s before to 1 s after: the
  // processed F/T within 0.75 N of the ground truth, no jolt (64.6 N before the hold). The
  // held value is the one before the brakes; the true friction on the skin shifts by up
  // to 0.5 N when the sliding stops (seeds 1-10: 0.19-0.57 N).
  double worst = 0.0, worst_t = 0.0, fc_min = 1e9;
  for (std::size_t r = engaged - 100; r < log.rows(); ++r) {
    const double e = log.dist3(r, "f", "fc");
    if (e > worst) {
      worst = e;
      worst_t = log(r, "t");
    }
    fc_min = std::min(fc_min, log.norm3(r, "fc"));
  }
  INFO("|f - fc| up to " << worst << " N at t = " << worst_t << " s; |fc| >= " << fc_min << " N");
  CHECK(fc_min > 5.0);
  CHECK(worst < 0.75);
}

TEST_CASE("A start at rest tares the F/T over a window: its offset is at the noise level") {
  // Hold Pose at the init pose from t = 0: startIn tares, from the plant's first sample on
  // (the one right after the reset is about 0.65 N off its resting value).
  const fs::path file = tmpDir() / "rest_tare.yaml";
  std::ofstream(file) << "name: rest_tare\n"
                         "description: at rest in free space from a start in Hold Pose\n"
                         "seed: 1\nduration: 1\ninitial: q_init_homed_enabled\ntimeline: []\n";
  const Log log = remedi::test::runScenarioOk(tmpDir(), file.string(), "rest_tare");
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double worst = 0.0;
  int n = 0;
  for (std::size_t r = log.at(0.2); r < log.rows(); ++r) {
    REQUIRE(log.norm3(r, "fc") == 0.0);  // free space
    mean += remedi::test::column3(log, r, "f") - remedi::test::column3(log, r, "fc");
    worst = std::max(worst, log.dist3(r, "f", "fc"));
    ++n;
  }
  mean /= n;
  INFO("offset |mean(f - fc)| " << mean.norm() << " N, worst |f - fc| " << worst << " N");
  // The sensor's noise, 0.05 N per channel (models/plant.yaml), is about 0.026 N in |f| after
  // the 30 Hz filter; 100 samples average it to 0.009 N.
  CHECK(mean.norm() < 0.03);
  CHECK(worst < 0.1);
}
