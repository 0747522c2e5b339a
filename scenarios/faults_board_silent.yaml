# Arm manager (issue 6), monitoring: a silent JointsController. The simulated board stops answering at t = 0.5 s: read() returns no new data (the PC
# keeps its last state), while the board still receives the PC's commands and the plant
# keeps stepping, as when the board's outgoing link dies. The log's drives/brakes columns are
# the board's own state (docs/scenarios.md), since the PC no longer sees it.
# The watchdog trips after board_timeout_ticks = 10 ticks without a state
# (models/controller.yaml): 11 ms after the last fresh state. The drives-off command it then
# sends still reaches the board.
# Acceptance: Failure with drives off and brakes on within 2 ms of the fault, the fault
# column naming it (board_silent), and the arm stays in Failure.
name: faults_board_silent
description: "Monitoring: a silent JointsController at t = 0.5 s in Hold Pose; Failure, drives off, brakes on, board_silent."
seed: 1
duration: 1
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0.5, event: fault, type: board_silent}
expect:
  - name: no fault before the injection
    signal: fault
    stat: always
    to: 0.5
    equals: ""
  - name: "board_silent reported within 12 ms of the injection"
    signal: fault
    equals: "board_silent"
    stat: latency
    since: 0.5
    within: 0.012
  - name: Failure within 2 ms of the detection
    signal: state
    equals: Failure
    stat: latency
    since: {signal: fault, equals: "board_silent"}
    within: 0.002
  - name: drives off within 2 ms of the detection
    signal: drives
    below: 0.5
    stat: latency
    since: {signal: fault, equals: "board_silent"}
    within: 0.002
  - name: brakes on within 2 ms of the detection
    signal: brakes
    above: 0.5
    stat: latency
    since: {signal: fault, equals: "board_silent"}
    within: 0.002
  - name: stays in Failure
    signal: state
    equals: Failure
    stat: stays
  - name: "the fault stays latched as board_silent"
    signal: fault
    equals: "board_silent"
    stat: stays
  - name: drives stay off
    signal: drives
    below: 0.5
    stat: stays
    from: 0.5
