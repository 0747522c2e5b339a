# Arm manager (issue 6), monitoring: a drive fault. The drive of joint 3 reports a fault at t = 0.5 s (the simulated board sets its
# fault flag and disables that drive).
# The PC reads the flag in the next tick (the one-tick delay of the seam).
# Acceptance: Failure with drives off and brakes on within 2 ms of the fault, the fault
# column naming it (drive_fault:j3), and the arm stays in Failure.
name: faults_drive
description: "Monitoring: a drive fault at t = 0.5 s in Hold Pose; Failure, drives off, brakes on, drive_fault:j3."
seed: 1
duration: 1
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0.5, event: fault, type: drive, joint: 3}
expect:
  - name: no fault before the injection
    signal: fault
    stat: always
    to: 0.5
    equals: ""
  - name: "drive_fault:j3 reported within 2 ms of the injection"
    signal: fault
    equals: "drive_fault:j3"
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
  - name: "the fault stays latched as drive_fault:j3"
    signal: fault
    equals: "drive_fault:j3"
    stat: stays
  - name: drives stay off
    signal: drives
    below: 0.5
    stat: stays
    from: 0.5
