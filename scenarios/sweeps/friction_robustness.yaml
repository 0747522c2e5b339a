# Friction robustness (issue 21): the two task-space acceptances that a friction-relay limit
# cycle once broke at some seeds only (admittance_step's 0.2 mm after the step, 6 of 10
# seeds; press_abdomen's F/T within 0.5 N of the ground truth, 8 of 10), over seeds 1-100.
# The seed changes the F/T noise and the encoders' power-up counts. 200 runs of 6-6.5 s:
#   build/remedi sweep scenarios/sweeps/friction_robustness.yaml --out renders/sweeps/friction
# sweep.json's two cells (one per scenario) give each pass rate with its Wilson interval.
name: friction_robustness
description: admittance_step and press_abdomen over seeds 1-100 (pass rate, Wilson 95 %)
scenario: [../admittance_step.yaml, ../press_abdomen.yaml]
seeds: {from: 1, to: 100}
metrics:
  - {name: tip_after_step_m, expectation: the measured tip within 0.2 mm of x_sd after it}
  - {name: ft_error_N, expectation: the processed F/T within 0.5 N of the ground truth in the last 0.5 s}
  - {name: tau_max_j2_Nm, summary: "metrics.tau_max_abs_Nm[1]"}
