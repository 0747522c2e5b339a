# Issue 15, section 7: a haptic device fault on the doctor's side. The contact of
# scenarios/teleop_link_loss.yaml (the doctor pushes the probe on the abdomen to feel 6 N,
# over a 20 ms link); at t = 4 s the dummy probe's position encoder jumps by 40 mm along
# x (M0): from then on the device reports x_m 40 mm away from the hand, which did not move.
# Followed, that sample would drag the probe 40 mm across the patient's skin within a few
# ticks. The PC sees the sample 20 ms later: x_m stepped 40 mm in the 1 ms between two
# master messages, beyond what a hand can do (max(5 mm, 2 m/s x the senders' time between
# the samples)); monitoring reports haptic_jump in that tick, before the setpoint's new
# reference is tracked, and the arm goes to Failure: drives off, brakes on, where the probe
# is (docs/decision-maker.md, haptic_jump).
# Acceptance: haptic_jump within 25 ms of the jump (the link's 20 ms + a tick), Failure and
# every drive off, every brake on within 2 ms of the detection; the tip stays where it was
# (tests/apps/test_cli_faults.cpp compares the logged tip with the logged x_m).
name: faults_haptic_jump
description: "Monitoring: in contact under teleoperation, the haptic device's encoder jumps 40 mm: haptic_jump, Failure, every drive off and brake on; the tip does not follow."
seed: 1
duration: 4.5
initial: q_init_homed_enabled
master:
  channel: {mode: direct, latency_ms: 20}
  hand:
    - {t: 0, position_mm: [0, 0, 0], euler_deg: [0, 0, 0], pedal: false}
    - {t: 0.5, pedal: true}
    - {t: 1.0}
    - {t: 2.5, position_mm: [0, 0, -45]}
  regulate_force: {target_N: 6, from_s: 2.5}
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 4, event: fault, type: haptic_jump, step_mm: [40, 0, 0]}
expect:
  - name: no fault before the jump
    signal: fault
    stat: always
    to: 4
    equals: ""
  - name: "haptic_jump within the link's 20 ms and a tick"
    signal: fault
    equals: haptic_jump
    stat: latency
    since: 4
    within: 0.025
  - name: Failure within one tick of the detection
    signal: state
    equals: Failure
    stat: latency
    since: {signal: fault, equals: haptic_jump}
    within: 0.001
  - name: drives off, brakes on within 2 ms of the detection
    signal: brakes
    above: 0.5
    stat: latency
    since: {signal: fault, equals: haptic_jump}
    within: 0.002
  - name: stays in Failure
    signal: state
    equals: Failure
    stat: stays
  - name: the tip does not follow the jump (x within 3 mm, breathing included)
    signal: tip_x
    stat: p2p
    from: 3.9
    to: 4.5
    below_mm: 3
