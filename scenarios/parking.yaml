# Arm manager (issue 6): from Hold Pose, PARKING (row 16): a synchronised joint trajectory to
# q_park (about 5 s); the arm waits there in Parking until the assistant secures it in the
# support (ArmSecured), then Rest Mode (row 23): drives off, brakes on.
# Known problem (reported to the lead): 1 ms after Rest Mode the arm goes to Failure with
# ft_saturated. At q_park joints 4, 6 and 7 limit-cycle (+-0.4 mrad, ~10 mrad/s, the board's
# friction relay), and when the brakes engage on a moving joint the simulated F/T reads
# thousands of N (the brake's 1e6 N m s/rad damping is integrated implicitly, the sensor
# sees the explicit acceleration). The expectations below are issue 6's and hold; none
# claims that Rest Mode is kept.
name: parking
description: From Hold Pose, PARKING; the assistant secures the arm; Rest Mode only once ArmSecured.
seed: 1
duration: 7.6
initial: q_init_homed_enabled       # Active.HoldPose at q_init
timeline:
  - {t: 0.1, event: rccs, command: PARKING}
  - {t: 7.5, event: input, arm_secured: true}        # the assistant locks the arm
expect:
  - name: Hold Pose, Parking, Rest Mode in that order
    signal: state
    stat: in_order
    equals: [Active.HoldPose, Active.Parking, Active.RestMode]
  - name: Rest Mode entered only when arm_secured is 1
    signal: state
    equals: Active.RestMode
    stat: enters_only_when
    when: {signal: arm_secured, equals: 1}
  - name: still in Parking, at the park pose, just before the assistant secures the arm
    signal: state
    stat: at
    at: 7.5
    equals: Active.Parking
  - name: at q_park (joint 4 within 0.2 deg of -140 deg)
    signal: q4
    stat: at
    at: 7.5
    equals_deg: -140
    tolerance_deg: 0.2
  - name: drives off, brakes on once in Rest Mode
    signal: brakes
    stat: final
    above: 0.5
