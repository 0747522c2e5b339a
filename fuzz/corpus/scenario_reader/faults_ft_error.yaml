# Arm manager (issue 6), monitoring: an F/T sensor error. The F/T sensor sets its own error status bit at t = 0.5 s.
# The F/T processing flags it in the next tick.
# Acceptance: Failure with drives off and brakes on within 2 ms of the fault, the fault
# column naming it (ft_sensor_error), and the arm stays in Failure.
name: faults_ft_error
description: "Monitoring: an F/T sensor error at t = 0.5 s in Hold Pose; Failure, drives off, brakes on, ft_sensor_error."
seed: 1
duration: 1
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0.5, event: fault, type: ft_error}
expect:
  - name: no fault before the injection
    signal: fault
    stat: always
    to: 0.5
    equals: ""
  - name: "ft_sensor_error reported within 2 ms of the injection"
    signal: fault
    equals: "ft_sensor_error"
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
  - name: "the fault stays latched as ft_sensor_error"
    signal: fault
    equals: "ft_sensor_error"
    stat: stays
  - name: drives stay off
    signal: drives
    below: 0.5
    stat: stays
    from: 0.5
