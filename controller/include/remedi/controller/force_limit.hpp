// The 40 N cap, controller side (paper section 2.2: at most 40 N at the probe tip).
//
// ForceCap shapes the reference x_d before the admittance sees it. n is the direction the
// probe pushes: -f_s/|f_s| in contact, else the probe axis x_P. Two stages:
//  1. approach rate: the shaped reference moves by at most approach_speed * dt per tick in
//     every direction except straight back along -n, so the probe meets skin of any tilt
//     slowly and the virtual spring of eq (8) is not loaded like a step;
//  2. lead bound: (x_d - x_sd) . n <= F_cap / K and, in contact, the whole |x_d - x_sd| <=
//     F_cap / K with the push served first (the part along the skin gets what the push
//     leaves). At rest eq (8) gives f_s = -K (x_d - x_sd), so the steady contact force is at
//     most F_cap whatever the doctor commands and wherever the skin is; at the cap the spring
//     pushes along n alone and the probe does not slide down curved skin (issue 12). The
//     bound is applied from x_sd and, with the 6-argument limit(), from the measured tip too.
// F_cap is a ceiling derived from the tissue law and the breathing amplitude, so that a
// braked probe stays under 40 N through the next inhale. ForceMonitor is the monitoring
// check. docs/task-space.md explains the mechanism and the margin budget.
#pragma once

#include <cstdint>

#include "remedi/controller/tick.hpp"
#include "remedi/controller/types.hpp"

namespace remedi {

struct ForceCapParams {
  double force_cap = 22.0;         ///< F_cap: bound on K |x_d - x_sd| [N] (breathing budget)
  double contact_threshold = 1.0;  ///< |f_s| above which the push is along -f_s [N]
  double approach_speed = 0.1;     ///< max speed of x_d but straight back [m/s]; inf = off
  double dt = kTickPeriod_s;       ///< tick period [s]
};

/// What limit() did this tick.
struct ForceCapStatus {
  bool rate_limited = false;                ///< stage 1 held x_d back
  bool lead_limited = false;                ///< stage 2 held x_d back (from x_sd or x_s)
  bool in_contact = false;                  ///< |f_s| above contact_threshold
  Vector3d push_dir_S0 = Vector3d::Zero();  ///< unit direction the probe pushes in [-]
  double lead = 0.0;                        ///< (x_d - x_sd) . push_dir after stage 1 [m]
  double allowed_lead = 0.0;                ///< F_cap / K [m]
  double push_force = 0.0;                  ///< measured force the probe exerts along push_dir [N]
};

class ForceCap {
 public:
  /// Throws std::invalid_argument on a non-positive cap, threshold, speed or dt.
  explicit ForceCap(const ForceCapParams& params = {});

  /// Starts the rate limiter at x [m] (the admittance's x_sd at reset); the first limit()
  /// after construction does this by itself with its x_sd.
  void reset(const Vector3d& x);

  /// The shaped reference, stages 1 and 2 above. `x_axis_P_S0` is the probe axis (out of
  /// the contact face), `stiffness` the admittance's K [N/m]. Allocation-free, never throws;
  /// a non-finite input returns x_sd (no lead at all).
  Vector3d limit(const Vector3d& x_d, const Vector3d& x_sd, const Vector3d& f_s,
                 const Vector3d& x_axis_P_S0, double stiffness);
  /// The same, with the lead bounded from the measured tip `x_s` (FK of the encoders) as well
  /// as from x_sd: if the arm stops following x_sd (a link caught on the patient or the bed),
  /// the spring still demands at most F_cap from where the probe really is. A non-finite x_s
  /// is ignored (the overload above).
  Vector3d limit(const Vector3d& x_d, const Vector3d& x_sd, const Vector3d& x_s,
                 const Vector3d& f_s, const Vector3d& x_axis_P_S0, double stiffness);

  const ForceCapStatus& status() const { return status_; }
  const ForceCapParams& params() const { return params_; }

 private:
  Vector3d boundLead(const Vector3d& x, const Vector3d& anchor, const Vector3d& n);

  ForceCapParams params_;
  ForceCapStatus status_;
  Vector3d x_prev_ = Vector3d::Zero();  // last shaped reference [m]
  bool started_ = false;
};

struct ForceMonitorParams {
  double limit = 40.0;  ///< |f_s| above this is a fault [N] (paper section 2.2)
};

/// Monitoring check for the arm monitoring system (section 3.4): |f_s| against the limit.
class ForceMonitor {
 public:
  explicit ForceMonitor(const ForceMonitorParams& params = {});
  /// Returns true when |f_s| > limit (or f_s is not finite). Allocation-free.
  bool check(const Vector3d& f_s);
  void reset();

  double lastMagnitude() const { return last_; }  ///< [N]
  double maxMagnitude() const { return max_; }    ///< since construction or reset [N]
  std::uint32_t ticksOver() const { return over_; }
  const ForceMonitorParams& params() const { return params_; }

 private:
  ForceMonitorParams params_;
  double last_ = 0.0;
  double max_ = 0.0;
  std::uint32_t over_ = 0;
};

}  // namespace remedi
