# Issue 15, section 7: the patient shifts, beyond breathing. The contact of
# scenarios/press_abdomen.yaml (x_d 3.1 cm below the skin, about 9-10 N at 14 mm
# indentation, breathing on); at t = 3 s the patient moves up towards the probe: the skin
# steps 20 mm along its normal within 50 ms. The admittance gives way (the tip follows the
# skin out, x_sd away from x_d): the force peaks near 34 N, below the arm's 40 N, and
# settles at the new balance of tissue and virtual spring (about 15 N). No fault: the
# examination goes on, and the doctor feels the shift. A shift away from the probe
# (-20 mm) lowers the force instead.
# Acceptance: no fault and Remote Examination to the end, the true force below 40 N
# throughout, still in contact at the end.
name: faults_patient_shift
description: "The patient shifts 20 mm towards the probe in 50 ms during contact: the admittance absorbs it below 40 N, no fault, the examination goes on."
seed: 1
duration: 4
initial: q_init_homed_enabled
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}       # tare at rest (HoldPose at 0.1 s)
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 0.5, event: reference, offset_mm: [0, 0, -80], duration: 2}
  - {t: 3, event: fault, type: patient_shift, shift_mm: 20}
expect:
  - name: no fault
    signal: fault
    stat: always
    equals: ""
  - name: the true contact force stays below 40 N
    signal: norm(fc)
    stat: max
    below_N: 40
  - name: examining to the end
    signal: state
    stat: always
    from: 0.3
    equals: Active.RemoteExamination
  - name: in contact from 2.5 s on, through the shift
    signal: indent
    stat: min
    from: 2.5
    above_mm: 5
