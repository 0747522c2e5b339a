# Task space (issue 5): the doctor drives x_d 10 cm past the skin (15 cm down from the init
# pose, whose tip is 4.9 cm above the abdomen, in 1 s). The 40 N cap (docs/task-space.md)
# rate-limits x_d to 0.1 m/s (in every direction but straight back) and bounds its lead on
# x_sd to F_cap / K = 4.4 cm, so the contact settles at about F_cap = 22 N (the breathing
# budget, issue 12) and the plant's ground-truth contact force never exceeds 40 N.
name: overpush
description: x_d driven 10 cm past the skin of the abdomen; the ground-truth contact force stays below 40 N.
seed: 1
duration: 5
initial: q_init_homed_enabled
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 0.5, event: reference, offset_mm: [0, 0, -150], duration: 1}
expect:
  - name: the ground-truth contact force never exceeds 40 N
    signal: norm(fc)
    stat: max
    below_N: 40
  - name: the probe does press (above 18 N at the end; F_cap 22 N)
    signal: norm(fc)
    stat: final
    above_N: 18
  - name: x_d really is 10 cm below the skin (ref_z at the end, skin at about 0.03 m)
    signal: ref_z
    stat: final
    below_mm: -70
  - name: the monitor's 40 N is never crossed either (no fault)
    signal: fault
    stat: always
    equals: ""
