# The liver scan (issue 19; the task of Isaac for Healthcare's liver-scan workflow): the
# doctor puts the convex probe on the right upper abdomen, sweeps across it until the
# gallbladder is in the middle of the image, and holds it there. The image's log columns
# (us_coupled, us_view_<organ>, 30 Hz) judge the scan. Starts in Hold Pose at the init pose
# (F/T tared), above the abdomen (tip over torso x = -20 mm, y = 199 mm).
#   0.2 s    REMOTE_EXAMINATION, mixed method, the dummy's Y and Z angles on the probe's;
#   1-4 s    pedal; down to the skin; the doctor pushes to feel 5 N (10 N on the patient);
#   6-11 s   transverse sweep 70 mm to the patient's right (+x of S0 here): the liver fills
#            the right of the image, the gallbladder crosses it;
#   11-14 s  back 20 mm, until the gallbladder sits in the middle of the image
#            (the tip over x = +30 mm, above the gallbladder's centre);
#   14-24 s  holds it, breathing moving the organs 12 mm under the probe;
#   24-26 s  lift off, pedal released; HOLD.
# Acceptance: the gallbladder in view (at least 2 % of the image) for the whole 10 s hold,
# the liver in view, at least 80 % of the scan lines coupled while held, never above 40 N, no fault.
name: liver_scan
description: Liver scan - sweep the convex probe across the right upper abdomen until the gallbladder is centred, and hold it.
seed: 1
duration: 28
initial: q_init_homed_enabled
patient:
  imaging: {enabled: true, probe: convex}
master:
  orientation_method: mixed
  feedback: {scale: 0.5}
  hand:
    - {t: 0, position_mm: [0, 0, 0], euler_deg: [0, 90, 90], pedal: false}
    - {t: 1, pedal: true}
    - {t: 1.5}
    - {t: 4, position_mm: [0, 0, -25]}           # down to the skin
    - {t: 6}
    - {t: 11, position_mm: [70, 0, -25]}         # sweep across, to the patient's right
    - {t: 14, position_mm: [50, 0, -25]}         # back: the gallbladder in the middle
    - {t: 24}                                    # hold it
    - {t: 26, position_mm: [50, 0, 60]}          # lift off
    - {t: 26.5, pedal: false}
  regulate_force: {target_N: 5, direction: [0, 0, -1], from_s: 4.5, until_s: 24}
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}     # tare at rest (Hold Pose at 0.1 s)
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 27, event: rccs, command: HOLD}
expect:
  - name: the gallbladder in view for the whole hold (14-24 s)
    signal: us_view_gallbladder
    stat: min
    from: 14
    to: 24
    above: 0.02
  - name: the gallbladder in view for at least 8 s in one stretch
    signal: us_view_gallbladder
    stat: holds_for
    above: 0.02
    for: 8
  - name: the liver in view while held
    signal: us_view_liver
    stat: min
    from: 14
    to: 24
    above: 0.05
  - name: nearly every scan line coupled while held (the face's edges lift where the skin falls away)
    signal: us_coupled
    stat: min
    from: 14
    to: 24
    above: 0.8
  - name: in contact above 3 N while held
    signal: "norm(fc)"
    stat: min
    from: 14
    to: 24
    above_N: 3
  - name: never above 40 N
    signal: "norm(fc)"
    stat: max
    below_N: 40
  - name: lifted off at the end
    signal: "norm(fc)"
    stat: final
    below_N: 0.1
  - name: no fault
    signal: fault
    stat: always
    equals: ""
