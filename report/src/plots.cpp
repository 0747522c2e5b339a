#include "plots.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace remedi::report::detail {
namespace {

using nlohmann::json;
constexpr double kDeg = 180.0 / M_PI;

// Five significant digits: what a plot can show, at a third of the bytes of %.17g.
double round5(double v) {
  if (!std::isfinite(v)) return kNan;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.5g", v);
  return std::strtod(buf, nullptr);
}

}  // namespace

std::string numberText(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

void CouplingLatch::update(const RunLogReader& log) {
  const bool coupled = coupled_col_ >= 0 && log.value(coupled_col_) > 0.5;
  if (coupled && !coupled_ && xm_col_ >= 0 && tip_col_ >= 0) {
    for (int k = 0; k < 3; ++k) {
      xm[k] = log.value(xm_col_ + k);
      tip[k] = log.value(tip_col_ + k);
    }
  }
  coupled_ = coupled;
}

json seriesJson(const SeriesDef& s, const std::vector<Sample>& points, std::size_t& finite) {
  json t = json::array(), y = json::array();
  std::int64_t prev = 0;
  finite = 0;
  for (const Sample& p : points) {
    t.push_back(p.t_ms - prev);  // delta-coded [ms]
    prev = p.t_ms;
    if (std::isfinite(p.y)) {
      y.push_back(round5(p.y));
      ++finite;
    } else {
      y.push_back(nullptr);
    }
  }
  json j = {{"label", s.label}, {"color", s.color}, {"t", t}, {"y", y}};
  if (s.dashed) j["dashed"] = true;
  if (s.width > 0.0) j["width"] = s.width;
  return j;
}

std::vector<PlotDef> definePlots(const RunLogReader& log, const PlotSetup& setup,
                                 const CouplingLatch& latch) {
  auto col = [&log](const std::string& n) { return log.column(n); };
  auto value = [&log](int c) {
    return std::function<double()>([&log, c] { return log.value(c); });
  };
  auto scaled = [&log](int c, double k) {
    return std::function<double()>([&log, c, k] { return k * log.value(c); });
  };
  auto norm3 = [&log](int c) {
    return std::function<double()>([&log, c] {
      const double x = log.value(c), y = log.value(c + 1), z = log.value(c + 2);
      return std::sqrt(x * x + y * y + z * z);
    });
  };
  // Angle [deg] between two logged quaternions (w first) starting at columns a and b.
  auto angle = [&log](int a, int b) {
    return std::function<double()>([&log, a, b] {
      double dot = 0.0, na = 0.0, nb = 0.0;
      for (int k = 0; k < 4; ++k) {
        dot += log.value(a + k) * log.value(b + k);
        na += log.value(a + k) * log.value(a + k);
        nb += log.value(b + k) * log.value(b + k);
      }
      const double c = std::abs(dot) / std::sqrt(na * nb);
      return 2.0 * std::acos(std::min(1.0, c)) * kDeg;
    });
  };

  std::vector<PlotDef> plots;
  const char* axis_colors[3] = {"#d62728", "#2ca02c", "#1f77b4"};
  const char* axis_light[3] = {"#ff9896", "#98df8a", "#aec7e8"};
  const char* axes = "xyz";
  // Contact force.
  {
    PlotDef p{"force", "force", "Contact force: ground truth |fc| and processed F/T |f|", "N", {},
              {},      ""};
    // The ground truth wide and light, under the F/T's line that should lie on it.
    if (col("fc_x") >= 0)
      p.series.push_back({"|fc| ground truth", "#f08080", false, norm3(col("fc_x")), 3.5});
    if (col("f_x") >= 0)
      p.series.push_back({"|f| F/T processed", "#1f77b4", false, norm3(col("f_x"))});
    p.lines.push_back({setup.force_limit,
                       "contact force limit " + numberText(setup.force_limit) + " N", "#d62728"});
    if (std::isfinite(setup.force_cap)) {
      p.lines.push_back(
          {setup.force_cap, "force cap " + numberText(setup.force_cap) + " N", "#ff7f0e"});
    }
    p.fit_lines = true;
    plots.push_back(p);
    PlotDef c{
        "force_axes", "force", "Contact force per axis (S0): fc wide and light, f thin", "N", {},
        {},           ""};
    for (int k = 0; k < 3; ++k) {
      const std::string a(1, axes[k]);
      if (col("fc_" + a) >= 0)
        c.series.push_back({"fc_" + a, axis_light[k], false, value(col("fc_" + a)), 3.5});
    }
    for (int k = 0; k < 3; ++k) {
      const std::string a(1, axes[k]);
      if (col("f_" + a) >= 0)
        c.series.push_back({"f_" + a, axis_colors[k], false, value(col("f_" + a))});
    }
    plots.push_back(c);
    PlotDef in{"indent", "force", "Indentation of the tissue by the probe tip", "mm", {}, {}, ""};
    if (col("indent") >= 0)
      in.series.push_back({"indentation", "#9467bd", false, scaled(col("indent"), 1e3)});
    plots.push_back(in);
  }
  // The probe tip (the arm manager only: a joint-level run has no task space).
  if (setup.pc_side != "joint_level") {
    for (int k = 0; k < 3; ++k) {
      const std::string a(1, axes[k]);
      PlotDef p{"tip_" + a, "tip", std::string("Probe tip ") + axes[k] + " (S0)", "mm", {}, {}, ""};
      p.series.push_back({"measured", "#1f77b4", false, scaled(col("tip_" + a), 1e3)});
      p.series.push_back({"x_d reference", "#7f7f7f", true, scaled(col("ref_" + a), 1e3)});
      p.series.push_back({"x_sd admittance", "#ff7f0e", false, scaled(col("sd_" + a), 1e3)});
      plots.push_back(p);
    }
    PlotDef e{"tip_error", "tip", "Tip position error: |measured - x_sd|", "mm", {}, {}, ""};
    if (col("tip_x") >= 0 && col("sd_x") >= 0) {
      const int a = col("tip_x"), b = col("sd_x");
      e.series.push_back({"|tip - x_sd|", "#8c564b", false, [&log, a, b] {
                            const double dx = log.value(a) - log.value(b),
                                         dy = log.value(a + 1) - log.value(b + 1),
                                         dz = log.value(a + 2) - log.value(b + 2);
                            return 1e3 * std::sqrt(dx * dx + dy * dy + dz * dz);
                          }});
    }
    if (std::isfinite(setup.tip_error_limit))
      e.lines.push_back({1e3 * setup.tip_error_limit, "task-space error limit", "#d62728"});
    plots.push_back(e);
    PlotDef o{"orientation", "tip", "Orientation error of the probe", "deg", {}, {}, ""};
    if (col("tip_qw") >= 0 && col("sd_qw") >= 0)
      o.series.push_back(
          {"measured vs R_sd", "#ff7f0e", false, angle(col("tip_qw"), col("sd_qw"))});
    if (col("tip_qw") >= 0 && col("ref_qw") >= 0)
      o.series.push_back({"measured vs R_d", "#7f7f7f", true, angle(col("tip_qw"), col("ref_qw"))});
    plots.push_back(o);
  }
  // Joints: following error and torque against its limit, one small plot each.
  for (int j = 1; j <= 7; ++j) {
    const std::string n = std::to_string(j);
    const int q = col("q" + n), qd = col("qd" + n), tau = col("tau" + n);
    PlotDef fe{"fe" + n, "joints", "Joint " + n + " following error qd - q", "mrad", {}, {}, "fe"};
    if (q >= 0 && qd >= 0) {
      fe.series.push_back({"qd" + n + " - q" + n, "#1f77b4", false,
                           [&log, q, qd] { return 1e3 * (log.value(qd) - log.value(q)); }});
    }
    const double lim = setup.fe_limit_deg[static_cast<std::size_t>(j - 1)] / kDeg * 1e3;
    if (std::isfinite(lim)) {
      fe.lines.push_back({lim, "limit", "#d62728"});
      fe.lines.push_back({-lim, "", "#d62728"});
    }
    plots.push_back(fe);
    PlotDef tp{"tau" + n, "joints", "Joint " + n + " torque", "N m", {}, {}, "tau"};
    if (tau >= 0) tp.series.push_back({"tau" + n, "#2ca02c", false, value(tau)});
    const double e = setup.effort[static_cast<std::size_t>(j - 1)];
    if (std::isfinite(e)) {
      tp.lines.push_back({e, "limit", "#d62728"});
      tp.lines.push_back({-e, "", "#d62728"});
    }
    tp.fit_lines = true;
    plots.push_back(tp);
  }
  // Teleoperation: the dummy against the probe, and the force the doctor feels.
  const double motion_scale = setup.motion_scale;
  const int c_xm = col("xm_x"), c_tip = col("tip_x");
  if (setup.has_master && c_xm >= 0 && c_tip >= 0) {
    for (int k = 0; k < 3; ++k) {
      PlotDef p{std::string("teleop_") + axes[k],
                "teleop",
                std::string("Dummy vs probe along ") + axes[k] + ", since the last coupling",
                "mm",
                {},
                {},
                ""};
      p.series.push_back({"dummy s·Δx_m", "#9467bd", false, [&log, &latch, c_xm, k, motion_scale] {
                            return 1e3 * motion_scale * (log.value(c_xm + k) - latch.xm[k]);
                          }});
      p.series.push_back({"probe Δx", "#1f77b4", false, [&log, &latch, c_tip, k] {
                            return 1e3 * (log.value(c_tip + k) - latch.tip[k]);
                          }});
      plots.push_back(p);
    }
    PlotDef f{"teleop_force",
              "teleop",
              "Force rendered on the dummy (M0) and the contact force",
              "N",
              {},
              {},
              ""};
    if (col("fm_x") >= 0) {
      f.series.push_back({"|fm| rendered", "#9467bd", false, norm3(col("fm_x"))});
      for (int k = 0; k < 3; ++k) {
        const std::string a(1, axes[k]);
        f.series.push_back({"fm_" + a, axis_light[k], true, value(col("fm_" + a))});
      }
    }
    if (col("fc_x") >= 0)
      f.series.push_back({"|fc| on the patient", "#d62728", false, norm3(col("fc_x"))});
    if (std::isfinite(setup.feedback_max))
      f.lines.push_back({setup.feedback_max, "device clamp", "#9467bd"});
    plots.push_back(f);
  }
  return plots;
}

}  // namespace remedi::report::detail
