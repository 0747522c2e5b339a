# Teleoperation stability map (issue 21): the contact task of teleop_delay_wave and
# teleop_delay_direct (a force-regulating hand pushing for 6 N through the channel) over
# the one-way latency 0-300 ms x the abdomen's tissue stiffness (half, nominal, double the
# model's 5443 N/m^1.5). The heat map is latency x stiffness, one per scenario; the metrics
# are summary.json's stability figures over metrics_window_s (docs/scenarios.md, master):
# the force's peak to peak in the window's second half and the slave's oscillation growth.
# Note that teleop_delay_direct's own expectations say the direct channel DEGRADES at 100 ms
# (force swinging > 6 N): its pass rate is "degrades as the paper says", the metrics are
# the map; and both scenarios expect the coupling from 0.7 s (the pedal at 0.5 s + 100 ms),
# which a latency of 200 ms or more cannot meet. Measured (2026-12-16, 26 s on 2 loaded
# cores), the force's peak to peak in the last 3.5 s, median:
#   wave:   0.7-0.8 N at 0-50 ms, 0.8-1.0 N at 100-150 ms, 0.9-1.4 N at 200-300 ms
#   direct: 0.3-0.5 N at 0-50 ms; 5.1 / 11.1 / 13.8 N at 100 ms (soft / nominal / firm);
#           11.3-17.8 N at 200-300 ms, growing with the stiffness
# i.e. the direct channel limit-cycles from 100 ms on and the wave channel does not.
# 2 x 7 x 3 = 42 runs of 12 s:
#   build/remedi sweep scenarios/sweeps/teleop_stability.yaml --out renders/sweeps/teleop
name: teleop_stability
description: wave vs direct channel over latency 0-300 ms x tissue stiffness
scenario: [../teleop_delay_wave.yaml, ../teleop_delay_direct.yaml]
grid:
  - {key: master.channel.latency_ms, range: {from: 0, to: 300, step: 50}}
  - {key: patient.abdomen.stiffness, values: [2722, 5443, 10886]}
heatmap: {x: master.channel.latency_ms, y: patient.abdomen.stiffness}
metrics:
  - {name: force_p2p_late_N, summary: "teleop.force_p2p_halves_N[1]"}
  - {name: slave_growth, summary: teleop.slave_oscillation_growth}
  - {name: contact_force_max_N, summary: teleop.contact_force_max_N}
  - {name: force_overshoot_N, summary: teleop.force_overshoot_N}
