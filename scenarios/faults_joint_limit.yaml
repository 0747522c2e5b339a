# Arm manager (issue 6), monitoring: a joint beyond its limit. Joint 2 starts 0.5 deg inside
# its +120 deg limit, in Hold Pose, with its drive giving no torque (firmware override: its
# velocity loop off); at t = 0.5 s the board's gravity and friction compensation are switched
# off, so gravity (9 N m at this pose) pushes joint 2 into its mechanical stop.
# The plant's stops (the MJCF joint ranges) are exactly the URDF limits, and monitoring
# allows joint_limit_margin = 2 deg beyond them: no motion can reach that, only a mis-homed
# encoder could (reported to the lead). So this scenario lowers the margin to 0.1 mrad
# (controller override): the soft stop lets joint 2 sink 0.2 mrad into it, which trips the
# check; the reaction is then within 2 ms of the detection.
name: faults_joint_limit
description: "Monitoring: joint 2 pushed by gravity into its stop (margin lowered to 0.1 mrad); joint_limit:j2, Failure, drives off, brakes on."
seed: 1
duration: 1
initial:
  condition: q_init_homed_enabled    # Active.HoldPose
  q_deg: [-16, 119.5, 11, -52, 4, -57, -98]
firmware:
  kp_velocity: {2: 0}
  ki_velocity: {2: 0}
controller:
  monitoring: {joint_limit_margin: 0.0001}   # [rad]
timeline:
  - {t: 0.5, event: features, gravity_compensation: false, friction_compensation: false}
expect:
  - name: no fault before gravity takes over
    signal: fault
    stat: always
    to: 0.5
    equals: ""
  - name: joint_limit:j2 reported within 0.3 s
    signal: fault
    equals: "joint_limit:j2"
    stat: latency
    since: 0.5
    within: 0.3
  - name: joint 2 beyond +120 deg when it is reported
    signal: q2
    above_deg: 120
    stat: latency
    since: {signal: fault, equals: "joint_limit:j2"}
    within: 0
  - name: Failure within 2 ms of the detection
    signal: state
    equals: Failure
    stat: latency
    since: {signal: fault, equals: "joint_limit:j2"}
    within: 0.002
  - name: drives off within 2 ms of the detection
    signal: drives
    below: 0.5
    stat: latency
    since: {signal: fault, equals: "joint_limit:j2"}
    within: 0.002
  - name: brakes on within 2 ms of the detection
    signal: brakes
    above: 0.5
    stat: latency
    since: {signal: fault, equals: "joint_limit:j2"}
    within: 0.002
  - name: stays in Failure
    signal: state
    equals: Failure
    stat: stays
  - name: the fault stays latched as joint_limit:j2
    signal: fault
    equals: "joint_limit:j2"
    stat: stays
