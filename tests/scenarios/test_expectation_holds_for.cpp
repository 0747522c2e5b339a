// The `holds_for` statistic (a condition without a break for at least `for` s) and the
// ultrasound image's columns as expectation signals: a synthetic log whose longest stretch is
// known by construction. Also a nan in a window (the result says from when) and which
// signals are the simulated plant's ground truth.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>

#include "remedi/scenarios/expectation.hpp"
#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/yaml_util.hpp"

using namespace remedi;
using namespace remedi::scenarios;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

Scenario load(const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / ("remedi_holds_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "holds.yaml") << text;
  LoadOptions opt;
  opt.root = REMEDI_TEST_ROOT;
  return loadScenario((dir / "holds.yaml").string(), opt);
}

}  // namespace

TEST_CASE("holds_for: the longest unbroken stretch of a condition, on an us_view_ column") {
  const Scenario sc = load(R"yaml(duration: 2
patient: {imaging: {enabled: true}}
expect:
  - {signal: us_view_gallbladder, above: 0.02, stat: holds_for, for: 0.5}
  - {signal: us_view_gallbladder, above: 0.02, stat: holds_for, for: 0.7}
  - {signal: us_view_gallbladder, above: 0.02, stat: holds_for, for: 0.1, from: 1.5}
)yaml");
  ExpectationChecker checker(sc.expectations);
  // In view (0.05) at ticks 100-399 (300 ticks) and 1000-1599 except a break at 1300.
  for (int k = 0; k <= 2000; ++k) {
    LogRow r;
    r.setState(ArmState::kHoldPose);
    const bool in = (k >= 100 && k < 400) || (k >= 1000 && k < 1600 && k != 1300);
    r.v[col::kUs + 2] = in ? 0.05 : 0.0;  // us_view_gallbladder: kUsViews[1]
    checker.update(k, r);
  }
  const auto res = checker.results();
  // Oracle: the stretches are 300, 300 and 299 ticks long (1000-1299, 1301-1599); from 1.5 s
  // on, 100 ticks (1500-1599).
  CHECK(res[0].value == Approx(0.300));
  CHECK_FALSE(res[0].passed);
  CHECK_FALSE(res[1].passed);
  CHECK(res[2].value == Approx(0.100));
  CHECK(res[2].passed);
  const Scenario ok = load(R"yaml(duration: 2
expect:
  - {signal: us_view_gallbladder, above: 0.02, stat: holds_for, for: 0.25}
)yaml");
  ExpectationChecker c2(ok.expectations);
  for (int k = 0; k <= 2000; ++k) {
    LogRow r;
    r.v[col::kUs + 2] = (k >= 100 && k < 400) ? 0.05 : 0.0;
    c2.update(k, r);
  }
  CHECK(c2.results()[0].passed);
}

TEST_CASE("holds_for needs `for`, and `for` belongs to holds_for") {
  CHECK_THROWS_WITH(load("duration: 1\nexpect:\n  - {signal: tip_z, above: 0, stat: holds_for}\n"),
                    Contains("for"));
  CHECK_THROWS_WITH(
      load("duration: 1\nexpect:\n  - {signal: tip_z, above: 0, stat: max, for: 1}\n"),
      Contains("no 'for' unless stat: holds_for"));
}

TEST_CASE("a nan result says from when, and which signals are the plant's ground truth") {
  const Scenario sc = load(R"yaml(duration: 2
expect:
  - {name: force, signal: "norm(fc)", stat: max, below_N: 40}
  - {name: tip, signal: tip_z, stat: max, below_m: 1}
  - {name: indentation held, signal: indent, below_m: 0.01, stat: holds_for, for: 0.1}
  - {name: gel, signal: us_coupled, stat: min, above: 0.5}
  - {name: tracking, signal: "distance(tip, sd)", stat: max, below_m: 0.01}
)yaml");
  ExpectationChecker checker(sc.expectations);
  for (int k = 0; k <= 2000; ++k) {
    LogRow r;
    r.setState(ArmState::kHoldPose);
    // fc is 5 N until 1.25 s, then nan (a plant that stopped reporting).
    r.v[col::kFc + 2] = k < 1250 ? 5.0 : std::numeric_limits<double>::quiet_NaN();
    r.v[col::kTip + 2] = 0.1;
    checker.update(k, r);
  }
  const auto res = checker.results();
  CHECK_FALSE(res[0].passed);
  CHECK(std::isnan(res[0].value));
  CHECK_THAT(res[0].detail, Contains("norm(fc) is nan from t = 1.25 s"));
  CHECK(res[1].passed);
  CHECK(res[1].detail.empty());
  // Which expectations read what only the simulated plant knows (fc, indent, us_*).
  CHECK(readsPlantGroundTruth(sc.expectations[0]));
  CHECK_FALSE(readsPlantGroundTruth(sc.expectations[1]));
  CHECK(readsPlantGroundTruth(sc.expectations[2]));
  CHECK(readsPlantGroundTruth(sc.expectations[3]));
  CHECK_FALSE(readsPlantGroundTruth(sc.expectations[4]));
}
