# joint_tracking.yaml with the board's static-friction compensation off: the harmonic
# gears' Coulomb friction is left to the velocity loop's integrator, which lags at every
# reversal of the motion. The expectations describe that worse tracking.
name: joint_tracking_no_friction_comp
description: 0.2 Hz, 0.05 rad sinusoids on all joints around q_init, friction compensation off.
seed: 1
pc_side: joint_level            # the joint-level bench mode: joint events straight to the board
duration: 10
initial: q_init_homed_enabled
timeline:
  - t: 0
    event: features
    friction_compensation: false
    gravity_compensation: true
  - t: 0
    event: joint_sine
    joints: all
    amplitude_rad: 0.05
    frequency_hz: 0.2
    phase_deg: 0
    around: init
expect:
  - name: RMS following error above 0.15 mrad on every joint after 1 s (worse tracking)
    signal: following_error
    joints: all
    stat: rms
    from: 1.0
    above_mrad: 0.15
  - name: RMS following error still below 1.5 mrad on every joint after 1 s
    signal: following_error
    joints: all
    stat: rms
    from: 1.0
    below_mrad: 1.5
  - name: peak following error of joint 7 above 0.5 mrad after 1 s
    signal: following_error
    joints: [7]
    stat: max_abs
    from: 1.0
    above_mrad: 0.5
