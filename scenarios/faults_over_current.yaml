# Arm manager (issue 6), monitoring: an over-current trip. The drive of joint 2 trips on over-current at t = 0.5 s.
# The PC reads the flag in the next tick.
# Acceptance: Failure with drives off and brakes on within 2 ms of the fault, the fault
# column naming it (over_current:j2), and the arm stays in Failure.
name: faults_over_current
description: "Monitoring: an over-current trip at t = 0.5 s in Hold Pose; Failure, drives off, brakes on, over_current:j2."
seed: 1
duration: 1
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0.5, event: fault, type: over_current, joint: 2}
expect:
  - name: no fault before the injection
    signal: fault
    stat: always
    to: 0.5
    equals: ""
  - name: "over_current:j2 reported within 2 ms of the injection"
    signal: fault
    equals: "over_current:j2"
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
  - name: "the fault stays latched as over_current:j2"
    signal: fault
    equals: "over_current:j2"
    stat: stays
  - name: drives stay off
    signal: drives
    below: 0.5
    stat: stays
    from: 0.5
