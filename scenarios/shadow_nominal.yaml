# Issue 18, the shadow twin: the nominal run its example scenarios share. The arm manager
# takes the arm from Hold Pose at q_init (homed, enabled) into Remote Examination and moves
# the probe in free space: 4 cm up, a sweep of +-10 cm along y of S0 (mostly joint 1) and
# back, then +-6 cm along x (joints 2-4). No world event: the shadow calibrates its
# thresholds on this run (residuals of a model that is right). shadow_payload.yaml,
# shadow_friction.yaml, shadow_encoder_slip.yaml and shadow_collision.yaml are this run with
# one hidden difference each (a `world` event, docs/scenarios.md).
name: shadow_nominal
description: "Shadow twin, nominal: free-space reference sweeps in Remote Examination, no world event."
seed: 1
duration: 17
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}       # tare at rest (HoldPose at 0.1 s)
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 1, event: reference, offset_mm: [0, 0, 40], duration: 1}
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
