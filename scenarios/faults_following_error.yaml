# Arm manager (issue 6), monitoring: a following error. Joint 1's drive gives no torque: its
# firmware velocity loop is switched off (firmware override kp_velocity and ki_velocity of
# joint 1 = 0; only the friction relay acts, weaker than the gear's friction), as a drive
# that cannot move its joint would. The arm starts 10 deg away from q_init on joint 1, in
# Hold Pose; at t = 0.5 s GOTO_INIT_POSE plans a joint trajectory that joint 1 does not
# follow: when |q_sd - q_s| of joint 1 passes the monitoring limit (3 deg, the firmware's
# following_error_limit_deg: models/controller.yaml takes it over) the arm goes to Failure.
# The error builds up with the trajectory, so the detection comes about 0.44 s after the
# command; the reaction is then within 2 ms of the detection.
name: faults_following_error
description: "Monitoring: joint 1 cannot follow GoToInitPose (no drive torque); following_error:j1, Failure, drives off, brakes on."
seed: 1
duration: 1.2
initial:
  condition: q_init_homed_enabled    # Active.HoldPose
  q_deg: [-6, 19, 11, -52, 4, -57, -98]
firmware:
  kp_velocity: {1: 0}
  ki_velocity: {1: 0}
timeline:
  - {t: 0.5, event: rccs, command: GOTO_INIT_POSE}
expect:
  - name: no fault before the motion
    signal: fault
    stat: always
    to: 0.5
    equals: ""
  - name: Go To Init Pose, then Failure
    signal: state
    stat: in_order
    equals: [Active.HoldPose, Active.GoToInitPose, Failure]
  - name: following_error:j1 reported within 0.6 s of the command
    signal: fault
    equals: "following_error:j1"
    stat: latency
    since: 0.5
    within: 0.6
  - name: Failure within 2 ms of the detection
    signal: state
    equals: Failure
    stat: latency
    since: {signal: fault, equals: "following_error:j1"}
    within: 0.002
  - name: drives off within 2 ms of the detection
    signal: drives
    below: 0.5
    stat: latency
    since: {signal: fault, equals: "following_error:j1"}
    within: 0.002
  - name: brakes on within 2 ms of the detection
    signal: brakes
    above: 0.5
    stat: latency
    since: {signal: fault, equals: "following_error:j1"}
    within: 0.002
  - name: stays in Failure
    signal: state
    equals: Failure
    stat: stays
  - name: the fault stays latched as following_error:j1
    signal: fault
    equals: "following_error:j1"
    stat: stays
