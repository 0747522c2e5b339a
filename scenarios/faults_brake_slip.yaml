# Issue 15, section 7: a brake that does not hold. From t = 0.1 s the brake of joint 2 (the
# shoulder, the largest gravity load) holds only 2 % of its 200 N m; nothing shows while
# the drives hold the arm. At t = 0.2 s the RCCS sends SHUTDOWN: once at rest the drives go
# off and the brakes on (row 26), and joint 2 starts to sag under gravity. Monitoring
# supervises every braked joint: one that moves more than brake_slip_limit = 0.01 rad from
# where its brake caught it is brake_slip:jN, and the arm goes to Failure in that tick.
# Failure is drives off, brakes on, as for every fault: the PC cannot hold a joint whose
# board it no longer trusts, so the slipping joint keeps sagging on its failed brake (the
# log shows it); docs/decision-maker.md says why and what a real arm adds.
# Acceptance: brake_slip:j2 within 0.2 s of the brakes engaging, Failure within 2 ms of the
# detection, every drive off and every brake on from then on.
name: faults_brake_slip
description: "Monitoring: joint 2's brake fails; after SHUTDOWN the braked joint sags: brake_slip:j2, Failure, every drive off, every brake on."
seed: 1
duration: 1
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0.1, event: fault, type: brake_slip, joint: 2}
  - {t: 0.2, event: rccs, command: SHUTDOWN}
expect:
  - name: no fault while the drives hold the arm
    signal: fault
    stat: always
    to: 0.25
    equals: ""
  - name: "brake_slip:j2 reported within 0.2 s of SHUTDOWN"
    signal: fault
    equals: "brake_slip:j2"
    stat: latency
    since: 0.2
    within: 0.2
  - name: Failure within 2 ms of the detection
    signal: state
    equals: Failure
    stat: latency
    since: {signal: fault, equals: "brake_slip:j2"}
    within: 0.002
  - name: stays in Failure
    signal: state
    equals: Failure
    stat: stays
  - name: drives stay off
    signal: drives
    below: 0.5
    stat: stays
    from: 0.3
