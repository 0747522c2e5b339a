# Arm manager (issue 6): Tool Change. From Hold Pose, TOOL_CHANGE (row 14): the arm holds; the
# assistant mounts a heavier probe (0.65 kg instead of 0.35, its centre of mass 90 mm from
# the F/T face instead of 70: the `tool` event changes the simulated probe and tells the
# controller, ArmController::setNextTool); TOOL_CHANGE_DONE (row 19): the new mass
# parameters apply and the F/T is re-tared. Then, in Remote Examination, the probe tilts 40
# deg about its own y axis: the F/T's weight compensation must now use the new tool, or the
# difference of the two weights shows up as a force (about 2 N at 40 deg; with
# `declare: false`, the controller not told, tests/apps/test_cli_arm.cpp shows it).
name: tool_change
description: TOOL_CHANGE, a heavier probe, TOOL_CHANGE_DONE; the processed F/T stays near zero when the probe tilts.
seed: 1
duration: 5
initial: q_init_homed_enabled
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}     # tare at rest (HoldPose at 0.1 s)
  - {t: 0.3, event: rccs, command: TOOL_CHANGE}
  - {t: 0.5, event: tool, mass_kg: 0.65, com_mm: [0, 0, 90]}
  - {t: 1, event: rccs, command: TOOL_CHANGE_DONE}
  - {t: 1.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 1.5, event: reference, rotation_deg: [0, 40, 0], duration: 1.5}
expect:
  - name: Hold Pose, Tool Change, Hold Pose, Remote Examination
    signal: state
    stat: in_order
    equals: [Active.HoldPose, Active.ToolChange, Active.HoldPose, Active.RemoteExamination]
  - name: the new tool shows while it is not yet declared (|f| above 2 N in Tool Change)
    signal: norm(f)
    stat: min
    from: 0.7
    to: 0.999
    above_N: 2
  - name: the processed F/T near zero in free space after the change and the tilt
    signal: norm(f)
    stat: max
    from: 3.5
    below_N: 0.5
  - name: the probe did tilt (tip_qw from 0.50 at q_init to about 0.30)
    signal: tip_qw
    stat: at
    at: 3.5
    below: 0.4
  - name: no fault
    signal: fault
    stat: always
    equals: ""
