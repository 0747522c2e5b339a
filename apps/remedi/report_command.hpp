// `remedi report DIR` and the report that `remedi run` writes at the end of a run
// (cmd_report.cpp; the page itself is report/, docs/report.md).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "commands.hpp"

namespace remedi::app {

/// `remedi report DIR`: (re)builds DIR/report.html from a finished run's outputs.
void addReportCommand(CLI::App& app, const GlobalOptions& global, Runner& selected);
/// Adds `--no-report` to `remedi run`.
void addNoReportFlag(CLI::App& run);
/// The end of `remedi run`, once its outputs are closed: writes DIR/report.html (or with
/// --no-report removes an older one, so that none is left beside the new log). Never
/// throws and never touches log.csv or summary.json; false (after a message on stderr)
/// when the report could not be written, which makes the run's exit status 3.
bool writeRunReport(const GlobalOptions& global, const std::string& dir, bool quiet);

}  // namespace remedi::app
