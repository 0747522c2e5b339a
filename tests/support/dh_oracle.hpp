// An independent oracle for the arm's kinematics: the standard DH product of Table 1 of
// Kurnicki & Stanczyk (JAMRIS 2/2019), typed in from the paper, not from our URDF.
//   T_i = Rz(theta_i) Tz(d_i) Tx(a_i) Rx(alpha_i),  theta_i = q_i (+ pi/2 for joint 4).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <numbers>

namespace remedi::test {

struct DhRow {
  double a, alpha, d, theta_offset;
};

inline constexpr double kPi = std::numbers::pi;
inline const std::array<DhRow, 7> kTable1 = {{
    {0.0, kPi / 2, 0.35, 0.0},
    {0.0, -kPi / 2, -0.26, 0.0},
    {0.4, kPi / 2, 0.0, 0.0},
    {0.0, kPi / 2, 0.0, kPi / 2},
    {0.0, -kPi / 2, 0.32, 0.0},
    {-0.115, kPi / 2, 0.0, 0.0},
    {0.0, 0.0, 0.03, 0.0},
}};

/// The 4x4 homogeneous DH matrix written out element by element.
inline Eigen::Matrix4d dhMatrix(const DhRow& row, double q) {
  const double th = q + row.theta_offset;
  const double ct = std::cos(th), st = std::sin(th);
  const double ca = std::cos(row.alpha), sa = std::sin(row.alpha);
  Eigen::Matrix4d T;
  T << ct, -st * ca, st * sa, row.a * ct,  //
      st, ct * ca, -ct * sa, row.a * st,   //
      0, sa, ca, row.d,                    //
      0, 0, 0, 1;
  return T;
}

/// Pose of DH frame 7 (the flange) in DH frame 0.
template <class Vec>
Eigen::Matrix4d dhFlange(const Vec& q) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 7; ++i) T = T * dhMatrix(kTable1[i], q[i]);
  return T;
}

}  // namespace remedi::test
