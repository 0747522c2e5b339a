# Joint level: the arm holds q_init with the drives on for 10 s. The board's cascade with
# gravity and friction compensation keeps every joint within 0.2 mrad of its reference
# once the first second's settling is over (the joint-level issue's acceptance).
name: joint_hold
description: Drives enabled at q_init, holding the pose for 10 s.
seed: 1
pc_side: joint_level            # the joint-level bench mode: joint events straight to the board
duration: 10
initial: q_init_homed_enabled
expect:
  - name: following error below 0.2 mrad on every joint after 1 s
    signal: following_error
    joints: all
    stat: max_abs
    from: 1.0
    below_mrad: 0.2
  - name: drives enabled from the first period on
    signal: drives
    stat: min
    from: 0.001
    above: 0.5
  - name: brakes released from the first period on
    signal: brakes
    stat: max
    from: 0.001
    below: 0.5
  - name: the probe tip ends where it started, 77.88 mm above S0, within 0.1 mm
    signal: tip_z
    stat: final
    equals_mm: 77.88
    tolerance_mm: 0.1
