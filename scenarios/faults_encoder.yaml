# Arm manager (issue 6), monitoring: an encoder fault (frozen counter). The encoder interface of joint 5 freezes at t = 0.5 s and reports an error.
# The PC reads the encoder fault flag in the next tick.
# Acceptance: Failure with drives off and brakes on within 2 ms of the fault, the fault
# column naming it (encoder_fault:j5), and the arm stays in Failure.
name: faults_encoder
description: "Monitoring: an encoder fault (frozen counter) at t = 0.5 s in Hold Pose; Failure, drives off, brakes on, encoder_fault:j5."
seed: 1
duration: 1
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0.5, event: fault, type: encoder_frozen, joint: 5}
expect:
  - name: no fault before the injection
    signal: fault
    stat: always
    to: 0.5
    equals: ""
  - name: "encoder_fault:j5 reported within 2 ms of the injection"
    signal: fault
    equals: "encoder_fault:j5"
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
  - name: "the fault stays latched as encoder_fault:j5"
    signal: fault
    equals: "encoder_fault:j5"
    stat: stays
  - name: drives stay off
    signal: drives
    below: 0.5
    stat: stays
    from: 0.5
