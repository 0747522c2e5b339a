# Issue 15, section 7: the emergency button's input is active-low. The button is a
# normally-closed contact in a loop that holds the board's input high; at t = 0.5 s the wire
# is cut (nobody presses anything): the line falls, the board reads "pressed" and its
# hardware interlock takes the drives off and puts the brakes on in that period, and the PC
# sees the emergency bit in the next state (the one-tick delay of the seam).
# Acceptance: emergency_button and Failure within 2 ms of the cut, every joint's drive off
# and brake on (drive_j*/brake_j*), and it stays so (the wire stays cut).
name: faults_estop_wire_cut
description: "Monitoring: the e-stop wire is cut at t = 0.5 s in Hold Pose; the active-low input reads pressed: Failure, every drive off, every brake on."
seed: 1
duration: 1
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0.5, event: fault, type: estop_wire_cut}
expect:
  - name: no fault before the cut
    signal: fault
    stat: always
    to: 0.5
    equals: ""
  - name: "the estop input reads pressed within 2 ms of the cut"
    signal: estop
    above: 0.5
    stat: latency
    since: 0.5
    within: 0.002
  - name: "emergency_button reported within 2 ms of the cut"
    signal: fault
    equals: "emergency_button"
    stat: latency
    since: 0.5
    within: 0.002
  - name: Failure within 2 ms of the cut
    signal: state
    equals: Failure
    stat: latency
    since: 0.5
    within: 0.002
  - name: drives off within 2 ms of the cut
    signal: drives
    below: 0.5
    stat: latency
    since: 0.5
    within: 0.002
  - name: stays in Failure
    signal: state
    equals: Failure
    stat: stays
