// `remedi report DIR` and the report of `remedi run`: exit statuses and messages, and a
// report that cannot be written leaves the run's own outputs exactly as they are.
#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/scenario_cli.hpp"

namespace {

namespace fs = std::filesystem;
using remedi::test::runRemedi;
using remedi::test::scenarioPath;
using remedi::test::slurp;

const fs::path& dir() {
  static const fs::path d = remedi::test::tmpDirOf("remedi_report_cli");
  return d;
}

// REMEDI_JS_DIR for the commands run while it lives.
struct JsDir {
  explicit JsDir(const std::string& d) { ::setenv("REMEDI_JS_DIR", d.c_str(), 1); }
  ~JsDir() { ::unsetenv("REMEDI_JS_DIR"); }
};

const std::string kShortRun = " --quiet --set duration=0.5 --set expect=[]";

}  // namespace

TEST_CASE("remedi run writes report.html and --no-report skips it and removes an older one") {
  const fs::path out = dir() / "run";
  auto r =
      runRemedi("run " + scenarioPath("joint_hold.yaml") + " --out " + out.string() + kShortRun);
  INFO(r.err);
  REQUIRE(r.status == 0);
  CHECK(fs::file_size(out / "report.html") > 100'000);
  CHECK(r.out.empty());  // --quiet: nothing on stdout
  r = runRemedi("run " + scenarioPath("joint_hold.yaml") + " --out " + out.string() + kShortRun +
                " --no-report");
  REQUIRE(r.status == 0);
  CHECK_FALSE(fs::exists(out / "report.html"));
  // `remedi report` builds it for the finished run.
  r = runRemedi("report " + out.string());
  INFO(r.err);
  CHECK(r.status == 0);
  CHECK(r.out.find("report.html") != std::string::npos);
  CHECK(fs::exists(out / "report.html"));
  CHECK_FALSE(fs::exists(out / "report.html.tmp"));
}

TEST_CASE(
    "a report that cannot be written exits 3 naming it and leaves log.csv and summary.json "
    "intact") {
  const fs::path good = dir() / "good", bad = dir() / "bad";
  auto r =
      runRemedi("run " + scenarioPath("joint_hold.yaml") + " --out " + good.string() + kShortRun);
  REQUIRE(r.status == 0);
  {
    JsDir missing((dir() / "no-javascript-here").string());
    r = runRemedi("run " + scenarioPath("joint_hold.yaml") + " --out " + bad.string() + kShortRun);
  }
  INFO(r.err);
  CHECK(r.status == 3);
  CHECK(r.err.find("output lost: " + (bad / "report.html").string()) != std::string::npos);
  CHECK(r.err.find("no-javascript-here/dygraphs/dygraph.min.js") != std::string::npos);
  CHECK(r.err.find("libjs-dygraphs") != std::string::npos);
  CHECK_FALSE(fs::exists(bad / "report.html"));
  // The run's own outputs are those of the run that wrote its report.
  CHECK(slurp(bad / "log.csv") == slurp(good / "log.csv"));
  const auto summary = nlohmann::json::parse(slurp(bad / "summary.json"));
  CHECK(summary["finished"] == true);
  CHECK(summary["passed"] == true);
  CHECK(summary["output_errors"].empty());
  // Once the package is there, `remedi report` builds it.
  r = runRemedi("report " + bad.string() + " --quiet");
  CHECK(r.status == 0);
  CHECK(fs::exists(bad / "report.html"));
}

TEST_CASE("remedi report: a folder that is not a run exits 2 naming what is missing") {
  auto r = runRemedi("report " + (dir() / "nowhere").string());
  CHECK(r.status == 2);
  CHECK(r.err.find("nowhere: expected a run's output folder") != std::string::npos);
  const fs::path partial = dir() / "partial";
  fs::create_directories(partial);
  { std::ofstream(partial / "log.csv") << "t,state\n0,Startup\n"; }
  r = runRemedi("report " + partial.string());
  CHECK(r.status == 2);
  CHECK(r.err.find("summary.json: expected a file of a run") != std::string::npos);
  { std::ofstream(partial / "summary.json") << "{not json"; }
  { std::ofstream(partial / "scenario.yaml") << "name: x\nduration: 1\n"; }
  r = runRemedi("report " + partial.string());
  CHECK(r.status == 2);
  CHECK(r.err.find("summary.json: expected a run's summary (JSON)") != std::string::npos);
  r = runRemedi("report");
  CHECK(r.status == 2);
}

TEST_CASE("remedi report: a missing JavaScript library exits 3 naming the file and the package") {
  const fs::path out = dir() / "nolib";
  REQUIRE(runRemedi("run " + scenarioPath("joint_hold.yaml") + " --out " + out.string() +
                    kShortRun + " --no-report")
              .status == 0);
  // Only three.js missing: a folder with dygraphs but not three.
  const fs::path js = dir() / "js-without-three";
  fs::create_directories(js / "dygraphs");
  fs::copy_file("/usr/share/javascript/dygraphs/dygraph.min.js", js / "dygraphs/dygraph.min.js",
                fs::copy_options::overwrite_existing);
  fs::copy_file("/usr/share/javascript/dygraphs/dygraph.min.css", js / "dygraphs/dygraph.min.css",
                fs::copy_options::overwrite_existing);
  const auto r = runRemedi("report " + out.string() + " --js-dir " + js.string());
  INFO(r.err);
  CHECK(r.status == 3);
  CHECK(r.err.find((js / "three/three.min.js").string()) != std::string::npos);
  CHECK(r.err.find("libjs-three") != std::string::npos);
  CHECK_FALSE(fs::exists(out / "report.html"));
}
