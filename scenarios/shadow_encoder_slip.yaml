# Issue 18, the shadow twin: shadow_nominal.yaml (free-space reference sweeps in Remote
# Examination from Hold Pose at q_init) with one `world` event, which the PC side and the
# shadow never see (docs/scenarios.md, Timeline).
# One hidden difference: at t = 3 s the encoder of joint 5 slips by 8 counts (gear 100 x 4 x
# 500 lines per turn: 8 / 31831 counts/rad = 0.251 mrad). The arm does not move at that
# instant; q5 (the encoder) is off by that much from the joint's true angle from then on, and
# the controller, which believes it, moves the arm by that much to hold the reference.
name: shadow_encoder_slip
description: "Shadow twin: joint 5 encoder slips by 8 counts at t = 3 s (0.25 mrad); the arm does not move at that instant."
seed: 1
duration: 17
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}       # tare at rest (HoldPose at 0.1 s)
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 1, event: reference, offset_mm: [0, 0, 40], duration: 1}
  - {t: 2.5, event: reference, offset_mm: [0, 100, 0], duration: 2.5}
  - {t: 3, event: world, type: encoder_slip, joint: 5, counts: 8}   # hidden: joint 5 encoder slips 8 counts
  - {t: 5.5, event: reference, offset_mm: [0, -200, 0], duration: 4}
  - {t: 10, event: reference, offset_mm: [0, 100, 0], duration: 2.5}
  - {t: 13, event: reference, offset_mm: [60, 0, 0], duration: 1.5}
  - {t: 15, event: reference, offset_mm: [-60, 0, 0], duration: 1.5}
expect:
  - name: in Remote Examination from 0.2 s to the end
    signal: state
    equals: Active.RemoteExamination
    stat: always
    from: 0.2
  - name: no fault
    signal: fault
    stat: always
    equals: ""
  - name: the probe stays in free space (no indentation)
    signal: indent
    stat: max_abs
    below_mm: 0.0001
