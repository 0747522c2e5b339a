# An echocardiography window (issue 8): the probe on the chest (stiffer tissue than the
# abdomen: 10 N at 6 mm over the ribs, models/patient.yaml) pivots about the contact point.
# Starts in Hold Pose at the init pose (F/T tared), above the abdomen.
#   0.2 s    REMOTE_EXAMINATION, mixed method, the dummy's Y and Z angles on the probe's;
#   1 s      pedal; the dummy lifts 20 mm and moves 31 cm towards the head, over the
#            chest's apical window (tip over y = -0.11 m), in free space;
#   6-8 s    down to the skin; the doctor pushes to feel 4 N (8 N on the patient: feedback
#            scale 0.5);
#   10-22 s  pivoting: the probe tilts +-15 deg about its own Y axis and rocks 30 deg about
#            its own X, the tip staying on the contact point (the admittance rotates R_sd
#            about the tip P, eq 9);
#   23-25 s  lift off, pedal released; HOLD, PARKING, the arm secured, Rest Mode.
# Acceptance (tests/apps/test_cli_exam.cpp recomputes it): contact above 3 N from 9 to
# 22 s, never above 40 N, the tip within 3 mm of its place at 10 s while the probe tilts
# 15 deg, and Parking ends in Rest Mode. The phased array's image (issue 19): the heart
# fills at least 5 % of it all through the pivoting (29-40 % here).
name: cardiac_exam
description: Echocardiography window on the chest (stiffer tissue), pivoting about the contact point, then parking.
seed: 1
duration: 36
initial: q_init_homed_enabled
patient:
  imaging: {enabled: true, probe: phased}   # the cardiac phased array's image (issue 19)
master:
  orientation_method: mixed
  feedback: {scale: 0.5}
  hand:
    - {t: 0, position_mm: [0, 0, 0], euler_deg: [0, 90, 90], pedal: false}
    - {t: 1, pedal: true}
    - {t: 1.5}
    - {t: 2.5, position_mm: [0, 0, 20]}           # up, clear of the abdomen
    - {t: 5.5, position_mm: [-20, -310, 20]}      # over the chest
    - {t: 6}
    - {t: 8, position_mm: [-20, -310, -40]}       # down to the skin
    - {t: 10}
    - {t: 11.5, euler_deg: [0, 75, 90]}           # tilt +15 deg about the probe's Y
    - {t: 14.5, euler_deg: [0, 105, 90]}          # to -15 deg
    - {t: 16, euler_deg: [0, 90, 90]}
    - {t: 18, euler_deg: [30, 90, 90]}            # rock 30 deg about the probe's X
    - {t: 20, euler_deg: [0, 90, 90]}             # and back
    - {t: 22.5}
    - {t: 24.5, position_mm: [-20, -310, 40]}     # lift off
    - {t: 25, pedal: false}
  regulate_force: {target_N: 4, direction: [0, 0, -1], from_s: 8, until_s: 22}
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}     # tare at rest (Hold Pose at 0.1 s)
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 26, event: rccs, command: HOLD}
  - {t: 26.5, event: rccs, command: PARKING}
  - {t: 35, event: input, arm_secured: true}
expect:
  - name: Remote Examination, Parking, Rest Mode
    signal: state
    stat: in_order
    equals: [Active.HoldPose, Active.RemoteExamination, Active.Parking, Active.RestMode]
  - name: ends in Rest Mode
    signal: state
    stat: reaches
    equals: Active.RestMode
  - name: on the chest above 3 N from 9 s to 22 s
    signal: "norm(fc)"
    stat: min
    from: 9
    to: 22
    above_N: 3
  - name: never above 40 N
    signal: "norm(fc)"
    stat: max
    below_N: 40
  - name: pivoting, the tip stays within 3 mm in y (from -110 mm at 10 s)
    signal: tip_y
    stat: p2p
    from: 10
    to: 22
    below_mm: 3
  - name: lifted off before parking
    signal: "norm(fc)"
    stat: max
    from: 25.5
    below_N: 0.1
  - name: the heart in view while the probe pivots on the chest (10-22 s)
    signal: us_view_heart
    stat: min
    from: 10
    to: 22
    above: 0.05
  - name: no fault
    signal: fault
    stat: always
    equals: ""
