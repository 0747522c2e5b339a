# Hardware in the loop over a real-time link with stalls (docs/jointscontroller-protocol.md
# §10): run it with the emulator on loopback, both on the wall clock, the board withholding
# five states at a time while joint 7 turns fast:
#   remedi emulate --realtime --listen 127.0.0.1:5700 --scenario scenarios/hil_realtime_stalls.yaml \
#       --withhold-states 550:5 --withhold-states 700:5 --withhold-states 850:5
#   remedi run scenarios/hil_realtime_stalls.yaml --hal udp://127.0.0.1:5700 --realtime
# From Hold Pose 88 deg off q_init in joint 7, GOTO_INIT_POSE runs a synchronised joint
# trajectory back to q_init with a peak of 80 % of joint 7's 2.5 rad/s limit (joint 7 turns
# at 1.6 to 2 rad/s from about 0.5 s to 1.0 s, the stalls' window; at q_init by 1.5 s).
# After each stall the first fresh state shows six ticks of motion, 10 to 12 mrad, more
# than one tick's encoder-jump limit (3 x 2.5 rad/s x 1 ms = 7.5 mrad) but within six
# ticks' (45 mrad): the arm must not go to Failure. The
# stalls are shorter than the PC's state timeout and the monitoring's board timeout (10
# ticks). In process (no link) the same file runs without stalls.
name: hil_realtime_stalls
description: GoTo Init Pose with joint 7 at 2 rad/s; over a real-time link that stalls for 5 states at a time, no false encoder_jump.
seed: 1
duration: 1.8
initial: {condition: q_init_homed_enabled, q_deg: [-16.0, 19.0, 11.0, -52.0, 4.0, -57.0, -10.0]}
controller:
  trajectory_velocity_fraction: 0.8
  trajectory_acceleration: 20.0
timeline:
  - {t: 0.05, event: rccs, command: GOTO_INIT_POSE}
expect:
  - name: no fault (no encoder_jump after a stall)
    signal: fault
    stat: always
    equals: ""
  - name: GoTo Init Pose, then Hold Pose at q_init
    signal: state
    stat: in_order
    equals: [Active.HoldPose, Active.GoToInitPose, Active.HoldPose]
  - name: joint 7 back at q_init (-98 deg)
    signal: q7
    stat: final
    equals_deg: -98
    tolerance_deg: 0.3
