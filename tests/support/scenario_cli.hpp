// What the CLI scenario tests share: a temporary folder per test binary, the path of a
// scenario of scenarios/, running one through `remedi run`, the tip's rotation from log.csv.
#pragma once

#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include "support/log_csv.hpp"
#include "support/run_command.hpp"

namespace remedi::test {

/// <tmp>/<prefix>_<pid>, created once.
inline std::filesystem::path tmpDirOf(const std::string& prefix) {
  const auto dir =
      std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}

inline std::string scenarioPath(const std::string& name) {
  return std::string(REMEDI_TEST_ROOT) + "/scenarios/" + name;
}

/// `remedi run FILE --out DIR/OUT_NAME --quiet EXTRA`, REQUIRE exit 0, the log.
inline Log runScenarioOk(const std::filesystem::path& dir, const std::string& file,
                         const std::string& out_name, const std::string& extra = "") {
  const auto out = dir / out_name;
  const auto r = runRemedi("run " + file + " --out " + out.string() + " --quiet " + extra);
  INFO(out_name << ": " << r.err);
  REQUIRE(r.status == 0);
  return readLog(out / "log.csv");
}

/// R_S0_P at a row, from the log's tip quaternion.
inline Eigen::Matrix3d tipRotation(const Log& log, std::size_t r) {
  return Eigen::Quaterniond(log(r, "tip_qw"), log(r, "tip_qx"), log(r, "tip_qy"), log(r, "tip_qz"))
      .normalized()
      .toRotationMatrix();
}

/// A column triple at a row: column3(log, r, "tip") is (tip_x, tip_y, tip_z).
inline Eigen::Vector3d column3(const Log& log, std::size_t r, const std::string& group) {
  return {log(r, group + "_x"), log(r, group + "_y"), log(r, group + "_z")};
}

/// The probe's rotation from row a to row b, in S0: its angle [rad], and the angle [rad]
/// between its axis and the probe's own axis `k` at a (0 = X, the axis of symmetry; 1 = Y).
struct Turn {
  double angle = 0.0, axis_to_probe = 0.0;
};
inline Turn turnBetween(const Log& log, std::size_t a, std::size_t b, int k = 0) {
  const Eigen::Matrix3d R0 = tipRotation(log, a);
  const Eigen::AngleAxisd aa(tipRotation(log, b) * R0.transpose());
  return {aa.angle(), std::acos(std::min(1.0, std::abs(aa.axis().dot(R0.col(k)))))};
}

/// Rows at which the dummy renders a force (fm != 0) although the slave has not been coupled
/// (coupled = 0) for longer than `lag` [s], the channel's backward latency + jitter + 2
/// ticks (issue 12): at most that long may the device still render what was sent before.
/// Returns the number of such rows; `first` is set to the first one's time [s] (or -1).
inline std::size_t forceWhileUncoupled(const Log& log, double lag, double& first) {
  std::size_t bad = 0;
  first = -1.0;
  double since = -1.0;  // start of the current uncoupled run [s]
  for (std::size_t r = 0; r < log.rows(); ++r) {
    const double t = log(r, "t");
    if (log(r, "coupled") != 0.0) {
      since = -1.0;
      continue;
    }
    if (since < 0.0) since = t;
    const bool rendering = log(r, "fm_x") != 0.0 || log(r, "fm_y") != 0.0 || log(r, "fm_z") != 0.0;
    if (t - since > lag + 1e-9 && rendering) {
      if (bad++ == 0) first = t;
    }
  }
  return bad;
}

}  // namespace remedi::test
