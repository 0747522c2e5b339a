# Teleoperation (issue 7), paper Fig. 11b: the direct method (eqs 15-16), R_d = R_m R_s(0),
# with all the dummy's axes synchronised with the real probe's. At the init pose the probe
# points straight down; R_s R_s(0)^T there has Euler angles (0, 90, 90) deg (R_s(0) = R_x(pi)
# for this arm, docs/teleoperation.md), so a dummy held at euler_deg [0, 90, 90] is in sync
# (within the 5 deg tolerance) and the press couples without a jump. The dummy then turns
# 180 deg about its own X axis over 3 s: the real probe turns 180 deg about its own X axis
# (its axis of symmetry), since R_s(0) keeps the probe's X along S0's x at q = 0.
name: fig11_direct_aligned
description: Direct method, all axes synchronised; a 180 deg dummy turn about X turns the probe about its own X.
seed: 1
duration: 6.5
initial: q_init_homed_enabled
master:
  orientation_method: direct
  hand:
    - {t: 0, position_mm: [0, 0, 0], euler_deg: [0, 90, 90], pedal: false}
    - {t: 1, pedal: true}
    - {t: 1.5}
    - {t: 4.5, euler_deg: [180, 90, 90]}
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
expect:
  - name: coupled after the press
    signal: coupled
    stat: min
    from: 1.1
    above: 0.5
  - name: no fault
    signal: fault
    stat: always
    equals: ""
