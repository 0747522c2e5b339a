# Task space (issue 5): the admittance's step response in free space. The probe hangs at the
# init pose, 5 cm above the abdomen, in Remote Examination; at t = 4 s the reference x_d
# steps 5 cm along +x of S0, across the probe axis (which points down: the 40 N cap's
# approach-rate limit would slow a step along it, docs/task-space.md), then holds 2.5 s.
#   - x_sd follows the analytic step response of eq (8), w_n = sqrt(K/M) = 11.18 rad/s,
#     zeta = D/(2 sqrt(K M)) = 0.704: 5 cm (1 - e^(-zeta w_n t)(cos w_d t + zeta/sqrt(1-zeta^2)
#     sin w_d t)), t from the step's tick plus one (the update of that tick is exact ZOH).
#     The points below are that formula; tests/apps/test_cli_arm.cpp recomputes every row.
#     The F/T sees the probe's own inertia (0.35 kg x up to 6 m/s^2, not compensated:
#     docs/task-space.md), which moves x_sd by at most ~1 mm (1.8 % of the step).
#   - the measured tip (FK of the encoders) follows x_sd within 3 mm during the step.
#     The lag is the joint cascade's: eq (8) starts the step at K/M x 5 cm = 6.25 m/s^2, and
#     the board feeds velocity forward but not acceleration, so the velocity loop trails by
#     about J qdd / kp_velocity and the position error by that / kp_position. The same step
#     along y (offset_mm [0, 50, 0]) moves mostly joint 1 (J ~ 2 kg m^2, qdd ~ 10 rad/s^2):
#     2 x 10 / (120 x 40) = 4 mrad, 2.6 mm at 0.63 m; measured 3.6 mm at 62 ms (seed 1).
#     Not a defect of eq (8) or the IK (x_sd follows eq (8) exactly); an acceleration
#     feed-forward on the board would remove it.
#   - after it (from 1 s after the step) within 0.2 mm (issue 5): 0.068 mm at this seed,
#     0.064-0.103 mm over seeds 1-20 (tests/apps/test_cli_seeds.cpp; scripts/seed-check.sh).
#     The board's friction relay used to limit-cycle the joints here (0.14-0.29 mm): its
#     compensation is now a feed-forward of the planned velocity (docs/model-parameters.md).
# The run starts with GOTO_INIT_POSE so that the F/T is tared at rest, the way the decision
# maker does it (row 12), and waits 3.8 s in Remote Examination for the null-space posture
# motion that starts there to settle ("nothing else moves").
name: admittance_step
description: Free-space 5 cm step of x_d across the probe axis at t = 4 s; x_sd follows eq (8).
seed: 1
duration: 6.5
initial: q_init_homed_enabled        # Active.HoldPose at q_init from t = 0
# The 40 N cap's stage 1 limits the reference's speed in every direction but straight back
# (issue 12, docs/task-space.md); this scenario checks eq (8)'s own step response in free
# space, so it turns stage 1 off, and sets the lead bound back to 35 N / K = 7 cm: the probe's
# own inertia reaches the F/T as ~2 N during the step (above the cap's 1 N contact threshold),
# which would otherwise bound the whole 5 cm lead to 22 N / K = 4.4 cm.
controller: {force_cap: {approach_speed: .inf, force_cap: 35}}
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}       # tare at rest (HoldPose at 0.1 s)
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 4, event: reference, offset_mm: [50, 0, 0], duration: 0}
expect:
  - name: in Remote Examination from 0.2 s to the end
    signal: state
    equals: Active.RemoteExamination
    stat: always
    from: 0.2
  - name: x_sd before the step (x of the tip at q_init after the tare), 599.61 mm
    signal: sd_x
    stat: at
    at: 3.999
    equals_mm: 599.61
    tolerance_mm: 1
  # eq (8) 0.1, 0.2, 0.3, 0.5 and 1 s after the step: 599.61 mm + 50 mm x the formula above,
  # each within 1.5 mm (3 % of the step)
  - {name: "eq (8) at 0.1 s: +17.95 mm", signal: sd_x, stat: at, at: 4.099, equals_mm: 617.56, tolerance_mm: 1.5}
  - {name: "eq (8) at 0.2 s: +39.90 mm", signal: sd_x, stat: at, at: 4.199, equals_mm: 639.51, tolerance_mm: 1.5}
  - {name: "eq (8) at 0.3 s: +50.19 mm", signal: sd_x, stat: at, at: 4.299, equals_mm: 649.80, tolerance_mm: 1.5}
  - {name: "eq (8) at 0.5 s: +51.37 mm (overshoot)", signal: sd_x, stat: at, at: 4.499, equals_mm: 650.98, tolerance_mm: 1.5}
  - {name: "eq (8) at 1 s: +49.98 mm", signal: sd_x, stat: at, at: 4.999, equals_mm: 649.59, tolerance_mm: 1.5}
  - name: nothing else moves (sd_z stays at 77.90 mm within 1 mm)
    signal: sd_z
    stat: max_abs
    from: 3
    below_mm: 78.9
  - name: sd_z above 76.9 mm
    signal: sd_z
    stat: min
    from: 3
    above_mm: 76.9
  - name: the measured tip follows x_sd within 3 mm during the step
    signal: distance(tip, sd)
    stat: max
    from: 4
    to: 5
    below_mm: 3
  - name: the measured tip within 0.2 mm of x_sd after it
    signal: distance(tip, sd)
    stat: max
    from: 5
    below_mm: 0.2
  - name: free space throughout
    signal: norm(fc)
    stat: max
    below_N: 0.001
  - name: no fault
    signal: fault
    stat: always
    equals: ""
