// The stability figures of a teleoperated run (summary.json "teleop"): plain data that the
// run's result carries (scenario format), accumulated by the runner from the simulated
// doctor's side (TeleopDriver, scenarios/teleop.hpp, in the run library).
#pragma once

#include <cstdint>

#include "remedi/controller/types.hpp"
#include "remedi/scenarios/master_spec.hpp"
#include "remedi/sim/network_params.hpp"

namespace remedi::scenarios {

class TeleopDriver;

/// Stability of a teleoperated run (summary.json "teleop"), accumulated tick by tick,
/// allocation-free. The window [from, until] is split in two halves: an oscillation that
/// grows has a larger peak-to-peak in the second half. Positions are taken along the push
/// direction n (regulate_force's, else -z): the slave's tip in S0, the dummy in M0.
struct TeleopMetrics {
  double from = 0.0, until = 0.0;  ///< [s]
  double coupled_s = 0.0;          ///< time coupled over the run [s]
  std::uint32_t couplings = 0, refusals = 0;
  double last_sync_error_deg = 0.0;  ///< at the last press
  double contact_force_max_N = 0.0;  ///< |fc| over the whole run
  double window_force_max_N = 0.0;   ///< |fc| in the window
  double force_overshoot_N = 0.0;    ///< window max minus the hand's target (regulating)
  double force_min_N[2] = {1e300, 1e300}, force_max_N[2] = {0.0, 0.0};  ///< per half
  double slave_min_m[2] = {1e300, 1e300}, slave_max_m[2] = {-1e300, -1e300};
  double master_min_m[2] = {1e300, 1e300}, master_max_m[2] = {-1e300, -1e300};
  std::uint32_t feedback_saturated_ticks = 0;
  LinkStats forward, backward;

  void accumulate(double t, const MasterSpec& spec, const TeleopDriver& teleop,
                  const Vector3d& tip_S0, const Vector3d& fc_S0);
  void finish(const TeleopDriver& teleop);
  double p2p(const double* lo, const double* hi, int half) const {
    return hi[half] >= lo[half] ? hi[half] - lo[half] : 0.0;
  }
};

}  // namespace remedi::scenarios
