# Issue 18, the shadow twin: shadow_nominal.yaml (free-space reference sweeps in Remote
# Examination from Hold Pose at q_init) with one `world` event, which the PC side and the
# shadow never see (docs/scenarios.md, Timeline).
# One hidden difference: at t = 2.2 s, at rest in free space (the sweeps follow from 2.5 s),
# an extra 0.5 kg is rigidly attached to the probe, 60 mm along its axis from the F/T face
# (F/T frame). The F/T sensor weighs it: its force reading grows by 0.5 kg x g = 4.9 N along
# gravity (rotated into the sensor frame); the PC side is not told (its tool model stays).
name: shadow_payload
description: "Shadow twin: a 0.5 kg payload appears on the probe at t = 2.2 s (at rest, free space; the sweeps follow)."
seed: 1
duration: 17
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}       # tare at rest (HoldPose at 0.1 s)
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 1, event: reference, offset_mm: [0, 0, 40], duration: 1}
  - {t: 2.2, event: world, type: payload, mass_kg: 0.5, com_mm: [0, 0, 60]}   # hidden: 0.5 kg on the probe, at rest in free space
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
