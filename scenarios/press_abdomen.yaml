# Task space (issue 5): the probe descends onto the abdomen and presses. In Remote
# Examination at the init pose (the tip 4.9 cm above the skin), x_d moves 8 cm straight down
# over 2 s (quintic) and is then held 3.1 cm below the skin for 3.5 s: the admittance settles
# where the tissue's force balances the virtual spring, f_s = -K (x_d - x_sd), about 9-10 N at
# 14 mm indentation (abdomen: 5443 d^1.5 N, models/patient.yaml).
# Breathing stays on (4 mm peak to peak at 0.25 Hz): the skin keeps moving the probe, which
# keeps the joints sliding. The equilibrium check below holds at seeds 1-20 (0.16-0.21 of
# its bound, tests/apps/test_cli_seeds.cpp); with the board's former friction relay it
# failed at 8 of 20 (up to 1.27). Acceptance (issue 5), in the last 0.5 s:
#   - |f_s + K (x_d - x_sd)| below 5 % of |f_s| + 0.2 N (recomputed row by row by
#     tests/apps/test_cli_arm.cpp; the log has every term),
#   - the processed F/T (f_x..f_z) within 0.5 N of the plant's ground truth (fc_x..fc_z),
#   - a steady contact of 5-20 N.
name: press_abdomen
description: x_d held 3 cm below the skin of the abdomen for 3.5 s; steady contact 5-20 N, breathing on.
seed: 1
duration: 6
initial: q_init_homed_enabled
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}       # tare at rest (HoldPose at 0.1 s)
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 0.5, event: reference, offset_mm: [0, 0, -80], duration: 2}
expect:
  - name: in contact from 2.5 s on
    signal: indent
    stat: min
    from: 2.5
    above_mm: 5
  - name: steady contact above 5 N in the last 0.5 s
    signal: norm(fc)
    stat: min
    from: 5.5
    above_N: 5
  - name: steady contact below 20 N in the last 0.5 s
    signal: norm(fc)
    stat: max
    from: 5.5
    below_N: 20
  - name: the processed F/T within 0.5 N of the ground truth in the last 0.5 s
    signal: distance(f, fc)
    stat: max
    from: 5.5
    below_N: 0.5
  - name: never above 40 N
    signal: norm(fc)
    stat: max
    below_N: 40
  - name: no fault
    signal: fault
    stat: always
    equals: ""
