// A sweep's aggregation (docs/sweeps.md): DIR/sweep.csv (one row per run: its parameters,
// outcome, passed and every metric) and DIR/sweep.json (per grid cell: runs, pass rate with
// its Wilson 95 % interval, each metric's min/median/p95/max), from each run's status.json
// and summary.json. Works on a partial sweep: a run without status is `not_run`.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "remedi/sweep/sweep.hpp"

namespace remedi::sweep {

/// A value of summary.json by path ("metrics.ticks", "metrics.tau_max_abs_Nm[2]"): a number,
/// or a boolean as 0/1; nullopt when missing, null or not a number.
std::optional<double> summaryValue(const nlohmann::json& summary, const std::string& path);

struct Collected {
  std::size_t runs = 0, finished = 0, passed = 0, not_run = 0;
  nlohmann::json sweep;  ///< sweep.json's contents
  nlohmann::json
      runs_table;  ///< per run: id, cell, params, seed, outcome, passed, metrics, message
};

/// Reads every run and writes DIR/sweep.csv and DIR/sweep.json (through temporary files).
Collected collect(const std::string& dir, const Plan& plan);

/// CSV field quoting (RFC 4180): quoted when it holds a comma, a quote or a line break.
std::string csvField(const std::string& s);

}  // namespace remedi::sweep
