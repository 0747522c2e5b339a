// The `summary:` expectations (issue 12, item 9c): a value of summary.json by path against
// max, min or equals, validated when the file is read (an unknown path names file, line and
// key), written back to the resolved scenario, and judged on a crafted summary.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "remedi/scenarios/runner.hpp"
#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/yaml_util.hpp"

using namespace remedi;
using namespace remedi::scenarios;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

std::string writeTemp(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("remedi_summary_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / name) << text;
  return (dir / name).string();
}

Scenario load(const std::string& name, const std::string& text) {
  LoadOptions opt;
  opt.root = REMEDI_TEST_ROOT;
  return loadScenario(writeTemp(name, text), opt);
}

const char* const kTeleop = R"yaml(duration: 1
master:
  hand:
    - {t: 0}
expect:
  - {name: none refused, summary: rccs.refused, max: 0}
  - {summary: teleop.couplings, min: 1}
  - {summary: teleop.forward_link.lost, equals: 3, tolerance: 0.5}
  - {summary: "metrics.tau_max_abs_Nm[2]", max: 10}
  - {summary: link.lost, max: 0}
  - {signal: q1, stat: max, below_rad: 10}
)yaml";

}  // namespace

TEST_CASE("summary: expectations are read with their path, bound and limit") {
  const Scenario sc = load("summary_ok.yaml", kTeleop);
  REQUIRE(sc.expectations.size() == 6);
  const ExpectationSpec& a = sc.expectations[0];
  CHECK(a.name == "none refused");
  CHECK(a.summary == "rccs.refused");
  CHECK(a.summary_bound == SummaryBound::kMax);
  CHECK(a.limit == 0.0);
  CHECK(sc.expectations[1].summary_bound == SummaryBound::kMin);
  CHECK(sc.expectations[1].name == "summary teleop.couplings min 1");
  CHECK(sc.expectations[2].summary_bound == SummaryBound::kEquals);
  CHECK(sc.expectations[2].tolerance == 0.5);
  CHECK(sc.expectations[3].summary == "metrics.tau_max_abs_Nm[2]");
  CHECK(sc.expectations[5].summary.empty());

  // The resolved scenario writes them back and reads back the same.
  const Scenario again = load("summary_again.yaml", resolvedScenarioYaml(sc));
  REQUIRE(again.expectations.size() == 6);
  for (std::size_t i = 0; i < 6; ++i) {
    INFO(i);
    CHECK(again.expectations[i].name == sc.expectations[i].name);
    CHECK(again.expectations[i].summary == sc.expectations[i].summary);
    CHECK(again.expectations[i].summary_bound == sc.expectations[i].summary_bound);
    CHECK(again.expectations[i].limit == sc.expectations[i].limit);
    CHECK(again.expectations[i].tolerance == sc.expectations[i].tolerance);
  }
}

TEST_CASE("summary: expectations are judged on the run's summary.json values") {
  const Scenario sc = load("summary_judge.yaml", kTeleop);
  RunResult r;
  r.has_rccs = true;
  r.rccs_refused = 2;  // "none refused" fails with value 2
  r.rccs_refusals = {{0.5, RccsCommand::kHandLead, ArmState::kRemoteExamination},
                     {0.7, RccsCommand::kStartup, ArmState::kHoldPose}};
  r.has_teleop = true;
  r.teleop.couplings = 1;         // min 1: holds, at the bound
  r.teleop.forward.lost = 3;      // equals 3 +- 0.5
  r.metrics.tau_max_abs[2] = 12;  // joint 3 (index 2): above 10, fails
  r.metrics.tau_max_abs[1] = 5;
  ExpectationChecker checker(sc.expectations);
  r.expectations = checker.results();
  judgeSummaryExpectations(sc, r);
  REQUIRE(r.expectations.size() == 6);
  const auto& e = r.expectations;
  CHECK_FALSE(e[0].passed);
  CHECK(e[0].value == 2.0);
  CHECK(e[0].limit == 0.0);
  CHECK(e[1].passed);
  CHECK(e[1].value == 1.0);
  CHECK(e[2].passed);
  CHECK(e[2].value == 3.0);
  CHECK_FALSE(e[3].passed);
  CHECK(e[3].value == 12.0);
  // No --hal: the link block is not in this run's summary, and the expectation fails.
  CHECK_FALSE(e[4].passed);
  CHECK(std::isnan(e[4].value));
  CHECK_THAT(e[4].detail, Contains("not in this run's summary"));

  // The list of refusals is in summary.json as written.
  const std::string json = summaryJson(sc, r);
  CHECK_THAT(json, Contains("\"refused\": 2"));
  CHECK_THAT(json, Contains("\"command\": \"HAND_LEAD\""));
  CHECK_THAT(json, Contains("\"state\": \"Active.RemoteExamination\""));

  // The other way round: limits that hold.
  r.rccs_refused = 0;
  r.metrics.tau_max_abs[2] = 9.5;
  r.expectations = checker.results();
  judgeSummaryExpectations(sc, r);
  CHECK(r.expectations[0].passed);
  CHECK(r.expectations[3].passed);
}

TEST_CASE("summary: paths and bounds are checked when the file is read") {
  struct Case {
    std::string text, message;
  };
  const std::vector<Case> cases = {
      // Unknown paths: a misspelt counter, a block the scenario cannot have, an index past
      // the end, a string value.
      {"duration: 1\nexpect:\n  - {summary: rccs.refusd, max: 0}\n", ":3: expect[0].summary"},
      {"duration: 1\nexpect:\n  - {summary: teleop.couplings, max: 0}\n", ":3: expect[0].summary"},
      {"duration: 1\nexpect:\n  - {summary: \"metrics.tau_max_abs_Nm[7]\", max: 0}\n",
       ":3: expect[0].summary"},
      {"duration: 1\nexpect:\n  - {summary: pc_side, max: 0}\n", ":3: expect[0].summary"},
      {"duration: 1\npc_side: joint_level\nexpect:\n  - {summary: rccs.refused, max: 0}\n",
       ":4: expect[0].summary"},
      // Bounds.
      {"duration: 1\nexpect:\n  - {summary: rccs.refused}\n", ":3: expect[0]"},
      {"duration: 1\nexpect:\n  - {summary: rccs.refused, max: 1, min: 0}\n", ":3: expect[0]"},
      {"duration: 1\nexpect:\n  - {summary: rccs.refused, max: 1, tolerance: 1}\n",
       ":3: expect[0].tolerance"},
      {"duration: 1\nexpect:\n  - {summary: rccs.refused, max: 0, stat: max}\n",
       ":3: expect[0].stat"},
      {"duration: 1\nexpect:\n  - {summary: rccs.refused, below: 1}\n", ":3: expect[0].below"},
  };
  for (const Case& c : cases) {
    INFO(c.text);
    try {
      load("summary_bad.yaml", c.text);
      FAIL("accepted");
    } catch (const InputError& e) {
      CHECK_THAT(e.what(), Contains("summary_bad.yaml" + c.message));
    }
  }
  // The message lists what exists.
  try {
    load("summary_list.yaml",
         "duration: 1\nexpect:\n  - {summary: teleop.watchdog_trips, max: 0}\n");
    FAIL("accepted");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Contains("rccs.refused") && Contains("metrics.hal_errors") &&
                             Contains("metrics.tau_max_abs_Nm[i]") && Contains("link.lost") &&
                             Contains("teleop.watchdog_trips"));
  }
}
