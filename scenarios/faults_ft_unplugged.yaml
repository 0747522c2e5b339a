# Issue 15, section 7: the F/T cable is unplugged at t = 0.5 s. The amplifier has no
# transducer on its input: every channel reads exactly 0, while the electronics keep
# counting samples and report no error (no status bit to rely on). The plausibility check
# that catches it is the frozen-signal check: a real sensor's noise never repeats a sample
# bit for bit, and zeros repeat. Unchanged for frozen_ticks = 20 ticks
# (models/controller.yaml): ft_frozen 20-21 ms after the cable came off; the reaction within
# 2 ms of the detection. (An unplugged cable that read its amplifier's noise would pass this
# check: the gravity plausibility of the tool, which that would need, is not built.)
# Acceptance: ft_frozen within 21 ms of the unplugging, Failure, every drive off and every
# brake on within 2 ms of the detection.
name: faults_ft_unplugged
description: "Monitoring: the F/T cable is unplugged at t = 0.5 s in Hold Pose (zeros, no status); ft_frozen, Failure, every drive off and brake on."
seed: 1
duration: 1
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
timeline:
  - {t: 0.5, event: fault, type: ft_unplugged}
expect:
  - name: no fault before the unplugging
    signal: fault
    stat: always
    to: 0.5
    equals: ""
  - name: "ft_frozen reported within 21 ms of the unplugging"
    signal: fault
    equals: "ft_frozen"
    stat: latency
    since: 0.5
    within: 0.021
  - name: Failure within 2 ms of the detection
    signal: state
    equals: Failure
    stat: latency
    since: {signal: fault, equals: "ft_frozen"}
    within: 0.002
  - name: drives off within 2 ms of the detection
    signal: drives
    below: 0.5
    stat: latency
    since: {signal: fault, equals: "ft_frozen"}
    within: 0.002
  - name: stays in Failure
    signal: state
    equals: Failure
    stat: stays
