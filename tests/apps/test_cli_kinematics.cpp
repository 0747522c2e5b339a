#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>
#include <sstream>

#include "support/dh_oracle.hpp"
#include "support/run_command.hpp"

using remedi::test::runRemedi;
using Catch::Matchers::Contains;

namespace {

std::string words(const Eigen::Matrix<double, 7, 1>& q) {
  std::ostringstream ss;
  ss.precision(17);
  for (int i = 0; i < 7; ++i) ss << " " << q[i];
  return ss.str();
}

double flangeErrorAgainstTable1(const nlohmann::json& fk, const Eigen::Matrix<double, 7, 1>& q) {
  const Eigen::Matrix4d T = remedi::test::dhFlange(q);
  double worst = 0.0;
  for (int r = 0; r < 3; ++r) {
    worst = std::max(worst, std::abs(fk["flange"]["p"][r].get<double>() - T(r, 3)));
    for (int c = 0; c < 3; ++c) {
      worst = std::max(worst, std::abs(fk["flange"]["R"][r][c].get<double>() - T(r, c)));
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("remedi fk agrees with Table 1 with and without --plant") {
  const std::vector<Eigen::Matrix<double, 7, 1>> configs = {
      Eigen::Matrix<double, 7, 1>::Zero(),
      (Eigen::Matrix<double, 7, 1>() << -0.28, 0.33, 0.19, -0.91, 0.07, -1.0, -1.7).finished(),
      (Eigen::Matrix<double, 7, 1>() << 1.1, -0.7, 2.0, -2.2, -1.3, 1.9, 2.8).finished(),
  };
  for (const auto& q : configs) {
    for (const std::string flag : {"", " --plant"}) {
      const auto r = runRemedi("fk" + flag + words(q));
      INFO(r.err);
      REQUIRE(r.status == 0);
      const auto fk = nlohmann::json::parse(r.out);
      CHECK(flangeErrorAgainstTable1(fk, q) < 1e-9);
      CHECK(fk.contains("ft"));
      CHECK(fk.contains("tip"));
    }
  }
}

TEST_CASE("remedi gravity agrees with remedi gravity --plant to 1e-6 N m") {
  const auto q =
      (Eigen::Matrix<double, 7, 1>() << 0.4, 0.8, -0.5, -1.4, 0.9, -0.6, 0.3).finished();
  const auto model = runRemedi("gravity" + words(q));
  const auto plant = runRemedi("gravity --plant" + words(q));
  REQUIRE(model.status == 0);
  REQUIRE(plant.status == 0);
  const auto a = nlohmann::json::parse(model.out)["tau"];
  const auto b = nlohmann::json::parse(plant.out)["tau"];
  REQUIRE(a.size() == 7);
  for (int i = 0; i < 7; ++i) CHECK(std::abs(a[i].get<double>() - b[i].get<double>()) < 1e-6);
}

TEST_CASE("remedi fk --init prints the init pose") {
  const auto r = runRemedi("fk --init");
  REQUIRE(r.status == 0);
  const auto fk = nlohmann::json::parse(r.out);
  CHECK(fk["tip"]["p"][2].get<double>() > 0.0);
}

TEST_CASE("Bad arguments exit 2 with a message") {
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {"fk 1 2 3", "expected 7 values"},
      {"fk 0 0 0 0 0 0 0 0", "expected 7 values"},
      {"fk 0 0 0 0 0 0 abc", "Q7: expected a number"},
      {"fk 0 0 nan 0 0 0 0", "Q3: expected a finite number"},
      {"gravity 0 0 0 inf 0 0 0", "Q4: expected a finite number"},
      {"gravity --plant 0 0 0 0 0 1e999 0", "Q6: expected a finite number"},
      {"fk --init 1", "expected none with --init"},
      {"frobnicate", ""},
      {"", "subcommand"},
  };
  for (const auto& c : cases) {
    const auto r = runRemedi(c.args);
    INFO("remedi " << c.args << "\n" << r.err);
    CHECK(r.status == 2);
    CHECK_THAT(r.err, Contains(c.message));
  }
}

TEST_CASE("Angles outside the limits are accepted with a warning") {
  const auto r = runRemedi("fk 0 0 0 1.0 0 0 0");  // joint 4 upper limit is 10 deg
  CHECK(r.status == 0);
  CHECK_THAT(r.err, Contains("warning") && Contains("Q4"));
}

TEST_CASE("remedi --help and --version exit 0") {
  CHECK(runRemedi("--help").status == 0);
  const auto v = runRemedi("--version");
  CHECK(v.status == 0);
  CHECK_THAT(v.out, Contains("remedi"));
}
