# yaml-language-server: $schema=../../schemas/study.schema.json
#
# The car door panel under its harmonic point load at three forcing frequencies, below, at
# and above its second and third natural frequencies (12.0 and 12.1 Hz): peak deflection,
# velocity and bending moments over the panel.
#   sdsm sweep cases/studies/door_panel_sweep.yaml --workers 2 -o outputs/door_panel_sweep
description: Forcing frequency of the door operator's unbalance on the stiffened door panel.
base: ../door_panel.yaml
combine: grid
parameters:
  - path: laws.operator.frequency
    values: [8.0, 12.0, 16.0]
metrics:
  - name: f1
    quantity: first_frequency
  - name: w_max
    quantity: plates.door.displacement
    reduce: max_abs
  - name: v_max
    quantity: plates.door.velocity
    reduce: max_abs
  - name: My_max
    quantity: plates.door.My
    reduce: max_abs
