// What the report plots: each plot a few series, each series a function of the log's
// current row, evaluated once per row while the log is streamed and down-sampled (M4).
#pragma once

#include <array>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "remedi/report/downsample.hpp"
#include "remedi/report/run_log.hpp"

namespace remedi::report::detail {

inline constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// What the page plots: each plot a few series, each series a function of the current row.

struct SeriesDef {
  std::string label, color;
  bool dashed = false;
  std::function<double()> f;
  double width = 0.0;  // line width [px], 0: the page's default
};
struct LineDef {
  double y = 0.0;
  std::string label, color;
};
struct PlotDef {
  std::string id, panel, title, unit;
  std::vector<SeriesDef> series;
  std::vector<LineDef> lines;
  std::string group;       // small multiples laid out side by side ("joints")
  bool fit_lines = false;  // the y range includes the limit lines (force, torque)
};

// The dummy and the probe where they were when the slave last coupled (the coupled
// column's rising edge): the teleoperation plots show both relative to it.
class CouplingLatch {
 public:
  explicit CouplingLatch(const RunLogReader& log)
      : coupled_col_(log.column("coupled")),
        xm_col_(log.column("xm_x")),
        tip_col_(log.column("tip_x")) {}
  void update(const RunLogReader& log);
  double xm[3] = {kNan, kNan, kNan}, tip[3] = {kNan, kNan, kNan};

 private:
  int coupled_col_, xm_col_, tip_col_;
  bool coupled_ = false;
};

// What the plots need beyond the log: limits of the resolved scenario and the scene.
struct PlotSetup {
  std::string pc_side = "arm_manager";
  bool has_master = false;
  double force_limit = 40.0;             ///< monitoring's contact force limit [N]
  double force_cap = kNan;               ///< the 40 N cap's own bound [N]
  double tip_error_limit = kNan;         ///< monitoring's task-space error limit [m]
  std::array<double, 7> fe_limit_deg{};  ///< the firmware's following error limits [deg]
  std::array<double, 7> effort{};        ///< joint torque limits [N m]
  double motion_scale = 1.0;             ///< master.motion_scale
  double feedback_max = kNan;            ///< master.feedback.max_force [N]
};

/// The plots of a run, in page order; their series read `log`'s current row (and `latch`).
std::vector<PlotDef> definePlots(const RunLogReader& log, const PlotSetup& setup,
                                 const CouplingLatch& latch);

/// A plot series' kept samples as the page reads them: times delta-coded [ms], values with
/// five significant digits, null for a gap; `finite` counts the values.
nlohmann::json seriesJson(const SeriesDef& s, const std::vector<Sample>& points,
                          std::size_t& finite);

/// "%g": 40, 22.5.
std::string numberText(double v);

}  // namespace remedi::report::detail
