# Patients (issue 21): press_abdomen's 80 mm press over the abdomen's tissue stiffness
# (2000-12000 N/m^1.5: soft to firm, the model's 5443 in between) x the breathing's
# peak-to-peak amplitude (none to 12 mm, the model's 4 mm), 5 seeds per cell. Which
# patients keep the steady contact force in 5-20 N and the F/T within 0.5 N of the truth?
# 6 x 4 x 5 = 120 runs of 6 s:
#   build/remedi sweep scenarios/sweeps/patients.yaml --out renders/sweeps/patients
name: patients
description: press_abdomen over tissue stiffness x breathing amplitude, seeds 1-5
scenario: ../press_abdomen.yaml
seeds: {from: 1, to: 5}
grid:
  - {key: patient.abdomen.stiffness, range: {from: 2000, to: 12000, count: 6}}
  - {key: patient.breathing.amplitude, values: [0, 0.004, 0.008, 0.012]}
heatmap: {x: patient.abdomen.stiffness, y: patient.breathing.amplitude}
metrics:
  - {name: steady_force_min_N, expectation: steady contact above 5 N in the last 0.5 s}
  - {name: steady_force_max_N, expectation: steady contact below 20 N in the last 0.5 s}
  - {name: ft_error_N, expectation: the processed F/T within 0.5 N of the ground truth in the last 0.5 s}
  - {name: peak_force_N, expectation: never above 40 N}
