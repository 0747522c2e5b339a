# Arm manager (issue 6): Hand Lead. From Hold Pose, HAND_LEAD (row 13); the assistant pushes
# the probe with 8 N along +y of S0 for 1 s; the F/T wrench becomes a demanded velocity
# (v = f / D outside a 2 N dead band, at most 0.1 m/s: models/controller.yaml hand_lead), so
# the probe moves along the push, about 10 cm; let go, it stops; HOLD (row 18) back to Hold
# Pose.
name: handlead
description: Hand Lead; an 8 N push along +y moves the probe along it; let go, it stops; HOLD.
seed: 1
duration: 3
initial: q_init_homed_enabled
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}     # tare at rest (HoldPose at 0.1 s)
  - {t: 0.2, event: rccs, command: HAND_LEAD}
  - {t: 0.5, event: push, force_N: [0, 8, 0], duration: 1}
  - {t: 2.5, event: rccs, command: HOLD}
expect:
  - name: Hold Pose, Hand Lead, Hold Pose
    signal: state
    stat: in_order
    equals: [Active.HoldPose, Active.HandLead, Active.HoldPose]
  - name: the probe moved along the push, more than 5 cm along +y (from 198.9 mm)
    signal: tip_y
    stat: at
    at: 1.6
    above_mm: 248.9
  - name: not along x (within 15 mm of 600 mm)
    signal: tip_x
    stat: at
    at: 1.6
    equals_mm: 600
    tolerance_mm: 15
  - name: not along z (within 15 mm of 77.9 mm)
    signal: tip_z
    stat: at
    at: 1.6
    equals_mm: 77.9
    tolerance_mm: 15
  - name: let go, it stops (tip_y within 2 mm of 298.7 mm from 1.7 s on, at most)
    signal: tip_y
    stat: max
    from: 1.7
    below_mm: 300.7
  - name: let go, it stops (at least)
    signal: tip_y
    stat: min
    from: 1.7
    above_mm: 296.7
  - name: no fault
    signal: fault
    stat: always
    equals: ""
  - name: ends in Hold Pose
    signal: state
    stat: reaches
    equals: Active.HoldPose
