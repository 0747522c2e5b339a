// The 40 N bound of paper section 2.2 at scenario level (issue 12): deep references on curved
// skin, and a Failure while pressing, with breathing. Every check recomputes the ground-truth
// contact force |fc| (the plant's tissue force, not the controller's estimate) from log.csv;
// the margin budget of docs/task-space.md is recomputed from models/patient.yaml and
// models/controller.yaml with the tissue law F = k d^n.
#include <catch2/catch.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "support/scenario_cli.hpp"

using remedi::test::Log;
using remedi::test::runRemedi;
using remedi::test::scenarioPath;

namespace {

const std::filesystem::path& tmpDir() {
  static const auto dir = remedi::test::tmpDirOf("remedi_cli_force_bound");
  return dir;
}

// Runs a scenario (its own expectations may pass or fail: exit 0 or 1), every tick logged.
Log runAny(const std::string& file, const std::string& out_name, const std::string& extra = "") {
  const auto out = tmpDir() / out_name;
  const auto r =
      runRemedi("run " + file + " --out " + out.string() + " --quiet --decimate 1 " + extra);
  INFO(out_name << ": " << r.err);
  REQUIRE(r.status <= 1);
  return remedi::test::readLog(out / "log.csv");
}

double maxForce(const Log& log, std::size_t from = 0, std::size_t to = SIZE_MAX) {
  double m = 0.0;
  for (std::size_t r = from; r < std::min(to, log.rows()); ++r) m = std::max(m, log.norm3(r, "fc"));
  return m;
}

struct Tissue {
  double k = 0.0, n = 0.0;
  double force(double depth) const { return depth > 0.0 ? k * std::pow(depth, n) : 0.0; }
  double depth(double force) const { return std::pow(force / k, 1.0 / n); }
};

std::string models() {
  return std::string(REMEDI_TEST_ROOT) + "/models/";
}

Tissue tissue(const std::string& region) {
  const YAML::Node p = YAML::LoadFile(models() + "patient.yaml");
  return {p[region]["stiffness"].as<double>(), p[region]["exponent"].as<double>()};
}

double breathingAmplitude() {
  return YAML::LoadFile(models() + "patient.yaml")["breathing"]["amplitude"].as<double>();
}

double forceCap() {
  return YAML::LoadFile(models() + "controller.yaml")["force_cap"]["force_cap"].as<double>();
}

// The budget's allowances (docs/task-space.md): dynamic overshoot above F_cap while the
// admittance is active, and the F/T's error on the force it caps (the bias is tared, the
// noise is 0.05 N per channel).
constexpr double kDynamicOvershoot = 2.0;  // [N]
constexpr double kFtError = 0.5;           // [N]

}  // namespace

TEST_CASE("Margin budget: F_cap + overshoot + F/T error, braked through a full breath, < 40 N") {
  const double pre = forceCap() + kDynamicOvershoot + kFtError;
  const double a = breathingAmplitude();
  for (const char* region : {"abdomen", "chest"}) {
    const Tissue t = tissue(region);
    // The braked probe does not move; the skin rises by the whole amplitude into it.
    const double braked = t.force(t.depth(pre) + a);
    INFO(region << ": " << pre << " N before, " << braked << " N after a full inhale");
    CHECK(braked < 40.0);
  }
  // And the old 35 N cap did not fit it on either region.
  CHECK(tissue("abdomen").force(tissue("abdomen").depth(35.0 + kFtError) + a) > 40.0);
}

TEST_CASE("overpush, x_d 25 cm past the top of the abdomen (the issue's reproduction), < 40 N") {
  // Before issue 12: 41.98 N, contact_force, and the braked arm above 40 N for the rest.
  const Log log = runAny(scenarioPath("overpush.yaml"), "overpush_249",
                         "--set 'timeline=[{t: 0, event: rccs, command: GOTO_INIT_POSE}, "
                         "{t: 0.2, event: rccs, command: REMOTE_EXAMINATION}, {t: 0.5, event: "
                         "reference, offset_mm: [0, 0, -249], duration: 1}]' --set duration=16");
  const double f_max = maxForce(log);
  INFO("max |fc| " << f_max << " N");
  CHECK(f_max < 40.0);
  CHECK(f_max > 0.8 * forceCap());  // it does press
  CHECK(f_max < forceCap() + kDynamicOvershoot);
  bool fault = false;
  for (const auto& f : log.fault) fault = fault || !f.empty();
  CHECK_FALSE(fault);
}

TEST_CASE("overpush_deep: 23 cm past the skin on the flank of the abdomen, breathing, < 40 N") {
  const Log log = runAny(scenarioPath("overpush_deep.yaml"), "overpush_deep");
  const double f_max = maxForce(log);
  const std::size_t end = log.rows() - 1;
  INFO("max |fc| " << f_max << " N, final " << log.norm3(end, "fc") << " N");
  CHECK(f_max < 40.0);
  CHECK(f_max < forceCap() + kDynamicOvershoot);  // the budget's overshoot allowance holds
  CHECK(log.norm3(end, "fc") > 0.7 * forceCap());
  for (const auto& f : log.fault) REQUIRE(f.empty());
}

TEST_CASE("failure_in_contact_breathing: braked at full exhale, < 40 N through the inhale") {
  const Log log = runAny(scenarioPath("failure_in_contact_breathing.yaml"), "failure_breathing");
  const std::size_t failure =
      log.first(0, [&](std::size_t r) { return log.state[r] == "Failure"; });
  REQUIRE(failure < log.rows());
  CHECK(log(failure, "t") == Approx(8.0).margin(0.0015));
  // Drives off, brakes on within one tick of the Failure, for good.
  for (std::size_t r = failure + 1; r < log.rows(); ++r) REQUIRE(log(r, "brakes") == 1.0);
  const double at_failure = log.norm3(failure, "fc");
  const double before = maxForce(log, 0, failure);
  const double after = maxForce(log, failure);
  INFO("|fc| " << before << " N max before, " << at_failure << " N at the Failure, " << after
               << " N max after (braked)");
  CHECK(at_failure > 0.8 * forceCap());  // it was pressing at the cap
  // The worst phase really was tested: the inhale loaded the braked probe by more than 2 N,
  // and no more than the tissue law with the whole amplitude allows.
  const Tissue chest = tissue("chest");
  const double law = chest.force(chest.depth(at_failure) + breathingAmplitude());
  CHECK(after > at_failure + 2.0);
  CHECK(after < law + 0.5);
  CHECK(after < 40.0);
  CHECK(before < 40.0);
}
