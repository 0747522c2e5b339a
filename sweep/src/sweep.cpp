#include "remedi/sweep/sweep.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <set>

#include "remedi/scenarios/run_result.hpp"
#include "remedi/scenarios/scenario.hpp"
#include "remedi/scenarios/yaml_util.hpp"

namespace remedi::sweep {

namespace fs = std::filesystem;
using nlohmann::json;
using scenarios::fail;
using scenarios::InputError;

namespace {

void checkKeys(const std::string& file, const YAML::Node& node, const std::string& path,
               const std::vector<std::string>& allowed) {
  if (!node.IsMap()) fail(file, node, path, "a mapping", scenarios::describe(node));
  for (const auto& kv : node) {
    const std::string k = kv.first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), k) == allowed.end()) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(file, kv.first, path.empty() ? k : path + "." + k, "one of " + list,
           "an unknown key '" + k + "'");
    }
  }
}

std::string readString(const std::string& file, const YAML::Node& node, const std::string& key) {
  if (!node.IsScalar()) fail(file, node, key, "a string", scenarios::describe(node));
  return node.Scalar();
}

std::uint64_t readWhole(const std::string& file, const YAML::Node& node, const std::string& key) {
  const std::string t = node.IsScalar() ? node.Scalar() : "";
  std::uint64_t v = 0;
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (t.empty() || !node.IsScalar() || !scenarios::isUntagged(node) || r.ec != std::errc() ||
      r.ptr != t.data() + t.size() || !std::isdigit(static_cast<unsigned char>(t[0]))) {
    fail(file, node, key, "a whole number in [0, 2^64 - 1]", scenarios::describeNumber(node));
  }
  return v;
}

bool isKeyPath(const std::string& k) {
  if (k.empty() || k.front() == '.' || k.back() == '.' || k.find("..") != std::string::npos)
    return false;
  return std::all_of(k.begin(), k.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.';
  });
}

bool isName(const std::string& k) {
  return !k.empty() && std::all_of(k.begin(), k.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '.' || c == '-';
  });
}

// A YAML value as the text of a --set: a plain scalar as written, anything else in flow
// style ([1, 2], {a: 1}).
std::string valueText(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

std::string readSetKey(const std::string& file, const YAML::Node& node, const std::string& key) {
  const std::string k = readString(file, node, key);
  if (!isKeyPath(k)) fail(file, node, key, "a --set key (names joined by dots)", "'" + k + "'");
  if (k == "seed") {
    fail(file, node, key, "a scenario key (the runs' seeds are the sweep's `seeds`)", "'seed'");
  }
  return k;
}

GridAxis readGridAxis(const std::string& file, const YAML::Node& n, const std::string& path) {
  checkKeys(file, n, path, {"key", "values", "range"});
  GridAxis axis;
  if (!n["key"]) fail(file, n, path + ".key", "a --set key", "none");
  axis.key = readSetKey(file, n["key"], path + ".key");
  if (n["values"] && n["range"]) {
    fail(file, n["range"], path + ".range", "either values or range", "both");
  }
  if (n["values"]) {
    const YAML::Node v = n["values"];
    if (!v.IsSequence() || v.size() == 0) {
      fail(file, v, path + ".values", "a non-empty list", scenarios::describe(v));
    }
    for (const auto& e : v) axis.values.push_back(valueText(e));
  } else if (n["range"]) {
    const YAML::Node r = n["range"];
    const std::string rp = path + ".range";
    checkKeys(file, r, rp, {"from", "to", "step", "count"});
    if (!r["from"] || !r["to"]) fail(file, r, rp, "from and to", "a range without them");
    const double from = scenarios::readNumber(file, r["from"], rp + ".from");
    const double to = scenarios::readNumber(file, r["to"], rp + ".to");
    if (!(to >= from)) fail(file, r["to"], rp + ".to", "a number >= from", formatNumber(to));
    if (r["step"] && r["count"]) fail(file, r["count"], rp + ".count", "step or count", "both");
    if (r["step"]) {
      const double step = scenarios::readNumber(file, r["step"], rp + ".step");
      if (!(step > 0)) fail(file, r["step"], rp + ".step", "a number > 0", formatNumber(step));
      const double n_steps = std::floor((to - from) / step + 1e-9);
      if (n_steps > 100000) fail(file, r["step"], rp + ".step", "at most 100001 values", "more");
      for (int i = 0; i <= static_cast<int>(n_steps); ++i) {
        axis.values.push_back(formatNumber(from + i * step));
      }
    } else if (r["count"]) {
      const std::uint64_t c = readWhole(file, r["count"], rp + ".count");
      if (c < 1 || c > 100001)
        fail(file, r["count"], rp + ".count", "1 ... 100001", r["count"].Scalar());
      if (c == 1 && to != from)
        fail(file, r["count"], rp + ".count", "at least 2 when to > from", "1");
      for (std::uint64_t i = 0; i < c; ++i) {
        const double v =
            c == 1 ? from
                   : from + (to - from) * static_cast<double>(i) / static_cast<double>(c - 1);
        axis.values.push_back(formatNumber(v));
      }
    } else {
      fail(file, r, rp, "a step or a count", "neither");
    }
  } else {
    fail(file, n, path, "values or range", "neither");
  }
  return axis;
}

RandomAxis readRandomAxis(const std::string& file, const YAML::Node& n, const std::string& path) {
  checkKeys(file, n, path, {"key", "uniform", "normal", "log_uniform"});
  RandomAxis axis;
  if (!n["key"]) fail(file, n, path + ".key", "a --set key", "none");
  axis.key = readSetKey(file, n["key"], path + ".key");
  int kinds = 0;
  for (const char* k : {"uniform", "normal", "log_uniform"}) kinds += n[k] ? 1 : 0;
  if (kinds != 1) {
    fail(file, n, path, "exactly one of uniform, normal, log_uniform", std::to_string(kinds));
  }
  if (n["uniform"]) {
    const auto v = scenarios::readNumbers(file, n["uniform"], path + ".uniform", 2);
    if (!(v[1] > v[0]))
      fail(file, n["uniform"], path + ".uniform", "[low, high] with high > low", "high <= low");
    axis = {axis.key, Distribution::kUniform, v[0], v[1]};
  } else if (n["normal"]) {
    const auto v = scenarios::readNumbers(file, n["normal"], path + ".normal", 2);
    if (!(v[1] >= 0))
      fail(file, n["normal"], path + ".normal", "[mean, sd] with sd >= 0", "sd < 0");
    axis = {axis.key, Distribution::kNormal, v[0], v[1]};
  } else {
    const auto v = scenarios::readNumbers(file, n["log_uniform"], path + ".log_uniform", 2);
    if (!(v[0] > 0 && v[1] > v[0])) {
      fail(file, n["log_uniform"], path + ".log_uniform", "[low, high] with 0 < low < high",
           "[" + formatNumber(v[0]) + ", " + formatNumber(v[1]) + "]");
    }
    axis = {axis.key, Distribution::kLogUniform, v[0], v[1]};
  }
  return axis;
}

}  // namespace

std::string formatNumber(double v) {
  if (v == 0.0) return "0";  // also -0
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

Draws::Draws(std::uint64_t seed) : engine_(seed) {}

double Draws::uniform01() {
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double Draws::draw(const RandomAxis& axis) {
  switch (axis.distribution) {
    case Distribution::kUniform:
      return axis.a + (axis.b - axis.a) * uniform01();
    case Distribution::kLogUniform:
      return std::exp(std::log(axis.a) + (std::log(axis.b) - std::log(axis.a)) * uniform01());
    case Distribution::kNormal: {
      const double u1 = 1.0 - uniform01();  // (0, 1]
      const double u2 = uniform01();
      return axis.a + axis.b * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
    }
  }
  return axis.a;
}

SweepSpec loadSweep(const std::string& path, const std::string& root) {
  const YAML::Node doc = scenarios::loadYamlFile(path);
  const std::string& f = path;
  checkKeys(f, doc, "",
            {"name", "description", "scenario", "seed", "seeds", "set", "grid", "random", "metrics",
             "heatmap"});
  SweepSpec s;
  s.file = path;
  s.name = fs::path(path).stem().string();
  if (doc["name"]) {
    s.name = readString(f, doc["name"], "name");
    if (!isName(s.name))
      fail(f, doc["name"], "name", "a name of A-Z a-z 0-9 _ - .", "'" + s.name + "'");
  }
  if (doc["description"]) s.description = readString(f, doc["description"], "description");
  if (!doc["scenario"]) fail(f, doc, "scenario", "the base scenario (a path or a list)", "none");
  std::vector<std::pair<YAML::Node, std::string>> sc_nodes;
  if (doc["scenario"].IsSequence()) {
    if (doc["scenario"].size() == 0) fail(f, doc["scenario"], "scenario", "a non-empty list", "[]");
    for (std::size_t i = 0; i < doc["scenario"].size(); ++i) {
      sc_nodes.emplace_back(doc["scenario"][i], "scenario[" + std::to_string(i) + "]");
    }
  } else {
    sc_nodes.emplace_back(doc["scenario"], "scenario");
  }
  const fs::path base_dir = fs::absolute(fs::path(path)).parent_path();
  for (const auto& [node, key] : sc_nodes) {
    const fs::path p = readString(f, node, key);
    const fs::path abs = (p.is_absolute() ? p : base_dir / p).lexically_normal();
    std::error_code ec;
    if (!fs::is_regular_file(abs, ec)) {
      fail(f, node, key, "a scenario file (relative to the sweep file)", "no file " + abs.string());
    }
    const std::string stem = abs.stem().string();
    if (std::find(s.scenario_names.begin(), s.scenario_names.end(), stem) !=
        s.scenario_names.end()) {
      fail(f, node, key, "scenarios with different file names", "'" + stem + "' twice");
    }
    s.scenarios.push_back(abs.string());
    s.scenario_names.push_back(stem);
  }
  if (doc["seed"]) s.seed = readWhole(f, doc["seed"], "seed");
  if (const YAML::Node n = doc["seeds"]) {
    if (n.IsSequence()) {
      if (n.size() == 0) fail(f, n, "seeds", "a non-empty list", "[]");
      for (std::size_t i = 0; i < n.size(); ++i) {
        s.seeds.push_back(readWhole(f, n[i], "seeds[" + std::to_string(i) + "]"));
      }
    } else {
      checkKeys(f, n, "seeds", {"from", "to"});
      if (!n["from"] || !n["to"]) fail(f, n, "seeds", "{from: N, to: M} or a list", "no from/to");
      const std::uint64_t a = readWhole(f, n["from"], "seeds.from");
      const std::uint64_t b = readWhole(f, n["to"], "seeds.to");
      if (b < a || b - a >= 1000000)
        fail(f, n["to"], "seeds.to", "from ... from + 999999", n["to"].Scalar());
      for (std::uint64_t v = a; v <= b; ++v) s.seeds.push_back(v);
    }
    std::set<std::uint64_t> uniq(s.seeds.begin(), s.seeds.end());
    if (uniq.size() != s.seeds.size()) fail(f, n, "seeds", "different seeds", "a seed twice");
  }
  std::set<std::string> keys;
  if (const YAML::Node n = doc["set"]) {
    if (!n.IsMap()) fail(f, n, "set", "a mapping of --set keys to values", scenarios::describe(n));
    for (const auto& kv : n) {
      const std::string k = readSetKey(f, kv.first, "set." + kv.first.Scalar());
      keys.insert(k);
      s.sets.push_back(k + "=" + valueText(kv.second));
    }
  }
  if (const YAML::Node n = doc["grid"]) {
    if (!n.IsSequence()) fail(f, n, "grid", "a list of axes", scenarios::describe(n));
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string p = "grid[" + std::to_string(i) + "]";
      s.grid.push_back(readGridAxis(f, n[i], p));
      if (!keys.insert(s.grid.back().key).second) {
        fail(f, n[i]["key"], p + ".key", "a key no other axis or set has",
             "'" + s.grid.back().key + "' again");
      }
    }
  }
  if (const YAML::Node n = doc["random"]) {
    checkKeys(f, n, "random", {"samples", "axes"});
    if (!n["samples"] || !n["axes"]) fail(f, n, "random", "samples and axes", "not both");
    const std::uint64_t c = readWhole(f, n["samples"], "random.samples");
    if (c < 1 || c > 1000000)
      fail(f, n["samples"], "random.samples", "1 ... 1000000", n["samples"].Scalar());
    s.samples = static_cast<int>(c);
    if (!n["axes"].IsSequence() || n["axes"].size() == 0) {
      fail(f, n["axes"], "random.axes", "a non-empty list", scenarios::describe(n["axes"]));
    }
    for (std::size_t i = 0; i < n["axes"].size(); ++i) {
      const std::string p = "random.axes[" + std::to_string(i) + "]";
      s.random.push_back(readRandomAxis(f, n["axes"][i], p));
      if (!keys.insert(s.random.back().key).second) {
        fail(f, n["axes"][i]["key"], p + ".key", "a key no other axis or set has",
             "'" + s.random.back().key + "' again");
      }
    }
  }
  std::vector<std::pair<YAML::Node, std::size_t>> metric_nodes;
  if (const YAML::Node n = doc["metrics"]) {
    if (!n.IsSequence()) fail(f, n, "metrics", "a list", scenarios::describe(n));
    std::set<std::string> names;
    for (std::size_t i = 0; i < n.size(); ++i) {
      const std::string p = "metrics[" + std::to_string(i) + "]";
      checkKeys(f, n[i], p, {"name", "summary", "expectation"});
      Metric m;
      if (n[i]["summary"] && n[i]["expectation"])
        fail(f, n[i], p, "summary or expectation", "both");
      if (n[i]["summary"]) {
        m.summary = readString(f, n[i]["summary"], p + ".summary");
      } else if (n[i]["expectation"]) {
        m.expectation = readString(f, n[i]["expectation"], p + ".expectation");
      } else {
        fail(f, n[i], p, "a summary path or an expectation name", "neither");
      }
      m.name = n[i]["name"] ? readString(f, n[i]["name"], p + ".name") : m.summary;
      if (m.name.empty() || !isName(m.name)) {
        fail(f, n[i]["name"] ? n[i]["name"] : n[i], p + ".name",
             "a column name of A-Z a-z 0-9 _ - .", "'" + m.name + "'");
      }
      if (!names.insert(m.name).second)
        fail(f, n[i], p + ".name", "a name no other metric has", "'" + m.name + "' again");
      s.metrics.push_back(m);
      metric_nodes.emplace_back(n[i], i);
    }
  }
  if (const YAML::Node n = doc["heatmap"]) {
    checkKeys(f, n, "heatmap", {"x", "y"});
    auto axisKey = [&](const char* k) {
      const std::string v = readString(f, n[k], std::string("heatmap.") + k);
      bool found = false;
      for (const auto& a : s.grid) found = found || a.key == v;
      if (!found) fail(f, n[k], std::string("heatmap.") + k, "a grid axis's key", "'" + v + "'");
      return v;
    };
    if (!n["x"] || !n["y"]) fail(f, n, "heatmap", "x and y", "not both");
    s.heatmap_x = axisKey("x");
    s.heatmap_y = axisKey("y");
  } else if (s.grid.size() >= 2) {
    s.heatmap_x = s.grid[s.grid.size() - 2].key;
    s.heatmap_y = s.grid.back().key;
  }

  // Every base scenario with the fixed sets and each axis at its first value: a typo in a
  // key, or a value of the wrong kind, stops the sweep here (the other values are the runs').
  std::vector<std::vector<std::string>> paths(s.scenarios.size());
  std::vector<std::vector<std::string>> expectations(s.scenarios.size());
  for (std::size_t i = 0; i < s.scenarios.size(); ++i) {
    scenarios::LoadOptions o;
    o.root = root;
    o.sets = s.sets;
    for (const auto& a : s.grid) o.sets.push_back(a.key + "=" + a.values.front());
    for (const auto& a : s.random) o.sets.push_back(a.key + "=" + formatNumber(a.a));
    try {
      const scenarios::Scenario sc = scenarios::loadScenario(s.scenarios[i], o);
      paths[i] = scenarios::summaryValuePaths(sc);
      for (const auto& e : sc.expectations) expectations[i].push_back(e.name);
    } catch (const InputError& e) {
      // A --set's own error names the axis (or the set) whose key or value it is.
      const std::string m = e.what();
      YAML::Node node = sc_nodes[i].first;
      std::string key = sc_nodes[i].second;
      auto blame = [&](const std::string& k, const YAML::Node& n, const std::string& at) {
        if (m.rfind("--set " + k + "=", 0) == 0) {
          node = n;
          key = at;
        }
      };
      if (doc["set"]) {
        for (const auto& kv : doc["set"])
          blame(kv.first.Scalar(), kv.first, "set." + kv.first.Scalar());
      }
      for (std::size_t g = 0; g < s.grid.size(); ++g) {
        blame(s.grid[g].key, doc["grid"][g]["key"], "grid[" + std::to_string(g) + "].key");
      }
      for (std::size_t r = 0; r < s.random.size(); ++r) {
        blame(s.random[r].key, doc["random"]["axes"][r]["key"],
              "random.axes[" + std::to_string(r) + "].key");
      }
      fail(f, node, key,
           "a key and value that " + s.scenario_names[i] +
               " accepts (loaded with the sweep's set, grid and random keys)",
           m);
    }
  }
  for (const auto& [node, i] : metric_nodes) {
    const Metric& m = s.metrics[i];
    const std::string p = "metrics[" + std::to_string(i) + "]";
    bool found = false;
    for (std::size_t k = 0; k < s.scenarios.size(); ++k) {
      const auto& list = m.summary.empty() ? expectations[k] : paths[k];
      found = found || std::find(list.begin(), list.end(),
                                 m.summary.empty() ? m.expectation : m.summary) != list.end();
    }
    if (!found) {
      if (m.summary.empty()) {
        fail(f, node["expectation"], p + ".expectation",
             "the name of an expectation of the scenario", "'" + m.expectation + "'");
      }
      fail(f, node["summary"], p + ".summary",
           "a number or boolean of the run's summary.json (e.g. metrics.ticks, "
           "teleop.contact_force_max_N)",
           "'" + m.summary + "'");
    }
  }
  return s;
}

std::vector<std::string> Run::args() const {
  std::vector<std::string> a{scenario};
  for (const auto& s : sets) {
    a.push_back("--set");
    a.push_back(s);
  }
  if (seed) {
    a.push_back("--seed");
    a.push_back(std::to_string(*seed));
  }
  return a;
}

Plan planSweep(const SweepSpec& spec) {
  Plan plan;
  plan.spec = spec;
  if (spec.scenarios.size() > 1) plan.cell_axes.push_back("scenario");
  for (const auto& a : spec.grid) plan.cell_axes.push_back(a.key);
  // The cells: scenario (slowest) x grid axes in order (the last fastest).
  std::vector<std::size_t> sizes;
  sizes.push_back(spec.scenarios.size());
  for (const auto& a : spec.grid) sizes.push_back(a.values.size());
  std::size_t cells = 1;
  for (std::size_t n : sizes) {
    if (cells > 10000000 / std::max<std::size_t>(n, 1)) {
      throw InputError(spec.file + ": grid: expected at most 10^7 cells, got more");
    }
    cells *= n;
  }
  plan.cells = cells;
  // The random draws, once: sample k has the same values in every cell and at every seed
  // (common random numbers: cells differ by their grid values only).
  Draws draws(spec.seed);
  std::vector<std::vector<std::string>> samples;
  for (int k = 0; k < spec.samples; ++k) {
    std::vector<std::string> row;
    for (const auto& a : spec.random) row.push_back(formatNumber(draws.draw(a)));
    samples.push_back(row);
  }
  const std::size_t n_samples = std::max<std::size_t>(1, samples.size());
  const std::size_t n_seeds = std::max<std::size_t>(1, spec.seeds.size());
  if (cells * n_samples > 10000000 / n_seeds) {
    throw InputError(spec.file + ": expected at most 10^7 runs, got more");
  }
  const std::size_t total = cells * n_samples * n_seeds;
  const int width =
      std::max(4, static_cast<int>(std::to_string(total == 0 ? 0 : total - 1).size()));
  for (std::size_t c = 0; c < cells; ++c) {
    std::vector<std::size_t> idx(sizes.size());
    std::size_t rest = c;
    for (std::size_t d = sizes.size(); d-- > 0;) {
      idx[d] = rest % sizes[d];
      rest /= sizes[d];
    }
    std::vector<std::string> values;
    if (spec.scenarios.size() > 1) values.push_back(spec.scenario_names[idx[0]]);
    for (std::size_t g = 0; g < spec.grid.size(); ++g)
      values.push_back(spec.grid[g].values[idx[g + 1]]);
    plan.cell_values.push_back(values);
    for (std::size_t k = 0; k < n_samples; ++k) {
      for (std::size_t si = 0; si < n_seeds; ++si) {
        Run r;
        r.index = plan.runs.size();
        std::string id = std::to_string(r.index);
        r.id = "r" +
               std::string(
                   static_cast<std::size_t>(width) - std::min<std::size_t>(width, id.size()), '0') +
               id;
        r.cell = c;
        r.sample = k;
        r.scenario = spec.scenarios[idx[0]];
        r.scenario_name = spec.scenario_names[idx[0]];
        for (std::size_t g = 0; g < spec.grid.size(); ++g) {
          r.params.emplace_back(spec.grid[g].key, spec.grid[g].values[idx[g + 1]]);
        }
        if (!samples.empty()) {
          for (std::size_t a = 0; a < spec.random.size(); ++a) {
            r.params.emplace_back(spec.random[a].key, samples[k][a]);
          }
        }
        if (!spec.seeds.empty()) r.seed = spec.seeds[si];
        r.sets = spec.sets;
        for (const auto& [key, value] : r.params) r.sets.push_back(key + "=" + value);
        plan.runs.push_back(std::move(r));
      }
    }
  }
  return plan;
}

json toJson(const Plan& plan) {
  json j;
  const SweepSpec& s = plan.spec;
  j["format"] = "remedi-sweep-plan-1";
  j["name"] = s.name;
  j["description"] = s.description;
  j["file"] = s.file;
  j["scenarios"] = s.scenarios;
  j["scenario_names"] = s.scenario_names;
  j["cell_axes"] = plan.cell_axes;
  j["cell_values"] = plan.cell_values;
  j["random_axes"] = json::array();
  for (const auto& a : s.random) j["random_axes"].push_back(a.key);
  j["grid_axes"] = json::array();
  for (const auto& a : s.grid) j["grid_axes"].push_back({{"key", a.key}, {"values", a.values}});
  j["metrics"] = json::array();
  for (const auto& m : s.metrics) {
    j["metrics"].push_back(
        {{"name", m.name}, {"summary", m.summary}, {"expectation", m.expectation}});
  }
  j["heatmap"] = {{"x", s.heatmap_x}, {"y", s.heatmap_y}};
  j["runs"] = json::array();
  for (const auto& r : plan.runs) {
    json jr{{"id", r.id},         {"index", r.index},       {"cell", r.cell},
            {"sample", r.sample}, {"scenario", r.scenario}, {"scenario_name", r.scenario_name},
            {"sets", r.sets},     {"seed", nullptr}};
    jr["params"] = json::array();
    for (const auto& [k, v] : r.params) jr["params"].push_back({k, v});
    if (r.seed) jr["seed"] = *r.seed;
    j["runs"].push_back(jr);
  }
  return j;
}

Plan planFromJson(const json& j, const std::string& origin) {
  try {
    if (j.at("format") != "remedi-sweep-plan-1") throw std::runtime_error("format");
    Plan p;
    SweepSpec& s = p.spec;
    s.name = j.at("name");
    s.description = j.at("description");
    s.file = j.at("file");
    s.scenarios = j.at("scenarios").get<std::vector<std::string>>();
    s.scenario_names = j.at("scenario_names").get<std::vector<std::string>>();
    p.cell_axes = j.at("cell_axes").get<std::vector<std::string>>();
    p.cell_values = j.at("cell_values").get<std::vector<std::vector<std::string>>>();
    p.cells = p.cell_values.size();
    for (const auto& a : j.at("grid_axes")) s.grid.push_back({a.at("key"), a.at("values")});
    for (const auto& k : j.at("random_axes")) s.random.push_back({k.get<std::string>()});
    for (const auto& m : j.at("metrics"))
      s.metrics.push_back({m.at("name"), m.at("summary"), m.at("expectation")});
    s.heatmap_x = j.at("heatmap").at("x");
    s.heatmap_y = j.at("heatmap").at("y");
    for (const auto& jr : j.at("runs")) {
      Run r;
      r.id = jr.at("id");
      r.index = jr.at("index");
      r.cell = jr.at("cell");
      r.sample = jr.at("sample");
      r.scenario = jr.at("scenario");
      r.scenario_name = jr.at("scenario_name");
      r.sets = jr.at("sets").get<std::vector<std::string>>();
      for (const auto& kv : jr.at("params")) r.params.emplace_back(kv.at(0), kv.at(1));
      if (!jr.at("seed").is_null()) r.seed = jr.at("seed").get<std::uint64_t>();
      p.runs.push_back(std::move(r));
    }
    return p;
  } catch (const std::exception& e) {
    throw InputError(origin + ": expected a sweep plan written by `remedi sweep`, got " +
                     std::string(e.what()));
  }
}

}  // namespace remedi::sweep
