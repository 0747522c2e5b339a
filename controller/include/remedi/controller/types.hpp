// Fixed-size types shared by the whole controller stack (DESIGN.md: frames and units in
// names, sizes at compile time, no allocation in the 1 kHz tick).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace remedi {

inline constexpr int kNumJoints = 7;

using Vector3d = Eigen::Vector3d;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Vector7d = Eigen::Matrix<double, kNumJoints, 1>;
using Matrix3d = Eigen::Matrix3d;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Matrix7d = Eigen::Matrix<double, kNumJoints, kNumJoints>;
using Matrix67d = Eigen::Matrix<double, 6, kNumJoints>;
using Matrix76d = Eigen::Matrix<double, kNumJoints, 6>;
/// A rigid transform X_AB: pose of frame B in frame A (p_AB, R_AB).
using Isometry3d = Eigen::Isometry3d;

}  // namespace remedi
