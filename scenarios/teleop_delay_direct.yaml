# Teleoperation (issue 7): a contact task over a 100 ms one-way delay (+ up to 5 ms jitter,
# which reorders about 40 % of the 1 kHz messages), channel mode: direct. The twin
# teleop_delay_wave.yaml is the same run in the other mode.
# The doctor presses the pedal at 0.5 s, lowers the dummy 45 mm over 1.5 s (the tip stops
# about 4 mm above the skin), then pushes to feel 6 N: a firm hand, modelled by
# regulate_force (a PI on the felt force, k_p = 1 mm/N, k_i = 20 mm/(N s), 0.1 s motor lag).
# Through the direct channel that hand sees the contact force 200 ms late (round trip) and
# the loop limit-cycles: ~11 N peak to peak, the dummy swinging ~35 mm, the device's 10 N
# clamp saturating. With wave variables (b = 80 N s/m) the same hand settles: the force
# stays within ~1 N of 6 N, and the tip moves only with the breathing (4 mm).
# Numbers in summary.json "teleop" over metrics_window_s, split in halves (a growing
# oscillation has the larger peak-to-peak in the second); tests/apps/test_cli_teleop.cpp
# recomputes them from log.csv.
name: teleop_delay_direct
description: Contact task over a 100 ms delay, direct channel, a firm force-regulating hand.
seed: 1
duration: 12
initial: q_init_homed_enabled
master:
  orientation_method: incremental
  channel: {mode: direct, latency_ms: 100, jitter_ms: 5, wave_impedance_Ns_m: 80}
  hand:
    - {t: 0, position_mm: [0, 0, 0], euler_deg: [0, 0, 0], pedal: false}
    - {t: 0.5, pedal: true}
    - {t: 1.0}
    - {t: 2.5, position_mm: [0, 0, -45]}
  regulate_force:
    target_N: 6
    direction: [0, 0, -1]
    from_s: 2.5
    kp_m_per_N: 0.001
    ki_m_per_Ns: 0.02
    motor_lag_s: 0.1
  metrics_window_s: [5, 12]
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
expect:
  - name: coupled once the press has crossed the channel
    signal: coupled
    stat: min
    from: 0.7
    above: 0.5
  - name: never above 40 N
    signal: "norm(fc)"
    stat: max
    below_N: 40
  - name: no fault
    signal: fault
    stat: always
    equals: ""
  - name: the direct channel degrades, force swinging more than 6 N peak to peak in the last 3.5 s
    signal: "norm(fc)"
    stat: p2p
    from: 8.5
    above_N: 6
