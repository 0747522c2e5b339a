# Arm manager, monitoring: a task-space following error. In Remote Examination the doctor
# drives x_d 60 cm straight up from the init pose in 2 s, out of the arm's reach with the
# probe kept pointing down: the wrist (joint 6) reaches its limit (-120 deg) and the elbow
# (joint 4) stretches out (q4 -> 0), and the IK gives up position: the admittance's x_sd
# keeps going while the tip stays behind, about 7 cm away and 3.5 cm below it. Every joint
# tracks its own q_sd, so the following error stays quiet; the task-space check
# (monitoring.task_space_error_limit 20 mm for longer than task_space_error_time 0.1 s,
# models/controller.yaml) reports task_space_error about 0.1 s after |tip - x_sd| passed
# 20 mm, and the arm goes to Failure: drives off, brakes on.
name: ik_limit
description: "Monitoring: x_d driven 60 cm up, out of reach (wrist at its limit, elbow stretched); task_space_error, Failure, drives off, brakes on."
seed: 1
duration: 3.5
initial: q_init_homed_enabled        # Active.HoldPose at q_init
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 0.5, event: reference, offset_mm: [0, 0, 600], duration: 2}
expect:
  - name: no fault while the tip can follow (the first 1.5 s of the motion)
    signal: fault
    stat: always
    to: 2.0
    equals: ""
  - name: the tip does fall behind x_sd by more than 20 mm
    signal: "distance(tip, sd)"
    stat: max
    from: 2.0
    to: 2.15                         # x_sd is nan before Remote Examination and in Failure
    above_mm: 20
  - name: task_space_error reported within 0.12 s of |tip - x_sd| passing 20 mm
    signal: fault
    equals: task_space_error
    stat: latency
    since: {signal: "distance(tip, sd)", above_mm: 20}
    within: 0.12
  - name: Remote Examination, then Failure
    signal: state
    stat: in_order
    equals: [Active.RemoteExamination, Failure]
  - name: Failure within 2 ms of the detection
    signal: state
    equals: Failure
    stat: latency
    since: {signal: fault, equals: task_space_error}
    within: 0.002
  - name: drives off within 2 ms of the detection
    signal: drives
    below: 0.5
    stat: latency
    since: {signal: fault, equals: task_space_error}
    within: 0.002
  - name: brakes on within 2 ms of the detection
    signal: brakes
    above: 0.5
    stat: latency
    since: {signal: fault, equals: task_space_error}
    within: 0.002
  - name: stays in Failure
    signal: state
    equals: Failure
    stat: stays
  - name: the fault stays latched as task_space_error
    signal: fault
    equals: task_space_error
    stat: stays
