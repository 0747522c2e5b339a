// The sweep report (DIR/sweep.html, docs/sweeps.md) in headless chromium: no error in the
// console, one heat map per value of the axis outside it, each heat-map cell's pass rate
// equal to the one counted from sweep.csv's rows, each metric's distribution plotting one
// point per run that has the value, and every failed run linked to a file that exists.
#include <catch2/catch.hpp>

#include <fstream>
#include <map>

#include "headless_chromium.hpp"
#include "support/run_command.hpp"
#include "support/scenario_cli.hpp"
#include "support/sweep_csv.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using remedi::test::HeadlessChromium;

TEST_CASE("sweep report in chromium: heat maps, distributions and the failed runs' links") {
  const fs::path dir = remedi::test::tmpDirOf("remedi_sweep_browser");
  fs::remove_all(dir / "out");
  const fs::path file = dir / "map.yaml";
  std::ofstream(file)
      << "name: map\nscenario: " << remedi::test::scenarioPath("joint_hold.yaml")
      << "\nset: {duration: 1.2}\nseeds: [1, 2]\n"
      << "grid:\n  - {key: initial, values: [q_init_homed_enabled, q_init_homed_off]}\n"
      << "  - {key: plant.ft.noise_force, values: [0.05, 0.1]}\n"
      << "  - {key: firmware.kp_position, values: [20, 500000]}\n"
      << "heatmap: {x: initial, y: firmware.kp_position}\n"
      << "metrics:\n  - {name: fe, summary: metrics.following_error_rms_all_joints_rad}\n";
  const auto r = remedi::test::runRemedi("sweep " + file.string() + " --out " +
                                         (dir / "out").string() + " --jobs 2 --quiet");
  INFO(r.err);
  REQUIRE(r.status == 1);
  // The oracle: pass rates per (noise, initial, kp) counted from the rows of sweep.csv.
  std::map<std::string, std::pair<int, int>> counted;  // key -> passed, finished
  int with_fe = 0;
  for (const auto& row : remedi::test::readSweepCsv(dir / "out/sweep.csv")) {
    auto& c = counted[row.at("plant.ft.noise_force") + "|" + row.at("initial") + "|" +
                      row.at("firmware.kp_position")];
    c.first += row.at("passed") == "1";
    ++c.second;
    with_fe += !row.at("fe").empty();
  }
  REQUIRE(counted.size() == 8);

  HeadlessChromium browser(1400, 1000, 90.0);  // a hang guard, as kBrowserBudget
  browser.open("file://" + (dir / "out/sweep.html").string());
  REQUIRE(browser.waitFor("document.body.getAttribute('data-ready') === '1'", 45));
  const json page = browser.evaluate(R"JS((function () {
    var maps = {};
    document.querySelectorAll('table.heat').forEach(function (t) {
      var xs = [].map.call(t.rows[0].cells, function (c) { return c.textContent; }).slice(1);
      var cells = {};
      for (var i = 1; i < t.rows.length; ++i) {
        var y = t.rows[i].cells[0].textContent;
        for (var j = 1; j < t.rows[i].cells.length; ++j)
          cells[xs[j - 1] + '|' + y] = Number(t.rows[i].cells[j].getAttribute('data-rate'));
      }
      maps[t.getAttribute('data-heatmap')] = cells;
    });
    var links = [].map.call(document.querySelectorAll('table.failed a'), function (a) { return a.getAttribute('href'); });
    var fe = document.querySelector('[data-metric="fe"]');
    return JSON.stringify({maps: maps, links: links, fe_points: fe ? Number(fe.getAttribute('data-points')) : -1,
                           graphs: document.querySelectorAll('.dygraph-rangesel-fgcanvas, canvas').length,
                           js_errors: window.remediErrors.length});
  })())JS");
  const json state = json::parse(page.get<std::string>());
  INFO(state.dump());
  for (const std::string& e : browser.errors()) UNSCOPED_INFO(e);
  CHECK(browser.errors().empty());
  CHECK(state["js_errors"] == 0);
  REQUIRE(state["maps"].size() == 2);  // one per noise_force
  for (const auto& [key, c] : counted) {
    const std::string noise = key.substr(0, key.find('|'));
    const std::string cell = key.substr(key.find('|') + 1);
    INFO(key);
    const json& map = state["maps"]["plant.ft.noise_force = " + noise];
    REQUIRE(map.contains(cell));
    CHECK(map[cell].get<double>() == Approx(static_cast<double>(c.first) / c.second));
  }
  CHECK(state["fe_points"] == with_fe);
  CHECK(state["graphs"].get<int>() > 0);
  int failed = 0;
  for (const auto& [key, c] : counted) failed += c.second - c.first;
  REQUIRE(state["links"].size() == static_cast<std::size_t>(failed));
  for (const auto& l : state["links"]) CHECK(fs::exists(dir / "out" / l.get<std::string>()));
}
