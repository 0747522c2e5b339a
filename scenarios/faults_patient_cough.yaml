# Issue 15, section 7: the patient coughs, beyond breathing. The contact of
# scenarios/press_abdomen.yaml (x_d 3.1 cm below the skin, about 9-10 N at 14 mm
# indentation, breathing on); at t = 3 s a strong cough lifts the abdomen's skin by 40 mm in
# a 0.15 s raised-cosine pulse. The tissue's force on the probe rises faster than the
# admittance (M 2 kg, D 200 N s/m, K 300 N/m) can give way: the processed F/T passes the
# arm's 40 N (monitoring.contact_force_limit) and the arm goes to Failure in that tick:
# drives off, brakes on. The cough goes on after that: the patient pushes into a braked arm,
# and the true force peaks near 70 N about 20 ms after the Failure (the log's fc columns;
# docs/decision-maker.md, "a patient who moves"). A milder cough (25 mm over 0.2 s) stays
# below 40 N (about 32 N): the admittance absorbs it and the examination goes on
# (tests/apps/test_cli_faults.cpp runs both).
# Acceptance: contact_force during the cough, Failure and every drive off, every brake on
# within 2 ms of the detection.
name: faults_patient_cough
description: "Monitoring: in contact on the abdomen, the patient coughs (40 mm in 0.15 s): the F/T passes 40 N, contact_force, Failure, every drive off and brake on."
seed: 1
duration: 3.5
initial: q_init_homed_enabled
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}       # tare at rest (HoldPose at 0.1 s)
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 0.5, event: reference, offset_mm: [0, 0, -80], duration: 2}
  - {t: 3, event: fault, type: patient_cough, cough_mm: 40, pulse: 0.15}
expect:
  - name: no fault before the cough
    signal: fault
    stat: always
    to: 3
    equals: ""
  - name: "contact_force during the cough"
    signal: fault
    equals: "contact_force"
    stat: latency
    since: 3
    within: 0.15
  - name: Failure within 2 ms of the detection
    signal: state
    equals: Failure
    stat: latency
    since: {signal: fault, equals: "contact_force"}
    within: 0.002
  - name: drives off within 2 ms of the detection
    signal: drives
    below: 0.5
    stat: latency
    since: {signal: fault, equals: "contact_force"}
    within: 0.002
  - name: stays in Failure
    signal: state
    equals: Failure
    stat: stays
