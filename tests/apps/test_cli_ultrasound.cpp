// The ultrasound image's outputs as a user gets them (issue 19): the log columns us_coupled and
// us_view_<organ> (only with imaging on, after `fault`, every 33 ticks and held between),
// checked against the log's own contact ground truth and against the same run without
// imaging; remedi snapshot --ultrasound. docs/ultrasound.md.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "support/scenario_cli.hpp"

using remedi::test::Log;
using remedi::test::readLog;
using remedi::test::runRemedi;
using remedi::test::scenarioPath;
namespace fs = std::filesystem;

namespace {

fs::path tmpDir() {
  return remedi::test::tmpDirOf("remedi_cli_ultrasound");
}

std::string bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The log without its columns from the first us_ one on, line by line.
std::string withoutUsColumns(const std::string& log) {
  std::stringstream in(log), out;
  std::string line;
  std::size_t keep = 0;
  bool header = true;
  while (std::getline(in, line)) {
    if (header) {
      keep = 0;
      for (std::size_t p = 0, n = 0; p != std::string::npos; ++n) {
        const std::size_t q = line.find(',', p);
        if (line.compare(p, 3, "us_") == 0) break;
        keep = n + 1;
        p = q == std::string::npos ? q : q + 1;
      }
      header = false;
    }
    std::size_t p = 0;
    for (std::size_t n = 0; n < keep && p != std::string::npos; ++n) {
      p = line.find(',', p + (n ? 1 : 0));
    }
    out << line.substr(0, p) << "\n";
  }
  return out.str();
}

}  // namespace

TEST_CASE("imaging on adds us_ columns after fault and changes nothing else in the log") {
  const fs::path on = tmpDir() / "press_on", off = tmpDir() / "press_off";
  const std::string file = scenarioPath("press_abdomen.yaml");
  REQUIRE(runRemedi("run " + file + " --out " + off.string() + " --quiet --no-report").status == 0);
  REQUIRE(runRemedi("run " + file + " --out " + on.string() +
                    " --quiet --no-report --set patient.imaging.enabled=true")
              .status == 0);
  const std::string log_off = bytes(off / "log.csv"), log_on = bytes(on / "log.csv");
  CHECK(log_off.find("us_") == std::string::npos);
  const std::string header = log_on.substr(0, log_on.find('\n'));
  CHECK(header.find(",fault,us_coupled,us_view_liver,") != std::string::npos);
  CHECK(withoutUsColumns(log_on) == log_off);
}

TEST_CASE("liver_scan: us_coupled follows the contact ground truth, held between 30 Hz samples") {
  const Log log = remedi::test::runScenarioOk(tmpDir(), scenarioPath("liver_scan.yaml"), "liver");
  std::size_t lifted = 0, changes_off_grid = 0;
  for (std::size_t r = 0; r < log.rows(); ++r) {
    // Oracle: the tissue's indentation at the tip (the log's ground truth). The convex face
    // lies behind its centre, so no face element is in the skin while the tip is not.
    if (r % 33 == 0 && log(r, "indent") == 0.0) {
      ++lifted;
      if (log(r, "us_coupled") != 0.0) FAIL("row " << r << ": coupled " << log(r, "us_coupled"));
    }
    if (r > 0 && r % 33 != 0) {
      for (const char* c : {"us_coupled", "us_view_liver", "us_view_gallbladder"}) {
        changes_off_grid += log(r, c) != log(r - 1, c) ? 1 : 0;
      }
    }
  }
  CHECK(lifted > 100);
  CHECK(changes_off_grid == 0);
  // The hold (14-24 s): the gallbladder in the image the whole time, most lines coupled.
  double gb_min = 1.0, coupled_min = 1.0;
  for (std::size_t r = log.at(14.0); r <= log.at(24.0); ++r) {
    gb_min = std::min(gb_min, log(r, "us_view_gallbladder"));
    coupled_min = std::min(coupled_min, log(r, "us_coupled"));
  }
  CHECK(gb_min > 0.02);
  CHECK(coupled_min > 0.8);
}

TEST_CASE("remedi snapshot --ultrasound writes the image as a PNG, without the scene") {
  const fs::path png = tmpDir() / "us.png";
  const auto r = runRemedi("snapshot " + scenarioPath("press_abdomen.yaml") +
                           " --at 3 --ultrasound " + png.string());
  INFO(r.err);
  REQUIRE(r.status == 0);
  const std::string b = bytes(png);
  REQUIRE(b.size() > 1000);
  CHECK(b.substr(1, 3) == "PNG");
  const auto none = runRemedi("snapshot " + scenarioPath("press_abdomen.yaml") + " --at 3");
  CHECK(none.status == 2);
}
