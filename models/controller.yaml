# The PC-side controller (controller/arm_controller.hpp, ArmControllerParams): admittance,
# inverse kinematics, the 40 N cap, F/T processing, monitoring, hand lead, the joint-space
# trajectory generators and homing. A scenario overrides any of these under `controller:`
# (docs/scenarios.md). SI units (rad, not deg). docs/task-space.md explains the task-space
# values and docs/decision-maker.md the arm manager's; the poses q_init / q_park come from
# arm_params.yaml and the IK's null-space posture is q_init.

admittance:                 # eqs (8)-(9); the paper's values
  mass: 4.0                 # M [kg]
  damping: 63.0             # D [N s/m]   (zeta = D / (2 sqrt(K M)) = 0.704)
  stiffness: 500.0          # K [N/m]     (w_n = sqrt(K / M) = 11.18 rad/s, f_c = 1.78 Hz)
  inertia_o: 0.04           # M_o [kg m^2]
  damping_o: 1.3            # D_o [N m s/rad]
  stiffness_o: 10.0         # K_o [N m/rad]

ik:                         # eq (1), damped pseudoinverse with a null-space posture
  sigma_threshold: 0.05     # sigma_min below which damping starts [m/rad, mixed]
  lambda_max: 0.05          # damping at sigma_min = 0 [m/rad, mixed]
  velocity_fraction: 1.0    # of the URDF joint velocity limits, (0, 1] [-]
  nullspace_fraction: 0.5   # cap of the null-space velocity per joint, of its limit, [0, 1] [-]
  limit_gain: 0.2           # k_l on the joint-limit cost gradient [rad^2/s]
  posture_gain: 1.0         # k_p towards q_init [1/s]
  clik_gain: 20.0           # closed-loop IK pose feedback [1/s], < 1000

force_cap:                  # the 40 N cap of paper 2.2, controller side
  force_cap: 22.0           # bound on K |x_d - x_sd| [N] (the breathing budget, docs/task-space.md)
  contact_threshold: 1.0    # |f_s| above which the push is along -f_s [N]
  approach_speed: 0.1       # max speed of x_d in any direction but straight back [m/s]; .inf: off

ft:                         # F/T processing
  cutoff_hz: 30.0           # first-order low-pass [Hz]; 0 = off; below 500 Hz (Nyquist)
  range_force: 200.0        # |force channel| at or above this = saturated [N]
  range_torque: 10.0        # |torque channel| at or above this = saturated [N m]
  frozen_ticks: 20          # identical sample or stuck counter this many ticks = frozen
  inertia_compensation: true  # subtract the tool's m a_c, I alpha + w x I w (encoder FK)
  accel_window: 20          # accelerations by second difference over 2 x this [ticks], 1-50
  tare_samples: 100         # a tare averages this many samples at rest (from the call) [-]
  brake_hold_s: 0.03        # a brake engaging: h_s held, samples kept out of the filter [s]

monitoring:                 # the arm monitoring system (paper 3.4)
  # |q_sd - q_s| above this is a fault [deg]: 'firmware' takes firmware.yaml's
  # following_error_limit_deg; or one value for all joints, or a list of 7.
  following_error_limit_deg: firmware
  joint_limit_margin: 0.035 # allowed beyond the URDF position limits [rad] (2 deg)
  encoder_jump_factor: 3.0  # a jump is > factor x velocity limit x 1 ms x ticks between the samples ... [-]
  encoder_jump_floor: 0.005 # ... and > this [rad] (docs/decision-maker.md)
  contact_force_limit: 40.0 # |f_s| above this is a fault [N]
  board_timeout_ticks: 10   # ticks without a state from the JointsController = silent
  master_timeout_ticks: 300 # ticks without a master message while coupled = silent
  # Task-space following error (Remote Examination, Hand Lead): the measured tip further
  # than the limit from x_sd, or turned further than the angle from R_sd, on every tick for
  # longer than the time is a fault (task_space_error). docs/decision-maker.md: the values.
  task_space_error_limit: 0.02       # |p_tip - x_sd| [m], (0, 1]
  task_space_orientation_limit: 0.1  # angle(R_tip, R_sd) [rad], (0, pi]
  task_space_error_time: 0.1         # [s], [0, 10]

hand_lead:                  # F/T -> velocity, an admittance without spring
  damping: 40.0             # D [N s/m]: an 8 N push -> 0.15 m/s before the limit
  damping_o: 2.0            # D_o [N m s/rad]
  dead_band_force: 2.0      # [N]
  dead_band_torque: 0.15    # [N m]
  max_speed: 0.1            # [m/s]
  max_angular_speed: 0.4    # [rad/s]

homing_speed: 0.05                 # joint speed while searching the home switches [rad/s]
trajectory_velocity_fraction: 0.4  # GoTo Init Pose / Parking: of the URDF velocity limits [-]
trajectory_acceleration: 0.8       # GoTo Init Pose / Parking: per joint [rad/s^2]
settle_tolerance: 0.002            # a trajectory is done when |q_s - goal| is below [rad]
rest_velocity: 0.002               # Shutdown: at rest when every |dq_s| is below [rad/s]
