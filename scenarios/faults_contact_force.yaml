# Arm manager (issue 6), monitoring: contact force above the limit. The 40 N cap keeps the
# controller's own pressing at 22 N at most (overpush.yaml), so the monitor fires on loads
# the controller does not command: here the assistant leans on the probe with 60 N (push
# event, downwards, at the tip) while the arm holds its pose. The processed F/T (30 Hz
# filter) passes 40 N about 7 ms after the push starts: contact_force; the reaction is then
# within 2 ms of that. (Had the probe been on the patient, the F/T could not tell the
# assistant's push from the tissue's reaction: monitoring sees their sum.)
name: faults_contact_force
description: "Monitoring: the assistant leans on the probe with 60 N; contact_force, Failure, drives off, brakes on."
seed: 1
duration: 1
initial: q_init_homed_enabled        # Active.HoldPose at q_init
timeline:
  - {t: 0.5, event: push, force_N: [0, 0, -60], duration: 0.3}
expect:
  - name: no fault before the push
    signal: fault
    stat: always
    to: 0.5
    equals: ""
  - name: contact_force reported within 10 ms of the push
    signal: fault
    equals: contact_force
    stat: latency
    since: 0.5
    within: 0.01
  - name: reported as soon as |f| passes 40 N
    signal: fault
    equals: contact_force
    stat: latency
    since: {signal: norm(f), above_N: 40}
    within: 0
  - name: Failure within 2 ms of the detection
    signal: state
    equals: Failure
    stat: latency
    since: {signal: fault, equals: contact_force}
    within: 0.002
  - name: drives off within 2 ms of the detection
    signal: drives
    below: 0.5
    stat: latency
    since: {signal: fault, equals: contact_force}
    within: 0.002
  - name: brakes on within 2 ms of the detection
    signal: brakes
    above: 0.5
    stat: latency
    since: {signal: fault, equals: contact_force}
    within: 0.002
  - name: stays in Failure
    signal: state
    equals: Failure
    stat: stays
  - name: the fault stays latched as contact_force
    signal: fault
    equals: contact_force
    stat: stays
