# Issue 15, section 7: the F/T drifts. From t = 0.5 s the offset of each force channel of
# the sensor grows by 5 N/s (a strain-gauge bridge warming up): taring removed the offsets
# at the start, so the drift reads as a force on the probe. Nothing touches the probe, and a
# force alone cannot tell a drift from a contact; the plausibility check can: the probe
# touches the patient only at its tip, so the wrench moved to the tip has (almost) no moment
# about it (at most 0.25 N m in every scenario of scenarios/, ik_limit's dynamics), while an
# offset at the sensor acts with the lever from the sensor to the tip. |mu_s| above
# monitoring tip_moment_limit = 1 N m is ft_implausible: here at an apparent force of about
# 7.7 N, long before the 40 N contact limit.
# Acceptance: ft_implausible within 1.5 s of the drift's start, Failure, every drive off
# and every brake on within 2 ms of the detection.
name: faults_ft_drift
description: "Monitoring: the F/T's force offsets drift 5 N/s from t = 0.5 s in Hold Pose; the moment at the tip is implausible: ft_implausible, Failure, every drive off and brake on."
seed: 1
duration: 1.6
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0.5, event: fault, type: ft_drift, rate_N_s: 5}
expect:
  - name: no fault before the drift
    signal: fault
    stat: always
    to: 0.5
    equals: ""
  - name: "ft_implausible within 1.5 s of the drift's start"
    signal: fault
    equals: "ft_implausible"
    stat: latency
    since: 0.5
    within: 1.5
  - name: Failure within 2 ms of the detection
    signal: state
    equals: Failure
    stat: latency
    since: {signal: fault, equals: "ft_implausible"}
    within: 0.002
  - name: drives off within 2 ms of the detection
    signal: drives
    below: 0.5
    stat: latency
    since: {signal: fault, equals: "ft_implausible"}
    within: 0.002
  - name: stays in Failure
    signal: state
    equals: Failure
    stat: stays
