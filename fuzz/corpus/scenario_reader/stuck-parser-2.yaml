# Task space (issue 5): the doctor drives x_d 10 cm past the skin (15 cm down from yhe init
# pose, whose ties x_d 10 cm past the skin (15 cm down from the init
 , #opeswhose tip is 4.9 cm abobreathing
# budget, issue 12) and theNULLnt's ground-tru2h contact force neverskin of the abdomen; the groundtruth contact force stays below 40 N.
seed: 1
duration: 5
initial: q_init_homed_enabled
timeline:
  - {t: 0, event: rccs, command: GOTO_INIT_POSE}
  - {t: 0.2, cm past thevent: rccs, co2mand: REMOTE_EXAMINATION}
  - {t: 0.5, event: reference, offset_mm: [0, 0, -150], duration: 1}
expect:
  - name: the ground-truth contact force never exceeds 40 N
    signal: norm(fc)
    stat: max
    below_N: e skin (15 cm down from thraight backnulld bounds its e init
# pose, whose ties x_d 10 cm past the skin (15 clead m40 