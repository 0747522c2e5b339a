# Arm manager (issue 6): power on through to Hold Pose. The arm rests in its parking support
# (q_park, models/arm_params.yaml), unhomed, locked (ArmSecured); the decision maker is in
# Startup. The RCCS sends STARTUP: WaitForArmUnsecure (row 5). The assistant unlocks the arm:
# Homing (row 9), slowly (0.05 rad/s) towards the home switches 3 deg away; every joint
# homed: GoToInitPose (row 11), a synchronised joint trajectory to q_init; at the goal:
# HoldPose (row 12), where the F/T is tared.
name: startup_to_hold
description: Power on at the parking support, STARTUP, the assistant unlocks, homing, init pose, Hold Pose.
seed: 1
duration: 8
initial: power_off                  # at q_park, not homed, drives off, brakes on; Startup
timeline:
  - {t: 0, event: input, arm_secured: true}          # locked in the parking support
  - {t: 0.1, event: rccs, command: STARTUP}
  - {t: 0.5, event: input, arm_secured: false}       # the assistant unlocks the arm
expect:
  - name: Startup, WaitForArmUnsecure, Homing, GoToInitPose, HoldPose in that order
    signal: state
    stat: in_order
    equals: [Startup, Active.WaitForArmUnsecure, Active.Homing, Active.GoToInitPose, Active.HoldPose]
  - name: ends in Hold Pose
    signal: state
    stat: reaches
    equals: Active.HoldPose
  - name: Homing only once the arm is unlocked
    signal: state
    equals: Active.Homing
    stat: enters_only_when
    when: {signal: arm_secured, equals: 0}
  - name: drives off until STARTUP's homing
    signal: drives
    stat: max
    to: 0.5
    below: 0.5
  - name: at q_init at the end (joint 4 within 0.2 deg of -52 deg)
    signal: q4
    stat: final
    equals_deg: -52
    tolerance_deg: 0.2
  - name: the F/T tared at the end of GoToInitPose (|f| below 0.5 N in Hold Pose)
    signal: norm(f)
    stat: max
    from: 7
    below_N: 0.5
  - name: no fault
    signal: fault
    stat: always
    equals: ""
