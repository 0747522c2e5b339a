// The sweep report: DIR/sweep.html, one self-contained page (docs/sweeps.md) from the data
// `remedi sweep collect` gathers (sweep.json's contents and the per-run table). It reuses
// the run report's parts: the same page mechanics (template, inlined Debian libraries,
// atomic write), the same style sheet, and dygraphs for the metric distributions.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "remedi/report/report.hpp"

namespace remedi::report {

struct SweepReportOptions {
  std::string path;  ///< DIR/sweep.html
  std::string js_dir = "/usr/share/javascript";
  std::string generator = "remedi";
  nlohmann::json sweep;  ///< sweep.json's contents
  nlohmann::json
      runs;  ///< per run: id, scenario, params, seed, outcome, passed, metrics, report, message
};

/// Writes the page (through a temporary file and a rename); returns its size in bytes.
/// Throws ReportOutputError (a library missing: the message names the Debian package).
std::uintmax_t writeSweepReport(const SweepReportOptions& options);

}  // namespace remedi::report
