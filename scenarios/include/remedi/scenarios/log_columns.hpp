// The columns of log.csv, fixed here in file order, so that the runner, the expectations and
// docs/scenarios.md agree on them, and the codes of its two text columns (state, fault),
// to which the expectations' names are resolved when the scenario is read. Part of the
// scenario format: the reader resolves signal names to these columns.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "remedi/controller/decision_maker.hpp"
#include "remedi/controller/monitoring.hpp"
#include "remedi/scenarios/scenario_reader.hpp"

namespace remedi::scenarios {

/// Indices of the numeric columns of a LogRow. In the file, `state` follows `t` and
/// `fault` comes last; every other column is numeric, in this order.
namespace col {
inline constexpr int kT = 0;        ///< time [s]
inline constexpr int kQ = 1;        ///< q1..q7 measured joint angles [rad]
inline constexpr int kQd = 8;       ///< qd1..qd7 q_sd sent to the board [rad]
inline constexpr int kTau = 15;     ///< tau1..tau7 demanded joint torque [N m]
inline constexpr int kTip = 22;     ///< tip_x, _y, _z [m], tip_qw, _qx, _qy, _qz (FK of q)
inline constexpr int kRef = 29;     ///< ref_x .. ref_qz: reference x_d, R_d
inline constexpr int kSd = 36;      ///< sd_x .. sd_qz: x_sd, R_sd after admittance
inline constexpr int kF = 43;       ///< f_x, f_y, f_z [N], m_x, m_y, m_z [N m]
inline constexpr int kFc = 49;      ///< fc_x, fc_y, fc_z: true contact force [N]
inline constexpr int kIndent = 52;  ///< tissue indentation [m]
inline constexpr int kPedal = 53;   ///< flags, 0 or 1 (nan until their issue lands)
inline constexpr int kCoupled = 54;
inline constexpr int kEstop = 55;
inline constexpr int kArmSecured = 56;
inline constexpr int kDrives = 57;
inline constexpr int kBrakes = 58;
inline constexpr int kXm = 59;           ///< xm_x, _y, _z: the dummy probe's position x_m [m], M0
inline constexpr int kFm = 62;           ///< fm_x, _y, _z: force f_s* rendered on the dummy [N], M0
inline constexpr int kXmQ = 65;          ///< xm_qw, _qx, _qy, _qz: the dummy's orientation R_M0_m
inline constexpr int kFtRaw = 69;        ///< ftraw_fx .. ftraw_mz: the F/T sample as read [N, N m]
inline constexpr int kFkQd = 75;         ///< fkqd_x, _y, _z: the tip at q_sd, FK(q_sd) [m], S0
inline constexpr int kRccsRefused = 78;  ///< RCCS commands refused so far (row 28) [-]
/// drive_j1..drive_j7: joint i's drive enabled (0 or 1), as the board's own flags say
/// (JointsState::joint_flags kEnabled, also while its state is hidden from the PC).
inline constexpr int kDriveJ = 79;
/// brake_j1..brake_j7: joint i's brake engaged (0 or 1), likewise (kBrakeEngaged).
inline constexpr int kBrakeJ = 86;
inline constexpr int kCount = 93;
}  // namespace col

struct ColumnInfo {
  const char* name;
  Dimension dim;
};
/// The numeric columns, indexed by col::.
const std::array<ColumnInfo, col::kCount>& numericColumns();
/// Index of a numeric column by name, -1 when there is none.
int findNumericColumn(std::string_view name);
/// The header line of log.csv, without the newline.
std::string csvHeader();

/// Codes of the state column: an ArmState's index (stateName()), or kJointLevelStateCode
/// for "JointLevel" (pc_side: joint_level); kNoStateCode before a row is filled.
inline constexpr int kJointLevelStateCode = kNumArmStates;
inline constexpr int kNoStateCode = -1;
inline constexpr int stateCode(ArmState s) {
  return static_cast<int>(s);
}

/// Codes of the fault column: one per fault code and joint ("drive_fault:j3" and
/// "drive_fault" differ), kNoFaultCode for "" (no fault).
inline constexpr int kNoFaultCode = 0;
inline constexpr int faultCode(FaultCode code, int joint) {
  return static_cast<int>(code) * (kNumJoints + 1) + (joint + 1);
}
inline int faultCode(const Fault& f) {
  return f.active() ? faultCode(f.code, f.joint) : kNoFaultCode;
}

}  // namespace remedi::scenarios
