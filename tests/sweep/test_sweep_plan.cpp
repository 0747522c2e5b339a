// The sweep library against independent oracles: the Wilson interval against its closed
// form and published values, the p95 against its nearest-rank definition, the random axes'
// draws against their distributions' moments, and the plan against the grid's product.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <set>

#include "remedi/scenarios/yaml_util.hpp"
#include "remedi/sweep/collect.hpp"
#include "remedi/sweep/stats.hpp"
#include "remedi/sweep/sweep.hpp"

using namespace remedi::sweep;
namespace fs = std::filesystem;

namespace {

fs::path writeSweep(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "remedi_sweep_plan";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

std::string scenario(const std::string& name) {
  return std::string(REMEDI_TEST_ROOT) + "/scenarios/" + name;
}

}  // namespace

TEST_CASE("Wilson 95 % interval: the closed form, and published values") {
  // Published: Newcombe (1998), Statistics in Medicine 17, table I (Wilson "score" method):
  // 81/263 -> 0.2553-0.3662; 15/148 -> 0.0624-0.1605; 0/20 -> 0-0.1611; 1/29 -> 0.0061-0.1718.
  struct Case {
    std::size_t k, n;
    double lo, hi;
  };
  for (const Case c : {Case{81, 263, 0.2553, 0.3662}, Case{15, 148, 0.0624, 0.1605},
                       Case{0, 20, 0.0, 0.1611}, Case{1, 29, 0.0061, 0.1718}}) {
    const Interval w = wilsonInterval(c.k, c.n);
    CHECK(w.lo == Approx(c.lo).margin(6e-5));
    CHECK(w.hi == Approx(c.hi).margin(6e-5));
  }
  // The closed form (2k + z^2 -+ z sqrt(z^2 + 4k(n-k)/n)) / (2(n + z^2)), another algebra.
  const double z = 1.959963984540054;
  for (std::size_t n : {1u, 7u, 10u, 100u}) {
    for (std::size_t k = 0; k <= n; ++k) {
      const double kk = static_cast<double>(k), nn = static_cast<double>(n);
      const double root = z * std::sqrt(z * z + 4.0 * kk * (nn - kk) / nn);
      const Interval w = wilsonInterval(k, n);
      CHECK(w.lo ==
            Approx(std::max(0.0, (2 * kk + z * z - root) / (2 * (nn + z * z)))).margin(1e-12));
      CHECK(w.hi ==
            Approx(std::min(1.0, (2 * kk + z * z + root) / (2 * (nn + z * z)))).margin(1e-12));
    }
  }
}

TEST_CASE("p95 is the nearest rank, median the middle, of the finite values") {
  std::vector<double> v(100);
  std::iota(v.begin(), v.end(), 1.0);  // 1 ... 100
  std::reverse(v.begin(), v.end());
  Distribution5 d = describeValues(v);
  CHECK(d.n == 100);
  CHECK(d.p95 == 95.0);  // 95 of 100 values are <= 95
  CHECK(d.median == 50.5);
  CHECK(d.min == 1.0);
  CHECK(d.max == 100.0);
  // n = 21: ceil(0.95 * 21) = ceil(19.95) = 20 -> the 20th smallest.
  std::vector<double> w(21);
  std::iota(w.begin(), w.end(), 0.0);
  w.push_back(std::nan(""));
  d = describeValues(w);
  CHECK(d.n == 21);
  CHECK(d.p95 == 19.0);
  CHECK(d.median == 10.0);
  // By definition: the smallest x with at least 95 % of the values <= x, found by brute force.
  for (std::size_t n = 1; n <= 60; ++n) {
    std::vector<double> u(n);
    for (std::size_t i = 0; i < n; ++i) u[i] = std::sin(static_cast<double>(i * 7 + 1));
    double best = INFINITY;
    for (double x : u) {
      const auto below = std::count_if(u.begin(), u.end(), [x](double y) { return y <= x; });
      if (100 * static_cast<std::size_t>(below) >= 95 * n) best = std::min(best, x);
    }
    CHECK(describeValues(u).p95 == best);
  }
  CHECK(describeValues({}).n == 0);
}

TEST_CASE("the random axes' draws have their distributions' moments, and repeat with the seed") {
  Draws a(7), b(7);
  constexpr int kN = 20000;
  double su = 0, sn = 0, sn2 = 0, slog = 0;
  const RandomAxis uni{"k", Distribution::kUniform, 2.0, 4.0};
  const RandomAxis nor{"k", Distribution::kNormal, 1.0, 0.5};
  const RandomAxis lu{"k", Distribution::kLogUniform, 0.01, 1.0};
  for (int i = 0; i < kN; ++i) {
    const double u = a.draw(uni), n = a.draw(nor), l = a.draw(lu);
    CHECK(u == b.draw(uni));
    CHECK(n == b.draw(nor));
    CHECK(l == b.draw(lu));
    REQUIRE((u >= 2.0 && u < 4.0));
    REQUIRE((l >= 0.01 && l < 1.0));
    su += u;
    sn += n;
    sn2 += n * n;
    slog += std::log10(l);
  }
  CHECK(su / kN == Approx(3.0).margin(0.02));  // sd of the mean: 0.0041
  CHECK(sn / kN == Approx(1.0).margin(0.02));  // 0.0035
  CHECK(std::sqrt(sn2 / kN - (sn / kN) * (sn / kN)) == Approx(0.5).margin(0.01));
  CHECK(slog / kN == Approx(-1.0).margin(0.02));  // log10 uniform on [-2, 0]
}

TEST_CASE("the plan: cells are the grid's product, ids stable, every run's --set exact") {
  const fs::path p = writeSweep(
      "plan.yaml", "name: p\nscenario: " + scenario("joint_hold.yaml") +
                       "\nset: {duration: 1.2}\nseeds: [3, 4]\n"
                       "grid:\n"
                       "  - {key: plant.ft.noise_force, values: [0.1, 0.2, 0.3]}\n"
                       "  - {key: firmware.kp_position, range: {from: 10, to: 30, step: 10}}\n"
                       "random:\n  samples: 2\n  axes:\n"
                       "    - {key: plant.ft.noise_torque, uniform: [0.001, 0.002]}\n");
  const SweepSpec spec = loadSweep(p.string(), REMEDI_TEST_ROOT);
  const Plan plan = planSweep(spec);
  CHECK(plan.cells == 9);
  REQUIRE(plan.runs.size() == 9 * 2 * 2);
  std::set<std::string> ids, combos;
  for (const Run& r : plan.runs) {
    ids.insert(r.id);
    std::string c;
    for (const auto& s : r.sets) c += s + " ";
    combos.insert(c + std::to_string(*r.seed));
    CHECK(r.sets.front() == "duration=1.2");
  }
  CHECK(ids.size() == plan.runs.size());
  CHECK(combos.size() == plan.runs.size());  // no two runs alike
  CHECK(plan.runs[0].id == "r0000");
  CHECK(plan.runs[35].id == "r0035");
  // Row-major, the last grid axis fastest, then the sample, then the seed.
  CHECK(plan.runs[0].params[1].second == "10");
  CHECK(plan.runs[4].params[1].second == "20");
  CHECK(plan.runs[12].params[0].second == "0.2");
  CHECK(*plan.runs[1].seed == 4);
  CHECK(plan.runs[0].params[2].second == plan.runs[1].params[2].second);  // same sample
  CHECK(plan.runs[0].params[2].second != plan.runs[2].params[2].second);  // next sample
  // The same file plans the same runs; the plan reads back from its JSON.
  const Plan again = planSweep(loadSweep(p.string(), REMEDI_TEST_ROOT));
  CHECK(toJson(again) == toJson(plan));
  CHECK(toJson(planFromJson(toJson(plan), "x")) == toJson(plan));
}

TEST_CASE("a bad sweep file names its line and key: FILE:LINE: KEY: expected X, got Y") {
  const std::string head = "scenario: " + scenario("joint_hold.yaml") + "\n";
  struct Case {
    const char* body;
    const char* message;
  };
  for (const Case c : {
           Case{"seeds: [1, -2]\n", ":2: seeds[1]: expected a whole number"},
           Case{"grid:\n  - {key: duration, values: []}\n",
                ":3: grid[0].values: expected a non-empty list"},
           Case{"grid:\n  - {key: duration, range: {from: 1, to: 2}}\n",
                ":3: grid[0].range: expected a step or a count"},
           Case{"grid:\n  - {key: duration, range: {from: 1, to: 2, step: 0}}\n",
                ":3: grid[0].range.step: expected a number > 0"},
           Case{"grid:\n  - {key: seed, values: [1]}\n",
                ":3: grid[0].key: expected a scenario key"},
           Case{"grid:\n  - {key: firmware.nope, values: [1]}\n",
                ":3: grid[0].key: expected a key and value that joint_hold accepts"},
           Case{"random:\n  samples: 2\n  axes:\n    - {key: duration, log_uniform: [0, 1]}\n",
                ":5: random.axes[0].log_uniform: expected [low, high] with 0 < low < high"},
           Case{"metrics:\n  - {summary: metrics.nope}\n",
                ":3: metrics[0].summary: expected a number or boolean"},
           Case{"metrics:\n  - {name: x, expectation: no such}\n",
                ":3: metrics[0].expectation: expected the name of an expectation"},
           Case{"sweeps: 1\n", ":2: sweeps: expected one of name"},
       }) {
    const fs::path p = writeSweep("bad.yaml", head + c.body);
    INFO(c.body);
    try {
      loadSweep(p.string(), REMEDI_TEST_ROOT);
      FAIL("accepted");
    } catch (const remedi::scenarios::InputError& e) {
      CHECK_THAT(e.what(), Catch::Contains(p.string() + c.message));
    }
  }
}

TEST_CASE("summaryValue reads a summary.json path: keys, list positions, booleans") {
  const auto j = nlohmann::json::parse(
      R"({"passed": true, "metrics": {"ticks": 5, "tau": [1.5, 2.5]}, "teleop": {"a": {"b": null}}})");
  CHECK(*summaryValue(j, "passed") == 1.0);
  CHECK(*summaryValue(j, "metrics.ticks") == 5.0);
  CHECK(*summaryValue(j, "metrics.tau[1]") == 2.5);
  CHECK_FALSE(summaryValue(j, "metrics.tau[2]"));
  CHECK_FALSE(summaryValue(j, "teleop.a.b"));
  CHECK_FALSE(summaryValue(j, "nope"));
  CHECK(csvField("a,b") == "\"a,b\"");
  CHECK(csvField("say \"x\"") == "\"say \"\"x\"\"\"");
  CHECK(csvField("plain") == "plain");
}
