# The twin's main job (issue 8): a whole abdominal examination, as paper sections 3.4 and 4
# describe it, on the abdomen (Hunt-Crossley tissue, models/patient.yaml) with breathing on.
#   0-7 s    the arm powers on in its parking support; STARTUP; the assistant unlocks it;
#            homing; GoToInitPose (the F/T is tared at its end); Hold Pose.
#   7-10 s   Hand Lead: the assistant pulls the probe 4 cm down, to 5 mm above the skin, and
#            lets go; HOLD.
#   10-50 s  Remote Examination, mixed orientation method: the doctor's dummy is held with its
#            Y and Z angles on the probe's (pointing down: euler_deg [0, 90, 90]); the pedal
#            couples at 11 s; the dummy descends until the probe touches, then the doctor
#            pushes to feel 5 N on the dummy, 10 N on the patient (feedback scale 0.5);
#            sweeps 4 cm along the abdomen and back; fans the probe +-20 deg about its own Y axis (S0's x here); turns it
#            60 deg about its own X axis and back; clutches (releases the pedal, brings the
#            dummy back 3 cm, presses again) and sweeps on; lifts off.
#   50-61 s  HOLD, PARKING (the joint trajectory to q_park), the assistant secures the arm,
#            Rest Mode (drives off, brakes on), SHUTDOWN.
# Acceptance (issue 8, also recomputed by tests/apps/test_cli_exam.cpp): passes through
# Hand Lead, Remote Examination and Parking and ends in Rest Mode or Shutdown; at least
# 10 s of contact above 3 N (33 s here); never above 40 N (11.6 N at most). The image
# (issue 19, docs/ultrasound.md): the liver fills at least a tenth of it at some point, the
# gallbladder 2 % for 3 s without a break (8.7 s here).
name: abdominal_exam
description: The whole abdominal examination - power on, homing, init, hand lead, remote examination (mixed), parking, shutdown.
seed: 1
duration: 61
initial: power_off
patient:
  imaging: {enabled: true, probe: convex}   # the ultrasound image: log columns us_* (issue 19)
master:
  orientation_method: mixed
  feedback: {scale: 0.5}        # the dummy renders half the contact force (the device's 10 N
  hand:                         # clamp stays out of the way)
    - {t: 0, position_mm: [0, 0, 0], euler_deg: [0, 90, 90], pedal: false}
    - {t: 11, pedal: true}
    - {t: 11.5}
    - {t: 13.5, position_mm: [0, 0, -25]}        # down to the skin
    - {t: 16}
    - {t: 20, position_mm: [0, 40, -25]}         # sweep 4 cm along the abdomen (+y)
    - {t: 24, position_mm: [0, 0, -25]}          # and back
    - {t: 25.5, euler_deg: [0, 70, 90]}          # fan +20 deg about the probe's Y
    - {t: 28.5, euler_deg: [0, 110, 90]}         # to -20 deg
    - {t: 30, euler_deg: [0, 90, 90]}
    - {t: 33, euler_deg: [60, 90, 90]}           # turn 60 deg about the probe's X
    - {t: 36, euler_deg: [0, 90, 90]}            # and back
    - {t: 38, pedal: false}                      # clutch: release,
    - {t: 38.5}
    - {t: 40, position_mm: [0, -30, -25]}        # bring the dummy back 3 cm,
    - {t: 40.5, pedal: true}                     # press again
    - {t: 41}
    - {t: 44, position_mm: [0, 0, -25]}          # sweep on, 3 cm
    - {t: 45}
    - {t: 47, position_mm: [0, 0, 60]}           # lift off
    - {t: 48.5, pedal: false}
  regulate_force: {target_N: 5, direction: [0, 0, -1], from_s: 14, until_s: 37.5}
timeline:
  - {t: 0, event: input, arm_secured: true}          # locked in the parking support
  - {t: 0.1, event: rccs, command: STARTUP}
  - {t: 0.5, event: input, arm_secured: false}       # the assistant unlocks the arm
  - {t: 7, event: rccs, command: HAND_LEAD}
  - {t: 7.5, event: push, force_N: [0, 0, -5], duration: 0.6}
  - {t: 9.5, event: rccs, command: HOLD}
  - {t: 10, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 49.5, event: rccs, command: HOLD}
  - {t: 50, event: rccs, command: PARKING}
  - {t: 58.5, event: input, arm_secured: true}       # the assistant locks the arm
  - {t: 59.5, event: rccs, command: SHUTDOWN}
expect:
  - name: through Hand Lead, Remote Examination and Parking to Rest Mode and Shutdown
    signal: state
    stat: in_order
    equals: [Startup, Active.Homing, Active.GoToInitPose, Active.HoldPose, Active.HandLead,
             Active.RemoteExamination, Active.Parking, Active.RestMode, Shutdown]
  - name: ends in Shutdown
    signal: state
    stat: reaches
    equals: Shutdown
  - name: coupled at the first press (11 s)
    signal: coupled
    stat: at
    at: 11.5
    above: 0.5
  - name: in contact above 3 N from 15 s to 37 s
    signal: "norm(fc)"
    stat: min
    from: 15
    to: 37
    above_N: 3
  - name: about 10 N while the doctor regulates (mean 16-37 s within 2 N)
    signal: "norm(fc)"
    stat: mean
    from: 16
    to: 37
    equals_N: 10
    tolerance_N: 2
  - name: never above 40 N
    signal: "norm(fc)"
    stat: max
    below_N: 40
  - name: lifted off before parking
    signal: "norm(fc)"
    stat: max
    from: 49
    below_N: 0.1
  - name: the liver in view (a tenth of the image at least, at some point)
    signal: us_view_liver
    stat: max
    from: 12
    to: 47
    above: 0.1
  - name: the gallbladder in view (2 % of the image at least) for 3 s without a break
    signal: us_view_gallbladder
    stat: holds_for
    from: 12
    to: 47
    above: 0.02
    for: 3
  - name: no fault
    signal: fault
    stat: always
    equals: ""
