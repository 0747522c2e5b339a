# Teleoperation (issue 7): the master link's watchdog. The probe is on the abdomen, the
# doctor pushing to feel 6 N over a 20 ms link. At 6 s the link goes down for 0.2 s (both
# directions lose every message): the slave keeps the last master sample, so the
# reference holds and the probe stays, the hand feels nothing, and nothing is reported:
# 200 ticks is within monitoring.master_timeout_ticks (300). At 9 s it goes down for 1 s:
# the messages already in flight arrive for 20 ms, then after 300 silent ticks monitoring reports master_silent and the arm goes to Failure,
# drives off and brakes on, within one tick of the detection.
name: teleop_link_loss
description: Master link outages in contact; 0.2 s is held, 1 s is master_silent and Failure.
seed: 1
duration: 10.5
initial: q_init_homed_enabled
master:
  channel: {mode: direct, latency_ms: 20}
  hand:
    - {t: 0, position_mm: [0, 0, 0], euler_deg: [0, 0, 0], pedal: false}
    - {t: 0.5, pedal: true}
    - {t: 1.0}
    - {t: 2.5, position_mm: [0, 0, -45]}
  regulate_force: {target_N: 6, from_s: 2.5}
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 6, event: link, outage: 0.2}
  - {t: 9, event: link, outage: 1}
expect:
  - name: no fault before the long outage
    signal: fault
    stat: always
    to: 9.2
    equals: ""
  - name: the probe held during the short outage (tip within 3 mm in z, breathing included)
    signal: tip_z
    stat: p2p
    from: 6
    to: 6.2
    below_mm: 3
  - name: in contact through the short outage
    signal: "norm(fc)"
    stat: min
    from: 5
    to: 9
    above_N: 3
  - name: master_silent 300 ticks after the last message (sent before 9 s, 20 ms in flight)
    signal: fault
    equals: master_silent
    stat: latency
    since: 9
    within: 0.322
  - name: Failure within one tick of the detection
    signal: state
    equals: Failure
    stat: latency
    since: {signal: fault, equals: master_silent}
    within: 0.001
  - name: drives off, brakes on within 2 ms of the detection
    signal: brakes
    above: 0.5
    stat: latency
    since: {signal: fault, equals: master_silent}
    within: 0.002
  - name: never above 40 N
    signal: "norm(fc)"
    stat: max
    below_N: 40
