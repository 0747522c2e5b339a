# Firmware twin: the JointsController's position-velocity-torque cascades (paper 3.1).
# Per-joint values are lists of 7 (joint 1 first) or one value for all joints.
# SI units; angles only in keys ending in _deg. docs/model-parameters.md explains the choices.

kp_position: [40, 40, 40, 40, 45, 45, 45]            # position loop gain [1/s]
kp_velocity: [120, 120, 50, 50, 8, 8, 3]             # velocity loop P [N m s/rad]
ki_velocity: [1800, 1800, 750, 750, 120, 120, 45]    # velocity loop I [N m/rad]
integral_limit: [12, 12, 8, 8, 3, 3, 1.5]            # anti-windup clamp [N m]
# Identified static friction of the harmonic gears, fed forward along the PC's planned
# velocity: 90 % of the plant's true value (identification under-estimates).
static_friction: [3.6, 3.6, 2.25, 2.25, 0.9, 0.9, 0.45]  # [N m]
friction_threshold: 0.01                            # |dq_ff| of full compensation, linear below [rad/s]
following_error_limit_deg: 3.0                       # following-error fault [deg]
velocity_filter_hz: 150                              # count-difference velocity filter [Hz]
homing_velocity_limit: 0.2                           # velocity clamp until homed [rad/s]
