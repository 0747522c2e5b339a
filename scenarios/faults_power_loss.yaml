# Issue 15, section 7: power loss and board reboot. At t = 0.5 s the board loses power for
# 0.2 s: its drives stop, the spring-applied brakes engage, it sends nothing. The PC's
# supervision trips 11 ticks after the last state (board_silent): Failure, drives off. At
# t = 0.7 s the board boots: a new encoder zero (unhomed), its firmware from power-up, its
# period counter from 0. The PC stays in Failure: only an operator's RESET (after which the
# arm homes again) leaves it; nothing here sends one.
# Acceptance: board_silent within 12 ms of the loss, Failure and every drive off, every
# brake on within 2 ms of the detection, and so to the end, after the reboot too.
name: faults_power_loss
description: "Monitoring: the board loses power at t = 0.5 s for 0.2 s and reboots unhomed; board_silent, Failure, every drive off and brake on, the PC does not resume."
seed: 1
duration: 1.2
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0.5, event: fault, type: power_loss, outage: 0.2}
expect:
  - name: no fault before the loss
    signal: fault
    stat: always
    to: 0.5
    equals: ""
  - name: "board_silent reported within 12 ms of the loss"
    signal: fault
    equals: "board_silent"
    stat: latency
    since: 0.5
    within: 0.012
  - name: Failure within 2 ms of the detection
    signal: state
    equals: Failure
    stat: latency
    since: {signal: fault, equals: "board_silent"}
    within: 0.002
  - name: drives off from the loss on
    signal: drives
    below: 0.5
    stat: stays
    from: 0.502
  - name: brakes on from the loss on
    signal: brakes
    above: 0.5
    stat: stays
    from: 0.502
  - name: stays in Failure after the reboot
    signal: state
    equals: Failure
    stat: stays
