// remedi report DIR: (re)builds DIR/report.html, the run report (docs/report.md), from a
// finished run's log.csv, summary.json and scenario.yaml, and its MP4 if there is one.
// Exit 0 when the report is written, 2 when DIR is not a readable run (or another run holds
// it), 3 when the report cannot be written (a JavaScript library or the scene missing, a
// write error). `remedi run` writes the same report when its run is over.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>

#include "remedi/report/report.hpp"
#include "remedi/scenarios/output_files.hpp"
#include "remedi/scenarios/yaml_util.hpp"
#include "report_command.hpp"

namespace remedi::app {
namespace {

bool g_no_report = false;  // `remedi run --no-report`: one run per process

std::string defaultJsDir() {
  const char* env = std::getenv("REMEDI_JS_DIR");
  return env && *env ? env : "/usr/share/javascript";
}

std::string sizeText(std::uintmax_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f MB", static_cast<double>(bytes) / 1e6);
  return buf;
}

report::ReportInfo build(const GlobalOptions& global, const std::string& dir,
                         const std::string& js_dir) {
  report::ReportOptions o;
  o.dir = dir;
  o.scene_path = global.scene();
  o.js_dir = js_dir;
  o.generator = std::string("remedi ") + REMEDI_VERSION;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) {
    throw report::ReportInputError(dir + ": expected a run's output folder, got no folder");
  }
  // Another run writing DIR would change the log under the report (and remove it).
  scenarios::FolderLock lock(dir);
  return report::writeReport(o);
}

void announce(const report::ReportInfo& info) {
  char at[64];
  std::snprintf(at, sizeof at, "%.3f s", info.open_at_s);
  std::cout << "report: " << info.path << " (" << sizeText(info.bytes) << ", " << info.rows
            << " rows, " << info.frames << " replay frames"
            << (info.passed ? "" : std::string(", opens at the first failure, ") + at) << ")\n";
}

}  // namespace

void addReportCommand(CLI::App& app, const GlobalOptions& global, Runner& selected) {
  struct Options {
    std::string dir;
    std::string js_dir = defaultJsDir();
    bool quiet = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd =
      app.add_subcommand("report",
                         "(re)build DIR/report.html from a finished run's log.csv, summary.json, "
                         "scenario.yaml (and its MP4)");
  cmd->add_option("dir", opt->dir, "the run's output folder (remedi run --out DIR)")->required();
  cmd->add_option("--js-dir", opt->js_dir,
                  "where the Debian packages libjs-dygraphs and libjs-three are installed "
                  "(default: $REMEDI_JS_DIR or /usr/share/javascript)")
      ->capture_default_str();
  cmd->add_flag("--quiet", opt->quiet, "print nothing on success");
  cmd->callback([&global, &selected, opt] {
    selected = [&global, opt]() -> int {
      report::ReportInfo info;
      try {
        info = build(global, opt->dir, opt->js_dir);
      } catch (const report::ReportInputError& e) {
        throw scenarios::InputError(e.what());
      } catch (const report::ReportOutputError& e) {
        throw scenarios::OutputError(e.what());
      }
      if (!opt->quiet) announce(info);
      return kExitOk;
    };
  });
}

void addNoReportFlag(CLI::App& run) {
  run.add_flag("--no-report", g_no_report,
               "do not write DIR/report.html (the run report, docs/report.md)");
}

bool writeRunReport(const GlobalOptions& global, const std::string& dir, bool quiet) {
  const std::string path = (std::filesystem::path(dir) / "report.html").string();
  try {
    if (g_no_report) {
      std::error_code ec;
      std::filesystem::remove(path, ec);  // an older run's report is not this run's
      return true;
    }
    const report::ReportInfo info = build(global, dir, defaultJsDir());
    if (!quiet) announce(info);
    return true;
  } catch (const std::exception& e) {
    std::cerr << "remedi: output lost: " << path
              << ": the run report could not be written: " << e.what()
              << " (log.csv and summary.json are complete; `remedi report " << dir
              << "` builds it again)\n";
    return false;
  }
}

}  // namespace remedi::app
