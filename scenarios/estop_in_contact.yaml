# Arm manager (issue 6): the emergency button while the probe presses on the abdomen. As in
# press_abdomen.yaml the probe presses about 9 N; at t = 4 s the button is pressed (the
# board reads it in the same 1 ms period and its hard-wired interlock cuts the drives; the
# PC reads it one tick later). Failure within 2 ms of the button (from the estop column
# going 1), drives 0 and brakes 1, and never leaves Failure by itself: releasing the
# button at 4.5 s changes nothing (only RESET leaves Failure, row 27). The brakes' jolt is
# not a contact force: the F/T processing holds h_s while they engage (ft.brake_hold_s,
# docs/task-space.md), so the processed F/T stays within 0.75 N of the true force: the
# value before the brakes, while the true friction on the skin shifts by up to 0.5 N as the
# sliding stops (tests/apps/test_cli_ft.cpp recomputes it from log.csv).
name: estop_in_contact
description: Emergency button while pressing the abdomen; Failure, drives off, brakes on within 2 ms.
seed: 1
duration: 5
initial: q_init_homed_enabled
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 0.5, event: reference, offset_mm: [0, 0, -80], duration: 2}
  - {t: 4, event: input, emergency_button: true}
  - {t: 4.5, event: input, emergency_button: false}
expect:
  - name: pressing on the abdomen (above 5 N) before the button
    signal: norm(fc)
    stat: min
    from: 3.5
    to: 4
    above_N: 5
  - name: the processed F/T within 0.75 N of the true force through the brakes' engagement
    signal: distance(f, fc)
    stat: max
    from: 3.9
    below_N: 0.75
  - name: no Failure before the button
    signal: state
    stat: never
    equals: Failure
    to: 4
  - name: Failure within 2 ms of the button
    signal: state
    equals: Failure
    stat: latency
    since: {signal: estop, above: 0.5}
    within: 0.002
  - name: drives 0 within 2 ms of the button
    signal: drives
    below: 0.5
    stat: latency
    since: {signal: estop, above: 0.5}
    within: 0.002
  - name: brakes 1 within 2 ms of the button
    signal: brakes
    above: 0.5
    stat: latency
    since: {signal: estop, above: 0.5}
    within: 0.002
  - name: drives stay off
    signal: drives
    below: 0.5
    stat: stays
    from: 4
  - name: never leaves Failure (also once the button is released)
    signal: state
    equals: Failure
    stat: stays
  - name: the fault column names the button
    signal: fault
    stat: reaches
    equals: emergency_button
