# Issue 15, section 7: two faults at once. At t = 0.5 s the drive of joint 5 reports a fault
# and the F/T starts delivering NaN, in the same period. Monitoring checks the board's joint
# flags before the F/T (docs/decision-maker.md, the order of the checks), so the drive fault
# is the one latched, in the first tick the PC sees them; the F/T's NaN is found too (it
# would fault on its own) but does not replace it. The reaction is the same: Failure, every
# drive off, every brake on, within 2 ms.
name: faults_two_at_once
description: "Monitoring: a drive fault on joint 5 and NaN from the F/T in the same tick at t = 0.5 s; drive_fault:j5 latched, Failure, every drive off, every brake on."
seed: 1
duration: 1
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0.5, event: fault, type: drive, joint: 5}
  - {t: 0.5, event: fault, type: ft_nan}
expect:
  - name: no fault before the injection
    signal: fault
    stat: always
    to: 0.5
    equals: ""
  - name: "drive_fault:j5 reported within 2 ms of the injection"
    signal: fault
    equals: "drive_fault:j5"
    stat: latency
    since: 0.5
    within: 0.002
  - name: Failure within 2 ms of the injection
    signal: state
    equals: Failure
    stat: latency
    since: 0.5
    within: 0.002
  - name: "the first fault stays latched"
    signal: fault
    equals: "drive_fault:j5"
    stat: stays
  - name: stays in Failure
    signal: state
    equals: Failure
    stat: stays
