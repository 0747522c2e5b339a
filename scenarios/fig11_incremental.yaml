# Teleoperation (issue 7), paper Fig. 11a: the incremental method (eqs 13-14). At the init
# pose the probe points straight down (its X axis along -z of S0); the dummy is at zero
# angles, its X axis horizontal (along x of M0 = S0): the two X axes are 90 deg apart at
# the press. The doctor lifts the dummy 300 mm (room for the probe to turn over without the
# flange reaching the patient), then turns it -180 deg about its own X axis over 4 s (the
# way round that keeps joints 5 and 6 off their limits: +180 from here, or from 250 mm,
# runs q5 into 170 deg and q6 into -120 deg and the probe stops 5-8 deg short). The
# incremental method applies the dummy's rotation in S0 (R_d = R_m R_ml^T R_sl): the real
# probe turns 180 deg about S0's x, an axis 90 deg away from its own X: it ends pointing up.
# That is the paper's point: with incremental orientation the doctor's and the probe's
# axes need not agree, and the probe does not turn about its own axis.
# With --set master.motion_scale=0.5 the probe rises only 150 mm and the arm collides during
# the turn (most likely a link with the patient, rigid for the links): at 5.94 s joint 1
# (0.87 rad/s, under its 1.5 rad/s limit) stalls with its drive saturated at -80 N m, the
# F/T sees a 7 N jolt with no skin contact,
# and monitoring reports following_error:j1 at 5.991 s: the right reaction to a blocked
# joint, not a velocity demand the cascade cannot follow. Lifting the dummy 600 mm at
# scale 0.5 (300 mm at the probe) runs without a fault.
name: fig11_incremental
description: Incremental method, dummy X 90 deg from the probe's; a 180 deg dummy turn about X turns the probe about S0's x.
seed: 1
duration: 9
initial: q_init_homed_enabled
master:
  orientation_method: incremental
  hand:
    - {t: 0, position_mm: [0, 0, 0], euler_deg: [0, 0, 0], pedal: false}
    - {t: 1, pedal: true}
    - {t: 1.5}
    - {t: 3.0, position_mm: [0, 0, 300]}
    - {t: 3.5}
    - {t: 7.5, euler_deg: [-180, 0, 0]}
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
expect:
  - name: coupled after the press
    signal: coupled
    stat: min
    from: 1.1
    above: 0.5
  - name: no fault
    signal: fault
    stat: always
    equals: ""
