# Arm manager (issue 6), monitoring: an implausible encoder jump. The count of joint 4 jumps by 2 deg at t = 0.5 s: a glitch no drive could produce
# in 1 ms (the limit is max(5 mrad, 3 x velocity limit x 1 ms) = 5 mrad).
# Monitoring compares each angle with the one of the tick before.
# Acceptance: Failure with drives off and brakes on within 2 ms of the fault, the fault
# column naming it (encoder_jump:j4), and the arm stays in Failure.
name: faults_encoder_jump
description: "Monitoring: an implausible encoder jump at t = 0.5 s in Hold Pose; Failure, drives off, brakes on, encoder_jump:j4."
seed: 1
duration: 1
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0.5, event: fault, type: encoder_jump, joint: 4, jump_deg: 2}
expect:
  - name: no fault before the injection
    signal: fault
    stat: always
    to: 0.5
    equals: ""
  - name: "encoder_jump:j4 reported within 2 ms of the injection"
    signal: fault
    equals: "encoder_jump:j4"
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
  - name: "the fault stays latched as encoder_jump:j4"
    signal: fault
    equals: "encoder_jump:j4"
    stat: stays
  - name: drives stay off
    signal: drives
    below: 0.5
    stat: stays
    from: 0.5
