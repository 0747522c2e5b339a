#include "remedi/sweep/collect.hpp"

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "remedi/sweep/executor.hpp"
#include "remedi/sweep/files.hpp"
#include "remedi/sweep/stats.hpp"

namespace remedi::sweep {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json numberOrNull(const std::optional<double>& v) {
  return v && std::isfinite(*v) ? json(*v) : json(nullptr);
}

}  // namespace

std::optional<double> summaryValue(const json& summary, const std::string& path) {
  const json* cur = &summary;
  std::size_t i = 0;
  while (i < path.size()) {
    if (path[i] == '.') {
      ++i;
      continue;
    }
    if (path[i] == '[') {
      const std::size_t e = path.find(']', i);
      if (e == std::string::npos || !cur->is_array()) return std::nullopt;
      std::size_t k = 0;
      try {
        k = std::stoul(path.substr(i + 1, e - i - 1));
      } catch (const std::exception&) {
        return std::nullopt;
      }
      if (k >= cur->size()) return std::nullopt;
      cur = &(*cur)[k];
      i = e + 1;
      continue;
    }
    std::size_t e = i;
    while (e < path.size() && path[e] != '.' && path[e] != '[') ++e;
    const std::string key = path.substr(i, e - i);
    if (!cur->is_object() || !cur->contains(key)) return std::nullopt;
    cur = &(*cur)[key];
    i = e;
  }
  if (cur->is_boolean()) return cur->get<bool>() ? 1.0 : 0.0;
  if (cur->is_number()) return cur->get<double>();
  return std::nullopt;
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) {
    if (c == '"') o += '"';
    o += c;
  }
  return o + "\"";
}

Collected collect(const std::string& dir, const Plan& plan) {
  const SweepSpec& spec = plan.spec;
  Collected out;
  out.runs = plan.runs.size();
  // The parameter columns: the grid keys, then the random keys (every run has them all).
  std::vector<std::string> param_keys;
  for (const auto& a : spec.grid) param_keys.push_back(a.key);
  for (const auto& a : spec.random) param_keys.push_back(a.key);

  std::ostringstream csv;
  csv << "id,scenario";
  for (const auto& k : param_keys) csv << "," << csvField(k);
  csv << ",seed,outcome,passed";
  for (const auto& m : spec.metrics) csv << "," << csvField(m.name);
  csv << "\n";

  struct CellAcc {
    std::size_t runs = 0, finished = 0, passed = 0;
    std::map<std::string, std::vector<double>> metrics;
  };
  std::vector<CellAcc> cells(plan.cells);
  std::map<std::string, std::size_t> outcomes;
  json failed = json::array();
  out.runs_table = json::array();

  for (const Run& r : plan.runs) {
    const fs::path rd = runDir(dir, r);
    const json st = readJsonFile(rd / "status.json");
    const json summary = readJsonFile(rd / "summary.json");
    std::string outcome = "not_run";
    if (st.is_object() && st.contains("outcome") && st["outcome"].is_string()) {
      outcome = st["outcome"].get<std::string>();
    }
    const bool done = outcome != "not_run";
    const bool passed = outcome == "passed";
    ++outcomes[outcome];
    CellAcc& cell = cells.at(r.cell);
    ++cell.runs;
    if (done) {
      ++out.finished;
      ++cell.finished;
    } else {
      ++out.not_run;
    }
    if (passed) {
      ++out.passed;
      ++cell.passed;
    }
    std::string seed;
    if (r.seed) {
      seed = std::to_string(*r.seed);
    } else if (summary.is_object() && summary.contains("seed") &&
               summary["seed"].is_number_unsigned()) {
      seed = std::to_string(summary["seed"].get<std::uint64_t>());
    }
    csv << r.id << "," << csvField(r.scenario_name);
    for (const auto& [k, v] : r.params) csv << "," << csvField(v);
    csv << "," << seed << "," << outcome << "," << (done ? (passed ? "1" : "0") : "");
    json jr{{"id", r.id},   {"cell", r.cell},     {"scenario", r.scenario_name},
            {"seed", seed}, {"outcome", outcome}, {"passed", done ? json(passed) : json(nullptr)}};
    jr["params"] = json::object();
    for (const auto& [k, v] : r.params) jr["params"][k] = v;
    jr["metrics"] = json::object();
    for (const Metric& m : spec.metrics) {
      std::optional<double> v;
      if (done && summary.is_object()) {
        if (!m.summary.empty()) {
          v = summaryValue(summary, m.summary);
        } else if (summary.contains("expectations") && summary["expectations"].is_array()) {
          for (const auto& e : summary["expectations"]) {
            if (e.is_object() && e.value("name", std::string()) == m.expectation &&
                e.contains("value") && e["value"].is_number()) {
              v = e["value"].get<double>();
              break;
            }
          }
        }
      }
      csv << "," << (v && std::isfinite(*v) ? formatNumber(*v) : "");
      jr["metrics"][m.name] = numberOrNull(v);
      if (v) cell.metrics[m.name].push_back(*v);
    }
    csv << "\n";
    jr["message"] = st.is_object() ? st.value("message", std::string()) : std::string();
    std::error_code ec;
    jr["report"] = fs::exists(rd / "report.html", ec) ? "runs/" + r.id + "/report.html" : "";
    if (done && !passed) {
      failed.push_back(
          {{"id", r.id}, {"outcome", outcome}, {"cell", r.cell}, {"message", jr["message"]}});
    }
    out.runs_table.push_back(jr);
  }

  json j;
  j["name"] = spec.name;
  j["description"] = spec.description;
  j["runs"] = out.runs;
  j["finished"] = out.finished;
  j["passed"] = out.passed;
  j["not_run"] = out.not_run;
  j["outcomes"] = outcomes;
  auto rate = [](std::size_t k, std::size_t n, json& into) {
    if (n == 0) {
      into["pass_rate"] = nullptr;
      into["wilson95"] = nullptr;
      return;
    }
    const Interval w = wilsonInterval(k, n);
    into["pass_rate"] = static_cast<double>(k) / static_cast<double>(n);
    into["wilson95"] = {w.lo, w.hi};
  };
  rate(out.passed, out.finished, j);
  j["cell_axes"] = plan.cell_axes;
  j["random_axes"] = json::array();
  for (const auto& a : spec.random) j["random_axes"].push_back(a.key);
  j["metrics"] = json::array();
  for (const auto& m : spec.metrics) j["metrics"].push_back(m.name);
  j["heatmap"] = {{"x", spec.heatmap_x}, {"y", spec.heatmap_y}};
  j["cells"] = json::array();
  for (std::size_t c = 0; c < plan.cells; ++c) {
    const CellAcc& a = cells[c];
    json jc{{"cell", c}, {"runs", a.runs}, {"finished", a.finished}, {"passed", a.passed}};
    jc["params"] = json::object();
    for (std::size_t k = 0; k < plan.cell_axes.size(); ++k) {
      jc["params"][plan.cell_axes[k]] = plan.cell_values.at(c).at(k);
    }
    rate(a.passed, a.finished, jc);
    jc["metrics"] = json::object();
    for (const Metric& m : spec.metrics) {
      const auto it = a.metrics.find(m.name);
      const Distribution5 d =
          describeValues(it == a.metrics.end() ? std::vector<double>{} : it->second);
      jc["metrics"][m.name] = d.n == 0 ? json{{"n", 0},
                                              {"min", nullptr},
                                              {"median", nullptr},
                                              {"p95", nullptr},
                                              {"max", nullptr}}
                                       : json{{"n", d.n},
                                              {"min", d.min},
                                              {"median", d.median},
                                              {"p95", d.p95},
                                              {"max", d.max}};
    }
    j["cells"].push_back(jc);
  }
  j["failed_runs"] = failed;
  writeTextFile(fs::path(dir) / "sweep.csv", csv.str());
  writeTextFile(fs::path(dir) / "sweep.json", j.dump(1) + "\n");
  out.sweep = j;
  return out;
}

}  // namespace remedi::sweep
