# The 40 N cap on curved skin (issue 12): the doctor drives x_d deep into the FLANK of the
# abdomen, with breathing (models/patient.yaml: 4 mm at 0.25 Hz). From the init pose (tip
# 4.9 cm above the top of the abdomen) the reference moves 11 cm towards the robot (-x of S0)
# in free space, over the flank (x = 0.49 m), then 20 cm in and 28 cm down in 1 s. The probe
# meets the flank's slope (x ~ 0.55 m, z ~ -0.015 m, tilted ~40 deg) and x_d ends 23 cm past
# the skin there, near the far side of the body. The cap (docs/task-space.md) rate-limits
# the shaped reference in every direction but straight back and bounds the whole lead in
# contact, the push first, so the probe presses at F_cap = 22 N where it touched and does not
# slide down the flank; the ground-truth contact force never exceeds 40 N (breathing on).
# Before the fix (lead bounded only along the push, 35 N): such references drove the probe
# down the flank, the wrist landed on the patient, contact_force tripped at ~42 N and the
# braked arm kept the patient above 40 N (the issue's reproduction is in
# tests/apps/test_cli_force_bound.cpp).
name: overpush_deep
description: x_d driven 23 cm past the skin on the flank of the abdomen, breathing; |fc| stays below 40 N.
seed: 1
duration: 12
initial: q_init_homed_enabled
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 0.5, event: reference, offset_mm: [-110, 0, 0], duration: 1}
  - {t: 2, event: reference, offset_mm: [200, 0, -280], duration: 1}
expect:
  - name: the ground-truth contact force never exceeds 40 N
    signal: norm(fc)
    stat: max
    below_N: 40
  - name: the probe does press (above 18 N in the last 4 s; F_cap 22 N)
    signal: norm(fc)
    stat: min
    from: 8
    above_N: 18
  - name: at the cap it does not slide (tip_z within 3 cm of -0.015 m in the last 8 s)
    signal: tip_z
    stat: min
    from: 4
    above_mm: -45
  - name: x_d really is far below the skin (ref_z at the end)
    signal: ref_z
    stat: final
    below_mm: -150
  - name: no fault (the monitor's 40 N is never crossed either)
    signal: fault
    stat: always
    equals: ""
