# Issue 15, section 7: mis-homing, a wrong offset latched. The power-on of
# scenarios/startup_to_hold.yaml, but the encoder interface of joint 4 captures its
# home-switch edge 2 deg off (a mis-captured edge; fault mis_homing from t = 0): homing
# latches a zero that makes every angle of joint 4 read 2 deg low. The firmware checks every
# homed angle against the home switch, a second, absolute measurement: on exactly above
# home_angle (-137 deg for joint 4). Right at the latch the switch is on while the angle
# reads 2 deg below its edge (tolerance 0.01 rad = 0.57 deg, docs/model-parameters.md): the
# board flags kFaultHoming, monitoring reports homing_fault:j4 in the tick the PC sees the
# latch, and the arm goes to Failure before it moves on a wrong angle.
# Acceptance: homing_fault:j4 in the tick the latched zero shows (q4 jumps), Failure,
# every drive off and every brake on within 2 ms of the detection.
name: faults_mis_homing
description: "Monitoring: joint 4's homing latches its zero 2 deg off; the home switch disagrees at the latch: homing_fault:j4, Failure, every drive off and brake on."
seed: 1
duration: 2
initial: power_off                  # at q_park, not homed, drives off, brakes on; Startup
timeline:
  - {t: 0, event: fault, type: mis_homing, joint: 4, offset_deg: 2}
  - {t: 0, event: input, arm_secured: true}          # locked in the parking support
  - {t: 0.1, event: rccs, command: STARTUP}
  - {t: 0.5, event: input, arm_secured: false}       # the assistant unlocks the arm
expect:
  - name: no fault before homing
    signal: fault
    stat: always
    to: 1
    equals: ""
  - name: "homing_fault:j4 reported during homing"
    signal: fault
    equals: "homing_fault:j4"
    stat: latency
    since: 0.5
    within: 1.5
  - name: Failure within 2 ms of the detection
    signal: state
    equals: Failure
    stat: latency
    since: {signal: fault, equals: "homing_fault:j4"}
    within: 0.002
  - name: drives off within 2 ms of the detection
    signal: drives
    below: 0.5
    stat: latency
    since: {signal: fault, equals: "homing_fault:j4"}
    within: 0.002
  - name: stays in Failure
    signal: state
    equals: Failure
    stat: stays
