# Teleoperation (issue 7): the direct method refuses to couple misaligned probes. The dummy
# is held at euler_deg [0, 45, 0]: its X axis 45 deg above the horizontal, the real probe's
# pointing straight down, far outside the 5 deg synchronisation tolerance. The doctor
# presses the pedal at 1 s and, pedal down, moves the dummy 50 mm and turns it 60 deg:
# the coupling is refused (summary.json teleop.refusals = 1, last_sync_error_deg), the
# reference stays where it was and the probe does not move (less than 1 mm and 1 deg, the
# acceptance recomputed from log.csv by tests/apps/test_cli_teleop.cpp). Safety: a direct
# coupling with a misalignment would snap the probe on the patient.
name: fig11_direct_misaligned
description: Direct method, misaligned probes; the press is refused and the probe does not move while the dummy does.
seed: 1
duration: 5
initial: q_init_homed_enabled
master:
  orientation_method: direct
  hand:
    - {t: 0, position_mm: [0, 0, 0], euler_deg: [0, 45, 0], pedal: false}
    - {t: 1, pedal: true}
    - {t: 1.5}
    - {t: 4, position_mm: [50, 0, -30], euler_deg: [60, 45, 0]}
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
expect:
  - name: never coupled
    signal: coupled
    stat: max
    below: 0.5
  - name: the pedal was pressed
    signal: pedal
    stat: max
    from: 1
    above: 0.5
  - name: the tip stays within 1 mm of where it was at the press
    signal: "distance(tip, ref)"
    stat: max
    from: 1
    below_mm: 1
  - name: no fault
    signal: fault
    stat: always
    equals: ""
