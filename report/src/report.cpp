#include "remedi/report/report.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <tuple>

#include "focus.hpp"
#include "page.hpp"
#include "plots.hpp"
#include "remedi/report/downsample.hpp"
#include "remedi/report/replay.hpp"
#include "remedi/report/run_log.hpp"
#include "report_assets.hpp"

namespace remedi::report {
namespace {

namespace fs = std::filesystem;
using detail::kNan;
using nlohmann::json;

// A lane of the state band: the runs of a text or 0/1 column, exact (not down-sampled).
struct Lane {
  std::string name, label;
  int col = -1;
  bool text = false;
  std::vector<std::string> names;  // text lanes: distinct values, in order of appearance
  json runs = json::array();       // [t_ms, index | value], one per change
  bool any_finite = false;
  bool started = false;
  std::string last_text;
  double last_value = kNan;
  void feed(const RunLogReader& log) {
    if (text) {
      const std::string_view v = log.text(col);
      if (started && v == last_text) return;
      last_text = std::string(v);
      std::size_t idx = 0;
      while (idx < names.size() && names[idx] != last_text) ++idx;
      if (idx == names.size()) names.push_back(last_text);
      runs.push_back({log.tMs(), idx});
      any_finite = true;
    } else {
      const double v = log.value(col);
      const bool same = started && ((std::isnan(v) && std::isnan(last_value)) || v == last_value);
      if (same) return;
      last_value = v;
      if (std::isfinite(v)) any_finite = true;
      runs.push_back({log.tMs(), std::isfinite(v) ? json(v) : json(nullptr)});
    }
    started = true;
  }
};

double yamlNumber(const YAML::Node& n, double fallback) {
  try {
    return n && n.IsScalar() ? n.as<double>() : fallback;
  } catch (const YAML::Exception&) {
    return fallback;
  }
}

YAML::Node child(const YAML::Node& n, const char* key) {
  return n && n.IsMap() ? n[key] : YAML::Node();
}

// A per-joint parameter: one number or a list of 7.
std::array<double, 7> perJoint(const YAML::Node& n, double fallback) {
  std::array<double, 7> v;
  v.fill(fallback);
  if (n && n.IsSequence() && n.size() == 7) {
    for (std::size_t i = 0; i < 7; ++i) v[i] = yamlNumber(n[i], fallback);
  } else {
    v.fill(yamlNumber(n, fallback));
  }
  return v;
}

// The run's three files; ReportInputError when one is missing or unreadable.
struct RunFiles {
  json summary;
  YAML::Node scenario;
  std::string log_path;
};
RunFiles readRun(const fs::path& dir) {
  RunFiles run;
  run.log_path = (dir / "log.csv").string();
  const std::string summary_path = (dir / "summary.json").string();
  const std::string scenario_path = (dir / "scenario.yaml").string();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw ReportInputError(dir.string() + ": expected a run's output folder, got no folder");
  }
  for (const std::string& p : {run.log_path, summary_path, scenario_path}) {
    if (!fs::is_regular_file(p, ec)) {
      throw ReportInputError(p +
                             ": expected a file of a run (remedi run writes log.csv, "
                             "summary.json and scenario.yaml), got no such file");
    }
  }
  try {
    run.summary = json::parse(detail::readFile(summary_path));
  } catch (const json::exception& e) {
    throw ReportInputError(summary_path + ": expected a run's summary (JSON), got " +
                           std::string(e.what()));
  }
  try {
    run.scenario = YAML::LoadFile(scenario_path);
  } catch (const YAML::Exception& e) {
    throw ReportInputError(scenario_path + ": expected the run's resolved scenario, got " +
                           std::string(e.what()));
  }
  if (!run.scenario.IsMap() || !run.summary.is_object()) {
    throw ReportInputError(scenario_path + ": expected the run's resolved scenario, got " +
                           (run.scenario.IsMap() ? "a summary that is no object" : "no mapping"));
  }
  return run;
}

// The plots' limits, from the resolved scenario (the scene's torque limits come later).
detail::PlotSetup plotSetup(const YAML::Node& sc) {
  detail::PlotSetup setup;
  setup.pc_side = sc["pc_side"] ? sc["pc_side"].as<std::string>() : "arm_manager";
  setup.has_master = sc["master"] && sc["master"].IsMap();
  const YAML::Node ctrl = sc["controller"];
  const YAML::Node monitoring = child(ctrl, "monitoring");
  setup.force_limit = yamlNumber(child(monitoring, "contact_force_limit"), 40.0);
  setup.force_cap = yamlNumber(child(child(ctrl, "force_cap"), "force_cap"), kNan);
  setup.tip_error_limit = yamlNumber(child(monitoring, "task_space_error_limit"), kNan);
  setup.fe_limit_deg = perJoint(child(sc["firmware"], "following_error_limit_deg"), kNan);
  if (setup.has_master) {
    setup.motion_scale = yamlNumber(sc["master"]["motion_scale"], 1.0);
    setup.feedback_max = yamlNumber(child(sc["master"]["feedback"], "max_force_N"), kNan);
  }
  return setup;
}

// The replay's options: the scene, and the power-up angles of an unhomed start.
ReplayOptions replayOptions(const ReportOptions& options, const YAML::Node& sc,
                            std::int64_t t_end_ms) {
  ReplayOptions ro;
  ro.scene_path = options.scene_path;
  ro.fps = options.replay_fps;
  ro.t_end_ms = t_end_ms;
  const YAML::Node initial = sc["initial"];
  const YAML::Node q = child(initial, "q_rad");
  if (child(initial, "condition") && initial["condition"].as<std::string>() == "power_off" && q &&
      q.IsSequence() && q.size() == 7) {
    ro.unhomed = true;
    for (std::size_t i = 0; i < 7; ++i) ro.q_start[i] = yamlNumber(q[i], 0.0);
  }
  return ro;
}

// The doctor's set-up for the channel table: master.* scalars of the resolved scenario.
json teleopConfig(const YAML::Node& m, double motion_scale) {
  json cfg = json::object();
  cfg["orientation_method"] =
      m["orientation_method"] ? m["orientation_method"].as<std::string>() : "";
  cfg["motion_scale"] = motion_scale;
  for (const char* section : {"channel", "feedback"}) {
    if (!m[section] || !m[section].IsMap()) continue;
    for (const auto& kv : m[section]) {
      if (kv.second.IsScalar()) {
        cfg[std::string(section) + "." + kv.first.as<std::string>()] = kv.second.as<std::string>();
      }
    }
  }
  return cfg;
}

}  // namespace

const std::vector<WebLibrary>& webLibraries() {
  static const std::vector<WebLibrary> libs = {
      {"dygraphs/dygraph.min.js", "libjs-dygraphs"},
      {"dygraphs/dygraph.min.css", "libjs-dygraphs"},
      {"three/three.min.js", "libjs-three"},
  };
  return libs;
}

ReportInfo writeReport(const ReportOptions& options) {
  const fs::path dir = options.dir;
  const RunFiles run = readRun(dir);
  const json& summary = run.summary;
  const YAML::Node& sc = run.scenario;
  // The libraries first: a missing package fails at once, before the log is read.
  std::map<std::string, std::string> libs;
  for (const WebLibrary& lib : webLibraries()) {
    libs[lib.path] = detail::webLibrary(options.js_dir, lib);
  }
  const double duration = yamlNumber(sc["duration"], summary.value("sim_time_s", 0.0));
  const std::int64_t t_end_ms = std::max<std::int64_t>(1, std::llround(duration * 1000.0));

  std::unique_ptr<RunLogReader> log_ptr;
  try {
    log_ptr = std::make_unique<RunLogReader>(run.log_path);
  } catch (const std::runtime_error& e) {
    throw ReportInputError(e.what());
  }
  RunLogReader& log = *log_ptr;
  std::unique_ptr<Replay> replay;
  try {
    replay = std::make_unique<Replay>(replayOptions(options, sc, t_end_ms));
  } catch (const std::runtime_error& e) {
    throw ReportOutputError(std::string("3D replay: ") + e.what());
  }
  detail::PlotSetup setup = plotSetup(sc);
  setup.effort = replay->effortLimits();
  detail::CouplingLatch latch(log);
  const std::vector<detail::PlotDef> plots = detail::definePlots(log, setup, latch);

  std::vector<Lane> lanes;
  for (const auto& [name, label, text] :
       std::vector<std::tuple<const char*, const char*, bool>>{{"state", "state", true},
                                                               {"pedal", "pedal", false},
                                                               {"coupled", "coupled", false},
                                                               {"fault", "fault", true},
                                                               {"drives", "drives", false},
                                                               {"brakes", "brakes", false},
                                                               {"estop", "e-stop", false},
                                                               {"arm_secured", "secured", false}}) {
    Lane l;
    l.name = name;
    l.label = label;
    l.col = log.column(name);
    l.text = text;
    if (l.col >= 0) lanes.push_back(l);
  }

  // Expectations: summary.json's verdicts, scenario.yaml's windows, in the same order.
  const json results = summary.contains("expectations") && summary["expectations"].is_array()
                           ? summary["expectations"]
                           : json::array();
  const YAML::Node specs = sc["expect"];
  std::vector<detail::FocusFinder> finders;
  for (std::size_t i = 0; i < results.size(); ++i) {
    const YAML::Node spec =
        specs && specs.IsSequence() && i < specs.size() ? specs[i] : YAML::Node();
    finders.emplace_back(spec, log, results[i].value("passed", false), duration);
  }

  // ---- one pass over the log ----
  const int B = std::max(1, options.buckets);
  std::vector<std::vector<M4Downsampler>> ds(plots.size());
  for (std::size_t p = 0; p < plots.size(); ++p) {
    const int buckets = plots[p].group.empty() ? B : std::max(1, B / 2);
    for (std::size_t s = 0; s < plots[p].series.size(); ++s) {
      ds[p].emplace_back(0, t_end_ms, buckets);
    }
  }
  std::array<int, 7> qcol{};
  for (std::size_t i = 0; i < 7; ++i) qcol[i] = log.column("q" + std::to_string(i + 1));
  const int c_fc = log.column("fc_x");
  std::int64_t rows = 0, last_t = 0;
  try {
    while (log.next()) {
      ++rows;
      last_t = log.tMs();
      latch.update(log);
      for (std::size_t p = 0; p < plots.size(); ++p) {
        for (std::size_t s = 0; s < plots[p].series.size(); ++s) {
          ds[p][s].add(log.tMs(), plots[p].series[s].f());
        }
      }
      for (Lane& l : lanes) l.feed(log);
      for (auto& f : finders) f.feed(log);
      std::array<double, 7> q;
      for (std::size_t i = 0; i < 7; ++i) q[i] = log.value(qcol[i]);
      std::array<double, 3> fc{kNan, kNan, kNan};
      if (c_fc >= 0) fc = {log.value(c_fc), log.value(c_fc + 1), log.value(c_fc + 2)};
      replay->addRow(log.tMs(), q, fc);
    }
  } catch (const std::runtime_error& e) {
    throw ReportInputError(e.what());
  }
  if (rows == 0) {
    throw ReportInputError(run.log_path + ": expected rows after the header, got none");
  }

  // ---- the data of the page ----
  ReportInfo info;
  info.rows = rows;
  std::vector<std::string> panels = {"verdict", "state"};
  auto addPanel = [&panels](const std::string& p) {
    if (std::find(panels.begin(), panels.end(), p) == panels.end()) panels.push_back(p);
  };
  json jplots = json::array();
  for (std::size_t p = 0; p < plots.size(); ++p) {
    json series = json::array();
    std::size_t points = 0;
    for (std::size_t s = 0; s < plots[p].series.size(); ++s) {
      std::size_t finite = 0;
      json j = detail::seriesJson(plots[p].series[s], ds[p][s].points(), finite);
      if (finite == 0) continue;  // a signal this run does not have (x_d outside teleop ...)
      points += finite;
      series.push_back(std::move(j));
    }
    if (series.empty()) continue;
    json lines = json::array();
    for (const detail::LineDef& l : plots[p].lines) {
      lines.push_back({{"y", l.y}, {"label", l.label}, {"color", l.color}});
    }
    jplots.push_back({{"id", plots[p].id},
                      {"panel", plots[p].panel},
                      {"title", plots[p].title},
                      {"unit", plots[p].unit},
                      {"group", plots[p].group},
                      {"series", series},
                      {"lines", lines},
                      {"fit_lines", plots[p].fit_lines},
                      {"buckets", plots[p].group.empty() ? B : std::max(1, B / 2)},
                      {"points", points}});
    info.points += points;
    addPanel(plots[p].panel);
  }
  json jlanes = json::array();
  for (const Lane& l : lanes) {
    if (!l.any_finite) continue;  // pedal and coupling without a doctor
    json j = {{"name", l.name}, {"label", l.label}, {"text", l.text}, {"runs", l.runs}};
    if (l.text) j["names"] = l.names;
    jlanes.push_back(j);
  }
  // A failed run opens at its earliest failure (or where it diverged).
  const bool passed = summary.value("passed", false);
  json jexp = json::array();
  double open_at = kNan;
  for (std::size_t i = 0; i < results.size(); ++i) {
    json e = results[i];
    const double focus = finders[i].focus();
    e["index"] = i;
    e["window"] = finders[i].windowText();
    e["focus"] = std::isfinite(focus) ? json(std::round(focus * 1e6) / 1e6) : json(nullptr);
    e["from"] = finders[i].from();
    e["to"] = finders[i].to();
    if (!e.value("passed", false) && std::isfinite(focus) && !(focus >= open_at)) open_at = focus;
    jexp.push_back(e);
  }
  if (!passed && std::isnan(open_at) && summary.contains("divergence") &&
      summary["divergence"].is_object()) {
    open_at = summary["divergence"].value("t_s", 0.0);
  }
  if (std::isnan(open_at)) open_at = 0.0;
  const std::string video = detail::findVideo(dir, summary);
  if (setup.has_master) addPanel("teleop");
  if (!video.empty()) addPanel("video");
  addPanel("replay");
  info.passed = passed;
  info.open_at_s = open_at;
  info.panels = panels;
  info.frames = replay->frames();

  json meta = {{"name", sc["name"] ? sc["name"].as<std::string>() : dir.filename().string()},
               {"description", sc["description"] ? sc["description"].as<std::string>() : ""},
               {"duration", duration},
               {"t_end_ms", last_t},
               {"rows", rows},
               {"pc_side", setup.pc_side},
               {"has_master", setup.has_master},
               {"generator", options.generator},
               {"buckets", B},
               {"open_at", open_at},
               {"panels", panels}};
  json data = {{"meta", meta},
               {"summary", summary},
               {"expectations", jexp},
               {"lanes", jlanes},
               {"plots", jplots},
               {"teleop_config",
                setup.has_master ? teleopConfig(sc["master"], setup.motion_scale) : json(nullptr)},
               {"video", video.empty() ? json(nullptr) : json({{"src", video}})},
               {"scene", replay->toJson()}};

  // ---- the page ----
  const std::string title = meta["name"].get<std::string>() + (passed ? ": passed" : ": FAILED");
  const std::map<std::string, std::string> parts = {
      {"TITLE", detail::htmlEscape("remedi report: " + title)},
      {"DYGRAPH_CSS", libs.at("dygraphs/dygraph.min.css")},
      {"REPORT_CSS", assets::kReportCss},
      {"DATA", detail::scriptSafeJson(data)},
      {"DYGRAPH_JS", libs.at("dygraphs/dygraph.min.js")},
      {"THREE_JS", libs.at("three/three.min.js")},
      {"REPORT_JS", assets::kReportJs},
  };
  const std::string page = detail::fillTemplate(assets::kReportHtml, parts);
  info.path = (dir / "report.html").string();
  detail::writeAtomically(info.path, page);
  info.bytes = page.size();
  return info;
}

}  // namespace remedi::report
