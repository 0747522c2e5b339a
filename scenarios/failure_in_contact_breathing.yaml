# After a Failure in contact, breathing loads the braked probe (issue 12, item 2). The probe
# presses at the cap on the top of the chest, the stiffest tissue of models/patient.yaml
# (k = 21500 N/m^1.5), with x_d 25 cm past the skin; the skin breathes 4 mm peak to peak at
# 0.25 Hz, lowest (exhaled) at t = 0, 4, 8, ... s. At t = 8 s, the worst phase, a Failure
# (RCCS FAILURE) turns the drives off and the brakes on within one tick: the arm is then
# rigid and the inhale that follows pushes the whole 4 mm into the braked probe, the peak at
# t = 10 s. The cap's ceiling (force_cap 22 N, docs/task-space.md "margin budget") is what
# keeps this under 40 N: 22 N + dynamic overshoot + F/T error, then + the breathing
# increment of the tissue law, 21500 ((F/21500)^(2/3) + 0.004)^1.5. Observed until t = 12 s,
# a full breath after the Failure. tests/apps/test_cli_force_bound.cpp recomputes the peak.
name: failure_in_contact_breathing
description: Failure while pressing at the cap on the chest at full exhale; the braked probe sees the inhale, |fc| < 40 N at every tick.
seed: 1
duration: 12
initial: q_init_homed_enabled
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}
  - {t: 0.2, event: rccs, command: REMOTE_EXAMINATION}
  - {t: 0.5, event: reference, offset_mm: [0, -330, 0], duration: 3}   # above the chest
  - {t: 4, event: reference, offset_mm: [0, 0, -250], duration: 1}     # 25 cm past the skin
  - {t: 8, event: rccs, command: FAILURE}                              # breathing at its lowest
expect:
  - name: pressing at the cap before the Failure (above 18 N from 7 s to 8 s)
    signal: norm(fc)
    stat: min
    from: 7
    to: 8
    above_N: 18
  - name: Failure from 8 s on
    signal: state
    stat: always
    from: 8.002
    equals: Failure
  - name: brakes on within 2 ms of the Failure
    signal: brakes
    stat: min
    from: 8.002
    above: 0.5
  - name: the braked probe is loaded by the inhale (more than 2 N above its value at 8 s)
    signal: norm(fc)
    stat: max
    from: 9.5
    to: 10.5
    above_N: 24
  - name: the ground-truth contact force never exceeds 40 N, braked through the inhale included
    signal: norm(fc)
    stat: max
    below_N: 40
