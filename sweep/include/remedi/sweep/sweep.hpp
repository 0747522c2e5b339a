// A sweep (docs/sweeps.md): many runs of one or more scenarios over parameters. The sweep
// file names the base scenario(s), grid axes (a `--set` key over a list or a range), random
// axes (uniform, normal, log-uniform, drawn from the sweep's seed), the runs' seeds and the
// metrics to collect. planSweep() turns it into the list of runs, each with a stable id and
// the exact `remedi run` arguments that reproduce it.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <string>
#include <vector>

namespace remedi::sweep {

/// One grid axis: a `--set` key and its values, as YAML text ("50", "[1, 2]").
struct GridAxis {
  std::string key;
  std::vector<std::string> values;
};

enum class Distribution { kUniform, kNormal, kLogUniform };

/// One random axis: a `--set` key drawn per sample. uniform [a, b), normal (mean a, sd b),
/// log-uniform: exp of uniform [ln a, ln b).
struct RandomAxis {
  std::string key;
  Distribution distribution = Distribution::kUniform;
  double a = 0.0, b = 1.0;
};

/// A value to collect from each run: a summary.json path ("metrics.ticks",
/// "teleop.force_p2p_halves_N[1]") or an expectation's value by its name.
struct Metric {
  std::string name;
  std::string summary;      ///< summary.json path, or empty
  std::string expectation;  ///< an expectation's name, or empty
};

struct SweepSpec {
  std::string file;  ///< the sweep file as given
  std::string name;
  std::string description;
  std::vector<std::string> scenarios;       ///< absolute paths of the base scenario(s)
  std::vector<std::string> scenario_names;  ///< their file stems (the `scenario` axis)
  std::uint64_t seed = 1;                   ///< seeds the random axes
  std::vector<std::uint64_t> seeds;         ///< the runs' --seed; empty: the scenario's own
  std::vector<std::string> sets;            ///< fixed "key=value" for every run
  std::vector<GridAxis> grid;
  int samples = 0;  ///< random draws (0 without random axes)
  std::vector<RandomAxis> random;
  std::vector<Metric> metrics;
  std::string heatmap_x, heatmap_y;  ///< the heat map's axes (default: the last two grid axes)
};

/// Reads and checks a sweep file; throws scenarios::InputError "FILE:LINE: KEY: expected X,
/// got Y" (exit 2). Relative scenario paths are relative to the sweep file.
/// `root` is the project folder (models/): every base scenario is loaded with the fixed sets
/// and each axis's first value, so that a bad key fails here, not in every run.
SweepSpec loadSweep(const std::string& path, const std::string& root);

/// One run of the sweep.
struct Run {
  std::size_t index = 0;
  std::string id;        ///< "r0000" ...: index-based, stable for a given sweep file
  std::size_t cell = 0;  ///< the grid cell (scenario x grid axes), row-major
  std::size_t sample = 0;
  std::string scenario;       ///< the base scenario's path
  std::string scenario_name;  ///< its stem
  /// The swept parameters in axis order (grid, then random): key and YAML value.
  std::vector<std::pair<std::string, std::string>> params;
  std::optional<std::uint64_t> seed;
  /// `remedi run` arguments after "run": scenario, --set ..., --seed.
  std::vector<std::string> args() const;
  std::vector<std::string> sets;  ///< fixed sets, then the params as "key=value"
};

struct Plan {
  SweepSpec spec;
  std::vector<Run> runs;
  std::size_t cells = 0;
  /// The axes of a cell: "scenario" (when there are several) then the grid keys.
  std::vector<std::string> cell_axes;
  std::vector<std::vector<std::string>> cell_values;  ///< per cell, per cell axis
};

Plan planSweep(const SweepSpec& spec);

/// The plan as JSON (DIR/sweep.plan.json) and back; fromJson throws InputError naming
/// `origin` when the file is not a plan.
nlohmann::json toJson(const Plan& plan);
Plan planFromJson(const nlohmann::json& j, const std::string& origin);

/// The shortest decimal that reads back as v ("50", "0.1", "1e-05").
std::string formatNumber(double v);

/// The random draws: a 64-bit Mersenne twister (std::mt19937_64, whose sequence the C++
/// standard fixes) seeded with `seed`; u in [0, 1) from its top 53 bits; normals by
/// Box-Muller. The same seed gives the same values on every platform.
class Draws {
 public:
  explicit Draws(std::uint64_t seed);
  double uniform01();
  double draw(const RandomAxis& axis);

 private:
  std::mt19937_64 engine_;
};

}  // namespace remedi::sweep
