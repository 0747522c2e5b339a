# A small sweep to try the executor on (issue 21's note): admittance_step over seeds 1-20,
# about 20 s of CPU in all.
#   build/remedi sweep scenarios/sweeps/admittance_seeds.yaml --out renders/sweeps/admittance
name: admittance_seeds
description: admittance_step over seeds 1-20
scenario: ../admittance_step.yaml
seeds: {from: 1, to: 20}
metrics:
  - {name: tip_after_step_m, expectation: the measured tip within 0.2 mm of x_sd after it}
  - {name: tip_during_step_m, expectation: the measured tip follows x_sd within 3 mm during the step}
