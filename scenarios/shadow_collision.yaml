# Issue 18, the shadow twin: shadow_nominal.yaml (free-space reference sweeps in Remote
# Examination from Hold Pose at q_init) with one `world` event, which the PC side and the
# shadow never see (docs/scenarios.md, Timeline).
# One hidden difference: at t = 2 s a rigid sphere (r = 30 mm) appears at (445, 100, 505) mm
# in S0, in the path of the elbow: link 4 (the MJCF body link4, its joint cylinder) hits it
# during the -y sweep from 5.5 s, at about 8 s, at a few cm/s. The PC side is not told; what
# it does after the hit is its own business (at seed 1: monitoring's task_space_error,
# Failure at 8.511 s). Nothing touches the probe (indent and fc stay 0), and the F/T reads
# below 40 N up to the Failure; when the brakes then stop the arm the F/T reading peaks at
# ~300 N for a few ms (the brakes' stiff damping, the PC side's reaction, not the obstacle).
name: shadow_collision
description: "Shadow twin: a rigid sphere appears at t = 2 s where the elbow (link 4) hits it during the -y sweep (about t = 8 s)."
seed: 1
duration: 17
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}       # tare at rest (HoldPose at 0.1 s)
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 1, event: reference, offset_mm: [0, 0, 40], duration: 1}
  - {t: 2, event: world, type: obstacle, link: 4, shape: sphere, position_mm: [445, 100, 505], radius_mm: 30}   # hidden: in the elbow's way
  - {t: 2.5, event: reference, offset_mm: [0, 100, 0], duration: 2.5}
  - {t: 5.5, event: reference, offset_mm: [0, -200, 0], duration: 4}
  - {t: 10, event: reference, offset_mm: [0, 100, 0], duration: 2.5}
  - {t: 13, event: reference, offset_mm: [60, 0, 0], duration: 1.5}
  - {t: 15, event: reference, offset_mm: [-60, 0, 0], duration: 1.5}
expect:
  - name: in Remote Examination until the sweep toward the obstacle
    signal: state
    equals: Active.RemoteExamination
    stat: always
    from: 0.2
    to: 7
  - name: the F/T force stays below 40 N through the hit, up to the PC side's Failure
    signal: norm(ftraw)
    stat: max_abs
    to: 8.5
    below_N: 40
  - name: no force on the probe from the patient (the obstacle hits the elbow, not the probe)
    signal: norm(fc)
    stat: max_abs
    below_N: 0.001
  - name: the probe stays in free space (no indentation)
    signal: indent
    stat: max_abs
    below_mm: 0.0001
