# Teleoperation (issue 7), paper Fig. 11c: the mixed orientation method. At the init pose the
# probe points straight down; the dummy's Y and Z Euler angles are set to the real probe's
# (phi_y = 90 deg, phi_z = 90 deg: R_m R_s(0) has the probe's X axis), its X angle is 40 deg
# off. The pedal is pressed at 1 s, then the dummy turns 180 deg about its own X axis over
# 3 s: the real probe turns 180 deg about its own X axis (the axis of symmetry), whatever
# the X-angle offset (eqs 17-18, the twin's sign: the probe follows the dummy).
name: fig11_mixed
description: Mixed method, Y/Z synchronised, X 40 deg off; a 180 deg dummy turn about X turns the probe about its own X.
seed: 1
duration: 6.5
initial: q_init_homed_enabled
master:
  orientation_method: mixed
  hand:
    - {t: 0, position_mm: [0, 0, 0], euler_deg: [40, 90, 90], pedal: false}
    - {t: 1, pedal: true}
    - {t: 1.5}
    - {t: 4.5, euler_deg: [220, 90, 90]}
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
