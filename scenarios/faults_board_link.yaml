# Issue 15, section 7: loss and latency on the board link itself. From t = 0.3 s every
# state the board sends arrives 5 ms late and one in two is lost (evenly spread: never two
# in a row). The PC's supervision is a bound on consecutive missing states
# (monitoring.board_timeout_ticks = 10, models/controller.yaml): this link stays within it,
# so the arm keeps holding (the board's own loops hold it meanwhile; the encoder-jump check
# allows the motion of the board ticks between two states, docs/decision-maker.md). From
# t = 0.6 s every state is lost: 11 ticks later the bound trips, board_silent, Failure; the
# drives-off command still reaches the board.
# Acceptance: no fault while the link is lossy and late, board_silent within 12 ms of the
# total loss, Failure and every drive off within 2 ms of the detection.
name: faults_board_link
description: "Monitoring: the board link loses half its states and delays them 5 ms from t = 0.3 s (the arm holds), then loses all from t = 0.6 s: board_silent, Failure, drives off."
seed: 1
duration: 1
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0.3, event: fault, type: board_link, loss: 0.5, delay: 0.005}
  - {t: 0.6, event: fault, type: board_link, loss: 1}
expect:
  - name: no fault while the link is lossy and late
    signal: fault
    stat: always
    to: 0.6
    equals: ""
  - name: Hold Pose while the link is lossy and late
    signal: state
    stat: always
    to: 0.6
    equals: Active.HoldPose
  - name: "board_silent reported within 12 ms of the total loss"
    signal: fault
    equals: "board_silent"
    stat: latency
    since: 0.6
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
  - name: stays in Failure
    signal: state
    equals: Failure
    stat: stays
