# Task space (issue 5): the rotational admittance's step response, eq (9), in free space. As
# admittance_step.yaml, but at t = 4 s the reference orientation R_d steps 10 deg about the
# probe's own y axis (y_P, along the transducer array). With M_o = 0.04 kg m^2,
# D_o = 1.3 N m s/rad, K_o = 10 N m/rad: w_n = 15.81 rad/s, zeta_o = 1.028 (just overdamped),
# so the angle of R_sd from its start is 10 deg (1 - e^(-zeta w_n t)(cosh w' t +
# zeta/sqrt(zeta^2-1) sinh w' t)), w' = w_n sqrt(zeta^2 - 1); tests/apps/test_cli_arm.cpp
# recomputes it row by row from the sd_q* columns (within 3 % of the step, 0.3 deg).
name: admittance_step_rotation
description: Free-space 10 deg step of R_d about the probe's y axis at t = 4 s; R_sd follows eq (9).
seed: 1
duration: 5.5
initial: q_init_homed_enabled
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 4, event: reference, rotation_deg: [0, 10, 0], duration: 0}
expect:
  - name: in Remote Examination from 0.2 s to the end
    signal: state
    equals: Active.RemoteExamination
    stat: always
    from: 0.2
  - name: the tip's position hardly moves (x_sd within 2 mm of 599.6 mm)
    signal: sd_x
    stat: max
    from: 4
    below_mm: 601.6
  - name: x_sd above 597.6 mm
    signal: sd_x
    stat: min
    from: 4
    above_mm: 597.6
  - name: the measured tip follows x_sd within 5 mm (the wrist joints lag the fast turn, 4.2 mm)
    signal: distance(tip, sd)
    stat: max
    from: 4
    below_mm: 5
  - name: no fault
    signal: fault
    stat: always
    equals: ""
