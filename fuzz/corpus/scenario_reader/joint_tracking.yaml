# Joint level: 0.05 rad, 0.2 Hz sinusoids on all seven joints around q_init, with the
# board's static-friction compensation on. Compare joint_tracking_no_friction_comp.yaml:
# the compensation at least halves the RMS following error on every joint.
name: joint_tracking
description: 0.2 Hz, 0.05 rad sinusoids on all joints around q_init, friction compensation on.
seed: 1
pc_side: joint_level            # the joint-level bench mode: joint events straight to the board
duration: 10
initial: q_init_homed_enabled
timeline:
  - t: 0
    event: features
    friction_compensation: true
    gravity_compensation: true
  - t: 0
    event: joint_sine
    joints: all
    amplitude_rad: 0.05
    frequency_hz: 0.2
    phase_deg: 0
    around: init
expect:
  - name: RMS following error below 0.4 mrad on every joint after 1 s
    signal: following_error
    joints: all
    stat: rms
    from: 1.0
    below_mrad: 0.4
  - name: peak following error below 1.5 mrad on every joint after 1 s
    signal: following_error
    joints: all
    stat: max_abs
    from: 1.0
    below_mrad: 1.5
  - name: joint 1 reaches its crest, q_init + 0.05 rad, at t = 1.25 s
    signal: qd1
    stat: at
    at: 1.25
    equals_deg: -13.135211
    tolerance_deg: 0.000001
