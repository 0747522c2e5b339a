# Teleoperation (issue 12): what the dummy renders when the slave is not coupled. The probe is
# on the abdomen, the doctor pushing to feel 6 N over a wave channel (50 ms each way, up to
# 5 ms jitter). At 3.5 s the doctor clutches (pedal up) and presses again at 4 s; at 5 s the
# central system sends HAND_LEAD, which Remote Examination refuses (docs/decision-maker.md
# row 28: counted, in log.csv's rccs_refused and summary.json's "rccs"); at 6 s it sends
# FAILURE with the pedal still down: drives off and brakes on, and the stop's jolt shows on
# the F/T (the raw sample hits the sensor's 200 N range for a tick; the processed f swings
# against the contact for ~10 ms). The contact is light (2-3 N: the wave's damper b = 40
# N s/m slows the approach).
# Acceptance: the force on the dummy (fm) is exactly 0 once the slave has been uncoupled for
# longer than the channel's latency + jitter (+ 2 ticks: the flag leaves with the next slave
# message, and the master end runs first in a tick): the released pedal reaches the slave by
# 3.555 s, so from 3.612 s until the new press reaches it (4.05 s); and from 6.058 s (the
# slave uncoupled at 6.001 s) to the end. The refused command is counted once.
# tests/apps/test_cli_teleop.cpp recomputes this from log.csv at every tick.
name: teleop_failure_feedback
description: The dummy renders nothing while the slave is decoupled, after a Failure included.
seed: 1
duration: 7
initial: q_init_homed_enabled
master:
  channel: {mode: wave, latency_ms: 50, jitter_ms: 5, wave_impedance_Ns_m: 40}
  hand:
    - {t: 0, position_mm: [0, 0, 0], euler_deg: [0, 0, 0], pedal: false}
    - {t: 0.5, pedal: true}
    - {t: 1.0}
    - {t: 2.5, position_mm: [0, 0, -45]}
    - {t: 3.5, pedal: false}
    - {t: 4.0, pedal: true}
  regulate_force: {target_N: 6, from_s: 2.5, until_s: 3.5, motor_lag_s: 0.1}
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 5, event: rccs, command: HAND_LEAD}
  - {t: 6, event: rccs, command: FAILURE}
expect:
  - name: in contact before the clutch
    signal: "norm(fc)"
    stat: min
    from: 3.3
    to: 3.5
    above_N: 1.5
  # The mean: the regulating hand's ripple dips the rendered force below 1 N for a few ms at
  # some seeds (min 0.57-1.95 N over seeds 1-8, mean 2.37-2.39 N).
  - name: the dummy renders the contact before the clutch
    signal: "norm(fm)"
    stat: mean
    from: 3.3
    to: 3.5
    above_N: 1.5
  - name: nothing on the dummy while clutched, after latency + jitter
    signal: "norm(fm)"
    stat: max
    from: 3.612
    to: 4.05
    equals_N: 0
  - name: nothing on the dummy after the Failure, after latency + jitter
    signal: "norm(fm)"
    stat: max
    from: 6.058
    equals_N: 0
  - name: HAND_LEAD refused in Remote Examination, counted in the log
    signal: rccs_refused
    stat: at
    at: 5
    equals: 1
  - name: one refused command in summary.json
    summary: rccs.refused
    equals: 1
  - name: the Failure
    signal: state
    equals: Failure
    stat: stays
  - name: never above 40 N
    signal: "norm(fc)"
    stat: max
    below_N: 40
