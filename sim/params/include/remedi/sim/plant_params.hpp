// Parameters of the simulated hardware (models/plant.yaml): the drives' gears, the encoders,
// the brakes, the home switches and the F/T electronics. Plain data, no MuJoCo: the scenario
// format reads and writes them (scenarios/src/params_yaml.cpp), the simulated board uses
// them (sim_joints_controller.hpp).
#pragma once

#include <array>
#include <numbers>

#include "remedi/controller/types.hpp"

namespace remedi::sim {

/// Parameters of the simulated hardware (models/plant.yaml). Units in brackets.
struct PlantParams {
  std::array<double, kNumJoints> gear_ratio{160, 160, 120, 120, 100, 100, 100};  ///< [-]
  int encoder_lines = 500;                ///< lines per motor revolution (x4 quadrature)
  double current_time_constant = 0.0005;  ///< current loop as a first-order lag [s]; 0 = ideal
  std::array<double, kNumJoints> brake_torque{150, 200, 100, 100, 40, 40, 20};  ///< [N m]
  std::array<double, kNumJoints> home_angle{};  ///< joint angle at the home-switch edge [rad]
  /// F/T electronics: white noise std and constant bias, sensor frame.
  double ft_noise_force = 0.05;         ///< [N]
  double ft_noise_torque = 0.002;       ///< [N m]
  Vector6d ft_bias = Vector6d::Zero();  ///< [N, N m]
  double ft_range_force = 200.0;        ///< saturation of each force channel [N]
  double ft_range_torque = 10.0;        ///< saturation of each torque channel [N m]
};

/// Counts per joint radian of an incremental encoder on the motor shaft.
inline double countsPerRad(const PlantParams& params, int joint) {
  // Quadrature decoding counts four edges per line, on the motor shaft before the gear.
  return params.gear_ratio[joint] * 4.0 * params.encoder_lines / (2.0 * std::numbers::pi);
}

}  // namespace remedi::sim
