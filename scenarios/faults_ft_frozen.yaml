# Arm manager (issue 6), monitoring: a frozen F/T signal. The F/T electronics stop delivering new samples at t = 0.5 s (counter and values stuck).
# A frozen signal is one unchanged for frozen_ticks = 20 ticks (models/controller.yaml), so
# it is detected 20-21 ms after it froze; the reaction is then within 2 ms of the detection.
# Acceptance: Failure with drives off and brakes on within 2 ms of the fault, the fault
# column naming it (ft_frozen), and the arm stays in Failure.
name: faults_ft_frozen
description: "Monitoring: a frozen F/T signal at t = 0.5 s in Hold Pose; Failure, drives off, brakes on, ft_frozen."
seed: 1
duration: 1
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0.5, event: fault, type: ft_frozen}
expect:
  - name: no fault before the injection
    signal: fault
    stat: always
    to: 0.5
    equals: ""
  - name: "ft_frozen reported within 21 ms of the injection"
    signal: fault
    equals: "ft_frozen"
    stat: latency
    since: 0.5
    within: 0.021
  - name: Failure within 2 ms of the detection
    signal: state
    equals: Failure
    stat: latency
    since: {signal: fault, equals: "ft_frozen"}
    within: 0.002
  - name: drives off within 2 ms of the detection
    signal: drives
    below: 0.5
    stat: latency
    since: {signal: fault, equals: "ft_frozen"}
    within: 0.002
  - name: brakes on within 2 ms of the detection
    signal: brakes
    above: 0.5
    stat: latency
    since: {signal: fault, equals: "ft_frozen"}
    within: 0.002
  - name: stays in Failure
    signal: state
    equals: Failure
    stat: stays
  - name: "the fault stays latched as ft_frozen"
    signal: fault
    equals: "ft_frozen"
    stat: stays
  - name: drives stay off
    signal: drives
    below: 0.5
    stat: stays
    from: 0.5
