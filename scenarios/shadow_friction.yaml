# Issue 18, the shadow twin: shadow_nominal.yaml (free-space reference sweeps in Remote
# Examination from Hold Pose at q_init) with one `world` event, which the PC side and the
# shadow never see (docs/scenarios.md, Timeline).
# One hidden difference: at t = 2.2 s the plant's friction of joint 1 (its dry friction and
# its viscous damping, models/remedi_scene.xml) doubles - a failing harmonic drive. The y
# sweeps (2.5 s to 12.5 s) move joint 1 the most; the board's friction compensation keeps
# the nominal model, so joint 1 needs more torque (tau1) to follow.
name: shadow_friction
description: "Shadow twin: joint 1 friction (dry and viscous) doubles at t = 2.2 s; the y sweeps move joint 1 for 10 s after it."
seed: 1
duration: 17
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}       # tare at rest (HoldPose at 0.1 s)
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 1, event: reference, offset_mm: [0, 0, 40], duration: 1}
  - {t: 2.2, event: world, type: friction, joint: 1, scale: 2}   # hidden: joint 1 friction x2
  - {t: 2.5, event: reference, offset_mm: [0, 100, 0], duration: 2.5}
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
