# Simulated hardware of the arm: drives, encoders, brakes, home switches, F/T electronics.
# (Link masses, joint friction and armature are in remedi_scene.xml.) SI units; angles only
# in keys ending in _deg. docs/model-parameters.md explains the choices.

gear_ratio: [160, 160, 120, 120, 100, 100, 100]   # harmonic drive ratios [-]
encoder_lines: 500                                # motor-shaft encoder, x4 quadrature
current_time_constant: 0.0005                     # current loop as a first-order lag [s]
brake_torque: [150, 200, 100, 100, 40, 40, 20]    # holding torque of the brakes [N m]
home_angle_deg: [-87, 73, 3, -137, 3, -37, 3]     # home-switch edges, 3 deg from q_park [deg]
ft:
  noise_force: 0.05                 # white noise std per force channel [N]
  noise_torque: 0.002               # white noise std per torque channel [N m]
  bias: [0.8, -0.5, 1.2, 0.02, -0.01, 0.015]   # constant offset [N, N, N, N m, N m, N m]
  range_force: 200                  # saturation of each force channel [N]
  range_torque: 10                  # saturation of each torque channel [N m]
