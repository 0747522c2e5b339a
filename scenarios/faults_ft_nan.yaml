# Arm manager (issue 6), monitoring: a NaN from the F/T sensor. The F/T sample carries a NaN from t = 0.5 s on.
# The F/T processing flags it in the next tick (and holds h_s).
# Acceptance: Failure with drives off and brakes on within 2 ms of the fault, the fault
# column naming it (ft_not_finite), and the arm stays in Failure.
name: faults_ft_nan
description: "Monitoring: a NaN from the F/T sensor at t = 0.5 s in Hold Pose; Failure, drives off, brakes on, ft_not_finite."
seed: 1
duration: 1
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0.5, event: fault, type: ft_nan}
expect:
  - name: no fault before the injection
    signal: fault
    stat: always
    to: 0.5
    equals: ""
  - name: "ft_not_finite reported within 2 ms of the injection"
    signal: fault
    equals: "ft_not_finite"
    stat: latency
    since: 0.5
    within: 0.002
  - name: Failure within 2 ms of the injection
    signal: state
    equals: Failure
    stat: latency
    since: 0.5
    within: 0.002
  - name: drives off within 2 ms of the injection
    signal: drives
    below: 0.5
    stat: latency
    since: 0.5
    within: 0.002
  - name: brakes on within 2 ms of the injection
    signal: brakes
    above: 0.5
    stat: latency
    since: 0.5
    within: 0.002
  - name: stays in Failure
    signal: state
    equals: Failure
    stat: stays
  - name: "the fault stays latched as ft_not_finite"
    signal: fault
    equals: "ft_not_finite"
    stat: stays
  - name: drives stay off
    signal: drives
    below: 0.5
    stat: stays
    from: 0.5
