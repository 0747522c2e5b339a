// The columns of log.csv (log_columns.hpp).
#include "remedi/scenarios/log_columns.hpp"

namespace remedi::scenarios {
namespace {

std::array<ColumnInfo, col::kCount> makeColumns() {
  std::array<ColumnInfo, col::kCount> c{};
  // Names must outlive the program: a static table of literals.
  static const char* const kQ[] = {"q1", "q2", "q3", "q4", "q5", "q6", "q7"};
  static const char* const kQd[] = {"qd1", "qd2", "qd3", "qd4", "qd5", "qd6", "qd7"};
  static const char* const kTau[] = {"tau1", "tau2", "tau3", "tau4", "tau5", "tau6", "tau7"};
  static const char* const kTip[] = {"tip_x",  "tip_y",  "tip_z", "tip_qw",
                                     "tip_qx", "tip_qy", "tip_qz"};
  static const char* const kRef[] = {"ref_x",  "ref_y",  "ref_z", "ref_qw",
                                     "ref_qx", "ref_qy", "ref_qz"};
  static const char* const kSd[] = {"sd_x", "sd_y", "sd_z", "sd_qw", "sd_qx", "sd_qy", "sd_qz"};
  static const char* const kF[] = {"f_x", "f_y", "f_z", "m_x", "m_y", "m_z"};
  static const char* const kFc[] = {"fc_x", "fc_y", "fc_z"};
  c[col::kT] = {"t", Dimension::kTime};
  for (int i = 0; i < 7; ++i) {
    c[col::kQ + i] = {kQ[i], Dimension::kAngle};
    c[col::kQd + i] = {kQd[i], Dimension::kAngle};
    c[col::kTau + i] = {kTau[i], Dimension::kTorque};
    const Dimension pose = i < 3 ? Dimension::kLength : Dimension::kNone;
    c[col::kTip + i] = {kTip[i], pose};
    c[col::kRef + i] = {kRef[i], pose};
    c[col::kSd + i] = {kSd[i], pose};
  }
  for (int i = 0; i < 6; ++i)
    c[col::kF + i] = {kF[i], i < 3 ? Dimension::kForce : Dimension::kTorque};
  for (int i = 0; i < 3; ++i) c[col::kFc + i] = {kFc[i], Dimension::kForce};
  c[col::kIndent] = {"indent", Dimension::kLength};
  c[col::kPedal] = {"pedal", Dimension::kNone};
  c[col::kCoupled] = {"coupled", Dimension::kNone};
  c[col::kEstop] = {"estop", Dimension::kNone};
  c[col::kArmSecured] = {"arm_secured", Dimension::kNone};
  c[col::kDrives] = {"drives", Dimension::kNone};
  c[col::kBrakes] = {"brakes", Dimension::kNone};
  static const char* const kXm[] = {"xm_x", "xm_y", "xm_z"};
  static const char* const kFm[] = {"fm_x", "fm_y", "fm_z"};
  for (int i = 0; i < 3; ++i) {
    c[col::kXm + i] = {kXm[i], Dimension::kLength};
    c[col::kFm + i] = {kFm[i], Dimension::kForce};
  }
  static const char* const kXmQ[] = {"xm_qw", "xm_qx", "xm_qy", "xm_qz"};
  for (int i = 0; i < 4; ++i) c[col::kXmQ + i] = {kXmQ[i], Dimension::kNone};
  static const char* const kFtRaw[] = {"ftraw_fx", "ftraw_fy", "ftraw_fz",
                                       "ftraw_mx", "ftraw_my", "ftraw_mz"};
  for (int i = 0; i < 6; ++i)
    c[col::kFtRaw + i] = {kFtRaw[i], i < 3 ? Dimension::kForce : Dimension::kTorque};
  static const char* const kFkQd[] = {"fkqd_x", "fkqd_y", "fkqd_z"};
  for (int i = 0; i < 3; ++i) c[col::kFkQd + i] = {kFkQd[i], Dimension::kLength};
  c[col::kRccsRefused] = {"rccs_refused", Dimension::kNone};
  static const char* const kDriveJ[] = {"drive_j1", "drive_j2", "drive_j3", "drive_j4",
                                        "drive_j5", "drive_j6", "drive_j7"};
  static const char* const kBrakeJ[] = {"brake_j1", "brake_j2", "brake_j3", "brake_j4",
                                        "brake_j5", "brake_j6", "brake_j7"};
  for (int i = 0; i < kNumJoints; ++i) {
    c[col::kDriveJ + i] = {kDriveJ[i], Dimension::kNone};
    c[col::kBrakeJ + i] = {kBrakeJ[i], Dimension::kNone};
  }
  return c;
}

}  // namespace

const std::array<ColumnInfo, col::kCount>& numericColumns() {
  static const std::array<ColumnInfo, col::kCount> columns = makeColumns();
  return columns;
}

int findNumericColumn(std::string_view name) {
  const auto& c = numericColumns();
  for (int i = 0; i < col::kCount; ++i) {
    if (name == c[i].name) return i;
  }
  return -1;
}

std::string csvHeader() {
  const auto& c = numericColumns();
  std::string h = "t,state";
  for (int i = 1; i < col::kCount; ++i) h += std::string(",") + c[i].name;
  h += ",fault";
  return h;
}

}  // namespace remedi::scenarios
